#include "nde5d/core/mesh.hpp"

#include <cmath>

#include "nde5d/core/error.hpp"

namespace nde5d {

Eigen::Vector3d face_normal_area(const Mesh& mesh, int face) {
  const Eigen::Vector3i& t = mesh.triangles[static_cast<size_t>(face)];
  const Eigen::Vector3d& p0 = mesh.vertices[static_cast<size_t>(t[0])];
  return (mesh.vertices[static_cast<size_t>(t[1])] - p0)
      .cross(mesh.vertices[static_cast<size_t>(t[2])] - p0);
}

std::vector<Eigen::Vector3d> angle_weighted_vertex_normals(const Mesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d p[3] = {mesh.vertices[static_cast<size_t>(t[0])],
                                  mesh.vertices[static_cast<size_t>(t[1])],
                                  mesh.vertices[static_cast<size_t>(t[2])]};
    const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
    const double area2 = n.norm();
    if (area2 == 0.0) continue;
    const Eigen::Vector3d unit = n / area2;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = p[(k + 1) % 3] - p[k];
      const Eigen::Vector3d b = p[(k + 2) % 3] - p[k];
      const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
      normals[static_cast<size_t>(t[k])] += angle * unit;
    }
  }
  for (Eigen::Vector3d& n : normals) {
    const double len = n.norm();
    if (len > 0.0) n /= len;
  }
  return normals;
}

void compute_vertex_normals(Mesh& mesh) {
  mesh.vertex_normals = angle_weighted_vertex_normals(mesh);
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> bounding_box(const Mesh& mesh) {
  if (mesh.vertices.empty()) throw InputError("bounding box of an empty mesh");
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

}  // namespace nde5d
