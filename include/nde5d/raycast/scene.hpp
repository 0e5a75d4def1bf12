#pragma once
// Ray queries over a triangle mesh. Embree does the work inside the .cpp
// (docs/architecture.md, "Embree ray casting"); Open3D's RaycastingScene is not used because
// Debian's 0.16.1 build casts every ray with mask 0 and misses.

#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "nde5d/core/mesh.hpp"

namespace nde5d::raycast {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A ray in metres. `direction` need not be unit: `t` is in units of its length.
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double t_max = kInfinity;
};

/// The nearest hit of a ray. Hit point = origin + t * direction
/// = (1 - u - v) p0 + u p1 + v p2 of triangle `face`.
struct Hit {
  double t = kInfinity;
  int face = -1;  ///< -1 on a miss
  double u = 0.0;
  double v = 0.0;
  [[nodiscard]] bool is_hit() const { return face >= 0; }
};

/// An orthographic grid of parallel rays: the ray of (row, col) starts at
/// `corner + row * step_row + col * step_col` and travels along `direction`.
struct RayGrid {
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();
  Eigen::Vector3d step_row = Eigen::Vector3d::UnitX();
  Eigen::Vector3d step_col = Eigen::Vector3d::UnitY();
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();
  int rows = 0;
  int cols = 0;
  double t_max = kInfinity;
};

/// The point of the surface nearest to a query point.
struct ClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance = kInfinity;
  int face = -1;  ///< -1 when nothing lies within the search radius
};

/// An immutable acceleration structure over one mesh. Build once, then query
/// from any number of threads. Embree computes in single precision; use
/// refine_hit() where a hit point must be exact to double precision.
class Scene {
 public:
  /// Copies the mesh (as float) and builds the BVH. Faces with non-finite
  /// vertices are ignored by Embree; io::read_mesh never produces them.
  /// Throws InternalError if Embree fails.
  explicit Scene(const Mesh& mesh);
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  [[nodiscard]] size_t triangle_count() const;

  /// Nearest hit with t in [0, ray.t_max].
  [[nodiscard]] Hit intersect(const Ray& ray) const;

  /// Nearest hits of many rays, in parallel, 16-ray packets. Rays that are
  /// neighbours in the span should be neighbours in space for speed.
  /// Requires hits.size() == rays.size().
  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const;

  /// Nearest hits of a grid of parallel rays: hits[row * cols + col]. Casts
  /// 4 x 4 tiles as coherent 16-ray packets, TBB over tiles, allocating
  /// nothing per ray. Requires hits.size() == rows * cols.
  void intersect_grid(const RayGrid& grid, std::span<Hit> hits) const;

  /// True when some triangle crosses the open segment from `a` to `b`
  /// (`margin_m` is trimmed off both ends, so a segment that starts or ends
  /// on the surface does not count that contact).
  [[nodiscard]] bool occluded(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              double margin_m = 1e-9) const;

  /// The nearest surface point within `max_distance_m`.
  [[nodiscard]] ClosestPoint closest_point(const Eigen::Vector3d& p,
                                           double max_distance_m = kInfinity) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Recomputes a hit's t, u, v in double precision against the mesh's own
/// vertices (Möller–Trumbore on the triangle Embree found). Leaves a miss,
/// or a ray parallel to the triangle, unchanged.
void refine_hit(const Mesh& mesh, const Ray& ray, Hit& hit);

/// The point of triangle (a, b, c) nearest to p (Ericson, Real-Time
/// Collision Detection §5.1.5).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace nde5d::raycast
