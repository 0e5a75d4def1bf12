#include "nde5d/core/mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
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
  // Each face's three corner contributions (angle x unit normal) are computed
  // in parallel, a block of faces at a time (the atan2s are the cost), and
  // added in face order: the same sums, bit for bit, on any number of threads.
  constexpr size_t kBlock = size_t{1} << 16;
  std::vector<std::array<Eigen::Vector3d, 3>> corner(std::min(kBlock, mesh.triangles.size()));
  for (size_t first = 0; first < mesh.triangles.size(); first += kBlock) {
    const size_t n = std::min(kBlock, mesh.triangles.size() - first);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const auto& range) {
      for (size_t i = range.begin(); i != range.end(); ++i) {
        const Eigen::Vector3i& t = mesh.triangles[first + i];
        const Eigen::Vector3d p[3] = {mesh.vertices[static_cast<size_t>(t[0])],
                                      mesh.vertices[static_cast<size_t>(t[1])],
                                      mesh.vertices[static_cast<size_t>(t[2])]};
        const Eigen::Vector3d nf = (p[1] - p[0]).cross(p[2] - p[0]);
        const double area2 = nf.norm();
        for (int k = 0; k < 3; ++k) {
          corner[i][static_cast<size_t>(k)] = Eigen::Vector3d::Zero();
          if (area2 == 0.0) continue;
          const Eigen::Vector3d a = p[(k + 1) % 3] - p[k];
          const Eigen::Vector3d b = p[(k + 2) % 3] - p[k];
          corner[i][static_cast<size_t>(k)] =
              std::atan2(a.cross(b).norm(), a.dot(b)) * (nf / area2);
        }
      }
    });
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3i& t = mesh.triangles[first + i];
      for (int k = 0; k < 3; ++k)
        normals[static_cast<size_t>(t[k])] += corner[i][static_cast<size_t>(k)];
    }
  }
  tbb::parallel_for(size_t{0}, normals.size(), [&](size_t v) {
    const double len = normals[v].norm();
    if (len > 0.0) normals[v] /= len;
  });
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
