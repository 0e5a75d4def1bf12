#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <atomic>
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

Outcome make_waypoint(const HitContext& c, const raycast::Ray& ray, raycast::Hit hit, Waypoint& w) {
  if (!hit.is_hit()) return Outcome::miss;
  raycast::refine_hit(c.mesh, ray, hit);
  const Eigen::Vector3d p = ray.origin + hit.t * ray.direction;
  Eigen::Vector3d n_face = face_normal_area(c.mesh, hit.face).normalized();
  const bool is_back = n_face.dot(c.direction) > 0.0;
  if (is_back && c.options.back_faces == BackFaces::skip) return Outcome::back_face;
  const double side = is_back ? -1.0 : 1.0;  // kept back faces: the normal faces the ray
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
  return Outcome::waypoint;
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
  std::atomic<long> recovered{0};
  tbb::parallel_for(0, grid.rows, [&](int r) {
    for (int c = 0; c < grid.cols; ++c) {
      if (hits[index(r, c)].is_hit()) continue;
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
        if (!hits[index(nr, nc)].is_hit()) continue;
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
  std::vector<raycast::Hit> hits(n);
  scene.intersect_grid(grid, hits);
  const long grazing = recover_grazing_hits(mesh, scene, grid, hits);

  const ShadingNormals normals(mesh, options.crease_angle_rad);
  const HitContext context{mesh, normals, options, -z, y, x};
  std::vector<Waypoint> waypoints(n);
  std::vector<Outcome> outcome(n);
  tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& range) {
    for (int r = range.begin(); r != range.end(); ++r)
      for (int col = 0; col < cols; ++col) {
        const size_t i =
            static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(col);
        // The exact (double) ray origin, not the grid's float one.
        const raycast::Ray ray{
            T.translation() + us[static_cast<size_t>(r)] * x + vs[static_cast<size_t>(col)] * y, -z,
            approach.max_distance_m};
        Waypoint& w = waypoints[i];
        outcome[i] = make_waypoint(context, ray, hits[i], w);
        w.segment = segment;
        w.row = r;
        w.col = col;
        w.u = us[static_cast<size_t>(r)];
        w.v = vs[static_cast<size_t>(col)];
      }
  });

  ApproachStats stats;
  stats.rays = static_cast<long>(n);
  stats.grazing_hits = grazing;
  stats.misses_per_row.assign(static_cast<size_t>(rows), 0);
  out.reserve(out.size() + n);
  for (size_t i = 0; i < n; ++i) {
    switch (outcome[i]) {
      case Outcome::waypoint:
        ++stats.hits;
        out.push_back(waypoints[i]);
        break;
      case Outcome::miss:
        ++stats.misses;
        ++stats.misses_per_row[i / static_cast<size_t>(cols)];
        break;
      case Outcome::back_face:
        ++stats.back_faces;
        break;
    }
  }
  return stats;
}

}  // namespace nde5d::plan
