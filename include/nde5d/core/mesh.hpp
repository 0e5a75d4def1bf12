#pragma once
// Plain geometry containers. Converting to Open3D or Embree is a copy inside a
// .cpp file; nothing third-party appears here.

#include <Eigen/Geometry>
#include <vector>

namespace nde5d {

/// A triangle mesh in metres. Triangles index `vertices`, counter-clockwise
/// seen from the outside (the side the outward normal points to).
struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  /// Unit vertex normals, either empty or one per vertex.
  std::vector<Eigen::Vector3d> vertex_normals;

  [[nodiscard]] bool empty() const { return triangles.empty(); }
};

/// A point cloud in metres; `normals` and `colors` are empty or one per point.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3d> colors;  ///< RGB in [0, 1]
};

/// Unnormalised face normal (p1 - p0) x (p2 - p0); its length is twice the area.
Eigen::Vector3d face_normal_area(const Mesh& mesh, int face);

/// The angle-weighted average of the incident face normals at each vertex
/// (Thürmer & Wüthrich), which does not depend on how a flat region happens
/// to be triangulated. Vertices with no face get a zero normal.
std::vector<Eigen::Vector3d> angle_weighted_vertex_normals(const Mesh& mesh);

/// Sets `mesh.vertex_normals` to angle_weighted_vertex_normals(mesh).
void compute_vertex_normals(Mesh& mesh);

/// Axis-aligned bounds of the vertices; {min, max}. Throws InputError if empty.
std::pair<Eigen::Vector3d, Eigen::Vector3d> bounding_box(const Mesh& mesh);

}  // namespace nde5d
