#pragma once
// Private to nde: points in a hash grid of cubic cells, for "every point
// within r of q" with r no larger than the cell.

#include <Eigen/Core>
#include <unordered_map>
#include <vector>

namespace nde5d::nde {

class HashGrid {
 public:
  explicit HashGrid(double cell) : cell_(cell) {}
  void add(const Eigen::Vector3d& p, size_t index) { cells_[key(cell_of(p))].push_back(index); }
  /// Calls f(index) for every point added in the 27 cells around `q`: a
  /// superset of those within one cell of it.
  template <class F>
  void near(const Eigen::Vector3d& q, F&& f) const {
    const Eigen::Vector3i c = cell_of(q);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (size_t k : it->second) f(k);
        }
  }

 private:
  [[nodiscard]] Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static long long key(const Eigen::Vector3i& c) {
    return (static_cast<long long>(c.x()) * 73856093LL) ^
           (static_cast<long long>(c.y()) * 19349663LL) ^
           (static_cast<long long>(c.z()) * 83492791LL);
  }
  double cell_;
  std::unordered_map<long long, std::vector<size_t>> cells_;
};

}  // namespace nde5d::nde
