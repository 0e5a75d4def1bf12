#include "nde5d/order/cost.hpp"

#include <cmath>

namespace nde5d::order {

Cost Cost::euclidean(std::vector<Eigen::Vector3d> points) {
  Cost c;
  c.kind_ = Kind::euclidean;
  c.points_ = std::move(points);
  return c;
}

Cost Cost::pose(const std::vector<Pose>& poses, double lambda_m_per_rad) {
  Cost c;
  c.kind_ = Kind::pose;
  c.lambda_ = lambda_m_per_rad;
  c.points_.reserve(poses.size());
  c.rotations_.reserve(poses.size());
  for (const Pose& p : poses) {
    c.points_.push_back(p.translation());
    c.rotations_.emplace_back(p.linear());
  }
  return c;
}

Cost Cost::custom(std::vector<Eigen::Vector3d> points, Function cost) {
  Cost c;
  c.kind_ = Kind::custom;
  c.points_ = std::move(points);
  c.custom_ = std::move(cost);
  return c;
}

double Cost::operator()(int i, int j) const {
  switch (kind_) {
    case Kind::euclidean:
      return (points_[static_cast<size_t>(i)] - points_[static_cast<size_t>(j)]).norm();
    case Kind::pose: {
      const double d = (points_[static_cast<size_t>(i)] - points_[static_cast<size_t>(j)]).norm();
      return d + lambda_ * rotations_[static_cast<size_t>(i)].angularDistance(
                               rotations_[static_cast<size_t>(j)]);
    }
    case Kind::custom:
      return custom_(i, j);
  }
  return 0.0;
}

double tour_length(const Cost& cost, const std::vector<int>& tour) {
  if (tour.size() < 2) return 0.0;
  return path_length(cost, tour) + cost(tour.back(), tour.front());
}

double path_length(const Cost& cost, const std::vector<int>& path) {
  double sum = 0.0;
  for (size_t i = 1; i < path.size(); ++i) sum += cost(path[i - 1], path[i]);
  return sum;
}

bool is_permutation_of(const std::vector<int>& order, int n) {
  if (static_cast<int>(order.size()) != n) return false;
  std::vector<unsigned char> seen(static_cast<size_t>(n), 0);
  for (int i : order) {
    if (i < 0 || i >= n || seen[static_cast<size_t>(i)]) return false;
    seen[static_cast<size_t>(i)] = 1;
  }
  return true;
}

}  // namespace nde5d::order
