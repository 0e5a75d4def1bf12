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
  /// Linear time and memory. The mesh must outlive this object. Uses the
  /// mesh's vertex normals where every face around a vertex lies within half
  /// the crease angle of it (the common, smooth case: no per-query work);
  /// only vertices on a crease get the per-corner average, from a
  /// vertex-to-face adjacency. `crease_angle_rad` in [0, pi]: 0 gives face
  /// normals, pi gives plain vertex normals.
  ShadingNormals(const Mesh& mesh, double crease_angle_rad);

  /// Unit normal at barycentric (u, v) of `face`: the blend of its three
  /// corner normals, on the face's outward side.
  [[nodiscard]] Eigen::Vector3d at(int face, double u, double v) const;

  /// Unit normal of corner `k` (0..2) of `face`.
  [[nodiscard]] Eigen::Vector3d corner(int face, int k) const;

 private:
  const Mesh& mesh_;
  double cos_crease_;
  std::vector<Eigen::Vector3d> own_normals_;  // used when the mesh has none
  const std::vector<Eigen::Vector3d>* vertex_normals_;
  std::vector<unsigned char> is_sharp_;  // per vertex: a crease passes through it
  std::vector<int> offsets_;             // faces of vertex i: faces_[offsets_[i] .. offsets_[i+1])
  std::vector<int> faces_;
};

}  // namespace nde5d::plan
