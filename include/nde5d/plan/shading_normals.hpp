#pragma once
// Smooth ("interpolated") normals that respect sharp edges. A plain vertex
// normal averages across a 90° box edge, so a box face's corners point
// diagonally and every waypoint on it tilts; the thesis saw the same
// problem as "which normal on an edge". Here each corner of a face averages
// only the faces around its vertex whose normals lie within a crease angle
// of its own face's (the smoothing-group rule of CAD and renderers).

#include <vector>

#include "nde5d/core/mesh.hpp"

namespace nde5d::plan {

class ShadingNormals {
 public:
  /// Builds the vertex-to-face adjacency (linear time and memory). The mesh
  /// must outlive this object. `crease_angle_rad` in [0, pi]: 0 gives face
  /// normals, pi gives plain angle-weighted vertex normals.
  ShadingNormals(const Mesh& mesh, double crease_angle_rad);

  /// Unit normal at barycentric (u, v) of `face`: the blend of its three
  /// corner normals, on the face's outward side.
  [[nodiscard]] Eigen::Vector3d at(int face, double u, double v) const;

  /// Unit normal of corner `k` (0..2) of `face`.
  [[nodiscard]] Eigen::Vector3d corner(int face, int k) const;

 private:
  const Mesh& mesh_;
  double cos_crease_;
  std::vector<int> offsets_;  // faces of vertex i: faces_[offsets_[i] .. offsets_[i+1])
  std::vector<int> faces_;
};

}  // namespace nde5d::plan
