#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sys/mman.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>

#include "nde5d/plan/planner.hpp"
#include "nde5d/plan/shading_normals.hpp"
#include "nde5d/plan/surface_frame.hpp"

namespace nde5d::plan {

namespace {

// Per-ray outcome of turning a hit into a waypoint.
enum class Outcome : unsigned char { waypoint, miss, back_face };

struct HitContext {
  const Mesh& mesh;
  const ShadingNormals& normals;
  const PlanOptions& options;
  Eigen::Vector3d direction;  // unit ray direction
  Eigen::Vector3d row_dir;    // approach y
  Eigen::Vector3d across;     // approach x
};

// Hits on back faces are skipped unless the options keep them.
Outcome classify(const HitContext& c, const raycast::Hit& hit) {
  if (!hit.is_hit()) return Outcome::miss;
  const bool is_back = face_normal_area(c.mesh, hit.face).dot(c.direction) > 0.0;
  return is_back && c.options.back_faces == BackFaces::skip ? Outcome::back_face
                                                            : Outcome::waypoint;
}

// The tool pose of a hit that classify() accepted.
void build_waypoint(const HitContext& c, const raycast::Ray& ray, raycast::Hit hit, Waypoint& w) {
  raycast::refine_hit(c.mesh, ray, hit);
  const Eigen::Vector3d p = ray.origin + hit.t * ray.direction;
  Eigen::Vector3d n_face = face_normal_area(c.mesh, hit.face).normalized();
  const double side = n_face.dot(c.direction) > 0.0 ? -1.0 : 1.0;  // a kept back face faces the ray
  n_face *= side;

  Eigen::Vector3d n = n_face;
  if (c.options.orientation != Orientation::face) {
    const Eigen::Vector3d smooth = side * c.normals.at(hit.face, hit.u, hit.v);
    // At a silhouette the blend can turn away from the ray; the face is then the honest normal.
    if (smooth.dot(c.direction) < 0.0) n = smooth;
  }

  const Eigen::Matrix3d R =
      c.options.orientation == Orientation::fixed ? c.options.fixed_R_world_tool
      : c.options.orientation == Orientation::ray ? tool_rotation(c.direction, c.row_dir, c.across)
                                                  : tool_rotation(-n, c.row_dir, c.across);
  w.T_world_tool.linear() = R;
  w.T_world_tool.translation() = p - c.options.standoff_m * R.col(2);
  w.kind = WaypointKind::surface;
  w.face = hit.face;
  w.normal = n;
}

// A ray exactly on a mesh boundary edge (the thesis' full-panel grid puts
// whole rows there) is hit or missed by Embree's single-precision edge test
// depending on the edge's direction. A missed ray next to a hit is cast again
// from a tiny step toward that neighbour; the hit counts only if the exact
// (double) ray passes within round-off of the same triangle.
long recover_grazing_hits(const Mesh& mesh, const raycast::Scene& scene,
                          const raycast::RayGrid& grid, std::vector<raycast::Hit>& hits) {
  constexpr double kBarycentricSlack = 1e-7;
  const auto index = [&](int r, int c) {
    return static_cast<size_t>(r) * static_cast<size_t>(grid.cols) + static_cast<size_t>(c);
  };
  const double scale = grid.corner.cwiseAbs().maxCoeff() + grid.step_row.norm() * grid.rows +
                       grid.step_col.norm() * grid.cols;
  // Well above float round-off at this distance from the origin, far below any scan step.
  const double nudge = 64.0 * std::numeric_limits<float>::epsilon() * std::max(scale, 1.0);
  // Decisions read only the first pass's hits, so rows can be done in
  // parallel and the result does not depend on thread timing.
  std::vector<unsigned char> was_hit(hits.size());
  for (size_t i = 0; i < hits.size(); ++i) was_hit[i] = hits[i].is_hit() ? 1 : 0;
  std::atomic<long> recovered{0};
  tbb::parallel_for(0, grid.rows, [&](int r) {
    for (int c = 0; c < grid.cols; ++c) {
      if (was_hit[index(r, c)]) continue;
      // Edge neighbours first; a diagonal one frees a ray on a mesh corner.
      const std::array<std::pair<int, int>, 8> neighbours{{{r - 1, c},
                                                           {r + 1, c},
                                                           {r, c - 1},
                                                           {r, c + 1},
                                                           {r - 1, c - 1},
                                                           {r - 1, c + 1},
                                                           {r + 1, c - 1},
                                                           {r + 1, c + 1}}};
      for (const auto& [nr, nc] : neighbours) {
        if (nr < 0 || nc < 0 || nr >= grid.rows || nc >= grid.cols) continue;
        if (!was_hit[index(nr, nc)]) continue;
        const Eigen::Vector3d origin = grid.corner + r * grid.step_row + c * grid.step_col;
        const Eigen::Vector3d toward = (nr - r) * grid.step_row + (nc - c) * grid.step_col;
        if (toward.norm() == 0.0) continue;
        raycast::Hit hit =
            scene.intersect({origin + nudge * toward.normalized(), grid.direction, grid.t_max});
        if (!hit.is_hit()) continue;
        raycast::refine_hit(mesh, {origin, grid.direction, grid.t_max}, hit);
        if (hit.u < -kBarycentricSlack || hit.v < -kBarycentricSlack ||
            hit.u + hit.v > 1.0 + kBarycentricSlack || hit.t < 0.0 || hit.t > grid.t_max)
          continue;
        hits[index(r, c)] = hit;
        ++recovered;
        break;
      }
    }
  });
  return recovered.load();
}

// A million waypoints are ~200 MB. Touched 4 KiB at a time that is 50,000
// page faults, which cost more than the ray casting itself on a virtual
// machine; asking for transparent huge pages (Linux's madvise mode) makes it
// a hundred. Only fresh capacity is advised; nothing changes if the kernel
// says no.
template <typename T>
void reserve_with_huge_pages(std::vector<T>& v, size_t count) {
  if (count <= v.capacity()) return;
  v.reserve(count);
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<uintptr_t>(v.data() + v.size());
  const auto end = reinterpret_cast<uintptr_t>(v.data() + v.capacity());
  const uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t last = end & ~(kHuge - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

}  // namespace

ApproachStats plan_ray_grid(const Mesh& mesh, const raycast::Scene& scene, const Approach& approach,
                            const PlanOptions& options, int segment, std::vector<Waypoint>& out) {
  const Pose& T = approach.T_world_approach;
  const std::vector<double> us =
      axis_samples(approach.width_m,
                   approach.resolution ? std::optional((*approach.resolution)[0]) : std::nullopt,
                   approach.step_m ? std::optional((*approach.step_m)[0]) : std::nullopt);
  const std::vector<double> vs =
      axis_samples(approach.height_m,
                   approach.resolution ? std::optional((*approach.resolution)[1]) : std::nullopt,
                   approach.step_m ? std::optional((*approach.step_m)[1]) : std::nullopt);
  const int rows = static_cast<int>(us.size());
  const int cols = static_cast<int>(vs.size());

  const Eigen::Vector3d x = T.linear().col(0), y = T.linear().col(1), z = T.linear().col(2);
  raycast::RayGrid grid;
  grid.rows = rows;
  grid.cols = cols;
  grid.corner = T.translation() + us.front() * x + vs.front() * y;
  grid.step_row = rows > 1 ? Eigen::Vector3d((us[1] - us[0]) * x) : Eigen::Vector3d::Zero();
  grid.step_col = cols > 1 ? Eigen::Vector3d((vs[1] - vs[0]) * y) : Eigen::Vector3d::Zero();
  grid.direction = -z;
  grid.t_max = approach.max_distance_m;

  const size_t n = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  std::vector<raycast::Hit> hits;
  reserve_with_huge_pages(hits, n);
  hits.resize(n);
  scene.intersect_grid(grid, hits);
  const long grazing = recover_grazing_hits(mesh, scene, grid, hits);

  const ShadingNormals normals(mesh, options.crease_angle_rad);
  const HitContext context{mesh, normals, options, -z, y, x};

  // Pass 1: what each ray makes, and where each row's waypoints start in `out`.
  ApproachStats stats;
  stats.rays = static_cast<long>(n);
  stats.grazing_hits = grazing;
  stats.misses_per_row.assign(static_cast<size_t>(rows), 0);
  std::vector<Outcome> outcome(n);
  std::vector<size_t> row_start(static_cast<size_t>(rows) + 1, 0);
  tbb::parallel_for(0, rows, [&](int r) {
    size_t made = 0;
    for (int col = 0; col < cols; ++col) {
      const size_t i =
          static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(col);
      outcome[i] = classify(context, hits[i]);
      made += outcome[i] == Outcome::waypoint ? 1 : 0;
    }
    row_start[static_cast<size_t>(r) + 1] = made;
  });
  for (size_t i = 0; i < n; ++i) {
    stats.hits += outcome[i] == Outcome::waypoint ? 1 : 0;
    stats.back_faces += outcome[i] == Outcome::back_face ? 1 : 0;
    if (outcome[i] == Outcome::miss) {
      ++stats.misses;
      ++stats.misses_per_row[i / static_cast<size_t>(cols)];
    }
  }
  for (size_t r = 0; r < static_cast<size_t>(rows); ++r) row_start[r + 1] += row_start[r];

  const size_t first = out.size();
  reserve_with_huge_pages(out, first + row_start.back());
  out.resize(first + row_start.back());
  tbb::parallel_for(0, rows, [&](int r) {
    size_t slot = first + row_start[static_cast<size_t>(r)];
    for (int col = 0; col < cols; ++col) {
      const size_t i =
          static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(col);
      if (outcome[i] != Outcome::waypoint) continue;
      // The exact (double) ray origin, not the grid's float one.
      const raycast::Ray ray{
          T.translation() + us[static_cast<size_t>(r)] * x + vs[static_cast<size_t>(col)] * y, -z,
          approach.max_distance_m};
      Waypoint& w = out[slot++];
      build_waypoint(context, ray, hits[i], w);
      w.segment = segment;
      w.row = r;
      w.col = col;
      w.u = us[static_cast<size_t>(r)];
      w.v = vs[static_cast<size_t>(col)];
    }
  });
  return stats;
}

}  // namespace nde5d::plan
