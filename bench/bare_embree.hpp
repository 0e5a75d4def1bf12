#pragma once
// The reference the ray-casting benchmarks compare against: the fastest known
// way to cast a coherent grid on this machine (docs/architecture.md, "Coherent grids in Embree")
// written directly against Embree: rtcIntersect16 over 4 x 4 tiles, COHERENT context, TBB over
// tiles, hits counted and nothing else.

#include <memory>
#include <utility>
#include <vector>

#include "nde5d/core/mesh.hpp"

namespace nde5d::bench {

class BareEmbree {
 public:
  explicit BareEmbree(const Mesh& mesh);
  ~BareEmbree();
  /// Casts rows x cols rays from corner + r*step_row + c*step_col along dir;
  /// returns the number of hits (and the sum of t, so no work is elided).
  std::pair<long, double> cast_grid(const Eigen::Vector3d& corner, const Eigen::Vector3d& step_row,
                                    const Eigen::Vector3d& step_col, const Eigen::Vector3d& dir,
                                    int rows, int cols) const;
  /// The nearest surface point of each query point within `radius` (Embree's
  /// point query, the radius shrunk on each nearer triangle); returns the
  /// number found and the sum of their distances.
  std::pair<long, double> closest_points(const std::vector<Eigen::Vector3d>& points,
                                         double radius) const;
  /// One occlusion ray per origin along `dir` up to `length`; returns how many are blocked.
  long occluded(const std::vector<Eigen::Vector3d>& origins, const Eigen::Vector3d& dir,
                double length) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nde5d::bench
