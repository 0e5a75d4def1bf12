#pragma once
// What moving between two stops costs. Every organizer works on a Cost: a
// symmetric function of two stop indices, plus each stop's position, which
// only guides neighbour search (k-d tree), never decides. This module knows
// nothing of robots: a travel-time weight arrives as a callable.

#include <functional>
#include <memory>
#include <vector>

#include "nde5d/core/toolpath.hpp"

namespace nde5d::order {

class Cost {
 public:
  using Function = std::function<double(int, int)>;

  /// Straight-line distance between points (metres for tool origins).
  static Cost euclidean(std::vector<Eigen::Vector3d> points);
  /// Distance plus `lambda_m_per_rad` times the rotation angle between the
  /// two tool orientations (metres).
  static Cost pose(const std::vector<Pose>& poses, double lambda_m_per_rad);
  /// Any symmetric, non-negative cost (e.g. a robot's travel time in
  /// seconds, TSPLIB's rounded distances); `points` guide neighbour search.
  static Cost custom(std::vector<Eigen::Vector3d> points, Function cost);

  [[nodiscard]] double operator()(int i, int j) const;
  [[nodiscard]] int size() const { return static_cast<int>(points_.size()); }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& points() const { return points_; }

 private:
  enum class Kind { euclidean, pose, custom };
  Kind kind_ = Kind::euclidean;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Quaterniond> rotations_;
  double lambda_ = 0.0;
  Function custom_;
};

/// Length of a closed tour (returning to its first stop).
double tour_length(const Cost& cost, const std::vector<int>& tour);
/// Length of an open path (no return).
double path_length(const Cost& cost, const std::vector<int>& path);
/// True when `order` holds each of 0..n-1 exactly once.
bool is_permutation_of(const std::vector<int>& order, int n);

}  // namespace nde5d::order
