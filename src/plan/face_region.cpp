#include "nde5d/plan/face_region.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <unordered_map>

#include "nde5d/raycast/scene.hpp"

namespace nde5d::plan {

namespace {

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

// The region mesh's border: edges of one face only.
std::unordered_map<std::uint64_t, int> edge_uses(const Mesh& m) {
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(3 * m.triangles.size());
  for (const Eigen::Vector3i& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++uses[edge_key(t[k], t[(k + 1) % 3])];
  return uses;
}

// Whether `q`, the closest point to some point on face `f` of `m`, lies on
// the border of `m`: on an edge of f that no other face shares.
bool on_border(const Mesh& m, const std::unordered_map<std::uint64_t, int>& uses, int f,
               const Eigen::Vector3d& q) {
  const Eigen::Vector3i t = m.triangles[static_cast<size_t>(f)];
  const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 == 0.0) return true;
  // Barycentric weight of each corner; ~0 for the edge opposite it (up to the
  // scene's float vertices).
  const double w[3] = {(c - b).cross(q - b).dot(n) / n2, (a - c).cross(q - c).dot(n) / n2,
                       (b - a).cross(q - a).dot(n) / n2};
  for (int k = 0; k < 3; ++k)
    if (w[k] < 1e-6 && uses.at(edge_key(t[(k + 1) % 3], t[(k + 2) % 3])) == 1) return true;
  return false;
}

}  // namespace

std::vector<char> faces_near(const Mesh& part, const Mesh& region, double tolerance_m) {
  const raycast::Scene scene(region);
  const std::unordered_map<std::uint64_t, int> uses = edge_uses(region);
  std::vector<char> in(part.triangles.size(), 0);
  tbb::parallel_for(size_t{0}, part.triangles.size(), [&](size_t f) {
    const Eigen::Vector3i t = part.triangles[f];
    const Eigen::Vector3d c =
        (part.vertices[t[0]] + part.vertices[t[1]] + part.vertices[t[2]]) / 3.0;
    const raycast::ClosestPoint q = scene.closest_point(c, tolerance_m);
    // Nearest to the region's border: the centroid lies beyond the region's
    // rim (a neighbour of the faces it was cut from), unless on it.
    in[f] = q.face >= 0 &&
                    (q.distance <= 1e-9 * tolerance_m || !on_border(region, uses, q.face, q.point))
                ? 1
                : 0;
  });
  return in;
}

}  // namespace nde5d::plan
