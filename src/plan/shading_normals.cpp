#include "nde5d/plan/shading_normals.hpp"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>

namespace nde5d::plan {

ShadingNormals::ShadingNormals(const Mesh& mesh, double crease_angle_rad)
    : mesh_(mesh), cos_crease_(std::cos(crease_angle_rad)), vertex_normals_(&mesh.vertex_normals) {
  if (mesh.vertex_normals.size() != mesh.vertices.size()) {
    own_normals_ = angle_weighted_vertex_normals(mesh);
    vertex_normals_ = &own_normals_;
  }
  // A vertex is smooth when every face around it lies within half the crease
  // angle of its normal: then any two of them lie within the crease angle.
  const double cos_half = std::cos(crease_angle_rad / 2);
  is_sharp_.assign(mesh.vertices.size(), 0);
  tbb::parallel_for(size_t{0}, mesh.triangles.size(), [&](size_t f) {
    const Eigen::Vector3d n = face_normal_area(mesh, static_cast<int>(f));
    const double len = n.norm();
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<size_t>(mesh.triangles[f][k]);
      if (len == 0.0 || n.dot((*vertex_normals_)[v]) < cos_half * len)
        std::atomic_ref<unsigned char>(is_sharp_[v]).store(1, std::memory_order_relaxed);
    }
  });
  // Vertex-to-face adjacency of the sharp vertices only.
  offsets_.assign(mesh.vertices.size() + 1, 0);
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (is_sharp_[static_cast<size_t>(t[k])]) ++offsets_[static_cast<size_t>(t[k]) + 1];
  for (size_t i = 1; i < offsets_.size(); ++i) offsets_[i] += offsets_[i - 1];
  faces_.resize(static_cast<size_t>(offsets_.back()));
  std::vector<int> fill(offsets_.begin(), offsets_.end() - 1);
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<size_t>(mesh.triangles[f][k]);
      if (is_sharp_[v]) faces_[static_cast<size_t>(fill[v]++)] = static_cast<int>(f);
    }
}

Eigen::Vector3d ShadingNormals::corner(int face, int k) const {
  const int vertex = mesh_.triangles[static_cast<size_t>(face)][k];
  if (!is_sharp_[static_cast<size_t>(vertex)])
    return (*vertex_normals_)[static_cast<size_t>(vertex)];
  const Eigen::Vector3d own = face_normal_area(mesh_, face).normalized();
  const Eigen::Vector3d& p = mesh_.vertices[static_cast<size_t>(vertex)];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = offsets_[static_cast<size_t>(vertex)]; i < offsets_[static_cast<size_t>(vertex) + 1];
       ++i) {
    const int g = faces_[static_cast<size_t>(i)];
    const Eigen::Vector3d n = face_normal_area(mesh_, g);
    const double len = n.norm();
    if (len == 0.0 || n.dot(own) < cos_crease_ * len) continue;
    // The angle of face g at this vertex (Thürmer & Wüthrich weighting).
    const Eigen::Vector3i& t = mesh_.triangles[static_cast<size_t>(g)];
    const int j = t[0] == vertex ? 0 : (t[1] == vertex ? 1 : 2);
    const Eigen::Vector3d a = mesh_.vertices[static_cast<size_t>(t[(j + 1) % 3])] - p;
    const Eigen::Vector3d b = mesh_.vertices[static_cast<size_t>(t[(j + 2) % 3])] - p;
    sum += std::atan2(a.cross(b).norm(), a.dot(b)) * (n / len);
  }
  const double len = sum.norm();
  return len > 0.0 ? Eigen::Vector3d(sum / len) : own;
}

Eigen::Vector3d ShadingNormals::at(int face, double u, double v) const {
  const Eigen::Vector3d blend =
      (1.0 - u - v) * corner(face, 0) + u * corner(face, 1) + v * corner(face, 2);
  const double len = blend.norm();
  return len > 1e-12 ? Eigen::Vector3d(blend / len) : face_normal_area(mesh_, face).normalized();
}

}  // namespace nde5d::plan
