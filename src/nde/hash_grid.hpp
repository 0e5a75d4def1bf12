#pragma once
// Private to nde: points in a hash grid, for "every point within r of q".
// Cells are 2r wide, so the box around q spans at most two per axis: a
// query looks in 1 to 8 cells, not 27.

#include <Eigen/Core>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace nde5d::nde {

class HashGrid {
 public:
  explicit HashGrid(double radius) : radius_(radius), cell_(2 * radius) {}
  void add(const Eigen::Vector3d& p, size_t index) { cells_[key(cell_of(p))].push_back(index); }
  /// Calls f(index) for every point added in the cells the box of half
  /// width r around `q` touches: a superset of those within r of it.
  template <class F>
  void near(const Eigen::Vector3d& q, F&& f) const {
    const Eigen::Vector3i lo = cell_of(q.array() - radius_);
    const Eigen::Vector3i hi = cell_of(q.array() + radius_);
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const auto it = cells_.find(key({x, y, z}));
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
  double radius_, cell_;
  std::unordered_map<long long, std::vector<size_t>> cells_;
};

}  // namespace nde5d::nde
