#pragma once
// The robot cell as the motion module sees it: the part under test and the
// obstacles around it (table, vice, holder), each with its own ray-casting
// scene so a distance can say what it was measured against.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::motion {

/// A mesh with the name reports use for it ("table", "vice.ply").
struct NamedMesh {
  std::string name;
  Mesh mesh;
};

/// The distance of a point to one mesh, measured exactly only up to the
/// query radius, and which side of the surface the point is on: from the
/// closest face's normal when the closest point lies inside a face, else
/// (at an edge or a vertex) by a ray from the point away from its closest
/// point, which from inside meets a face from behind.
struct SignedDistance {
  double distance_m = raycast::kInfinity;  ///< unsigned; +inf when nothing lies within the radius
  bool is_near = false;                    ///< a face lies within the radius
  int side = 0;  ///< +1 outside, -1 inside; 0 only on the surface itself (or when not near)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< closest surface point when near
};

/// How deep a segment dips into the part below a limit (LineDepth).
struct LineDepth {
  double depth_m = raycast::kInfinity;  ///< least signed distance found below the limit, else +inf
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  size_t queries = 0;  ///< distance and inside queries made
};

/// The part and the obstacles, built once and queried from many threads.
/// Meshes are in metres, world frame.
class Cell {
 public:
  /// Builds one scene per mesh. Throws InputError naming the mesh (`part` or
  /// the obstacle's name) if it has no triangles.
  Cell(Mesh part, std::vector<NamedMesh> obstacles);
  /// The same with the part's scene already built (by the planner, on the
  /// same mesh): a 10M-triangle part's BVH is built once for both.
  Cell(Mesh part, std::optional<raycast::Scene> part_scene, std::vector<NamedMesh> obstacles);
  ~Cell();
  Cell(Cell&&) noexcept;
  Cell& operator=(Cell&&) noexcept;

  /// 1 + number of obstacles; body 0 is the part.
  [[nodiscard]] int body_count() const;
  /// "part" for body 0, the obstacle's name otherwise.
  [[nodiscard]] const std::string& name(int body) const;
  [[nodiscard]] const Mesh& mesh(int body) const;
  /// Float round-off of a distance at the part's size, with a margin
  /// (Embree works in float): a clearance short by no more is met.
  [[nodiscard]] double round_off_m() const;
  [[nodiscard]] const raycast::Scene& scene(int body) const;
  /// Moves the part's mesh out and frees the rest (scenes, indices): the
  /// cell answers no query after.
  [[nodiscard]] Mesh release_part() &&;

  /// Distance from `p` to body `body` within `radius_m`, with its side
  /// (SignedDistance).
  [[nodiscard]] SignedDistance signed_distance(int body, const Eigen::Vector3d& p,
                                               double radius_m) const;

  /// True when `p` is inside body `body`: a ray from p along `direction`
  /// first meets a face from behind (meshes oriented outward; io::read_mesh
  /// makes closed ones so).
  [[nodiscard]] bool is_inside(int body, const Eigen::Vector3d& p,
                               const Eigen::Vector3d& direction) const;

  /// Whether the segment p-q comes below `limit` (< 0: into the part) of
  /// the part's signed distance, and how deep: a contact probe's TCP line
  /// joins two surface points, so on a convex stretch it dips by the
  /// chord's sag, which the rules allow down to standoff - tolerance. The
  /// signed distance is 1-Lipschitz, so over a span of length L with ends
  /// s_a, s_b it is at least (s_a + s_b - L) / 2: spans are halved until
  /// that bound clears the limit (one midpoint for a short scan move), an
  /// end falls below it, or a span is shorter than `min_span_m` (its bound
  /// is then taken as the depth). `back` is the direction of the inside
  /// test where no face lies within `radius_m`.
  [[nodiscard]] LineDepth line_depth(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                     double limit, const Eigen::Vector3d& back, double radius_m,
                                     double min_span_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nde5d::motion
