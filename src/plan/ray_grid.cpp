#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "nde5d/plan/planner.hpp"
#include "nde5d/plan/shading_normals.hpp"
#include "nde5d/plan/slice.hpp"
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
bool recast_grazing(const Mesh& mesh, const raycast::Scene& scene, const raycast::Ray& exact,
                    const Eigen::Vector3d& toward, double nudge, raycast::Hit& out) {
  constexpr double kBarycentricSlack = 1e-7;
  raycast::Hit hit =
      scene.intersect({exact.origin + nudge * toward.normalized(), exact.direction, exact.t_max});
  if (!hit.is_hit()) return false;
  raycast::refine_hit(mesh, exact, hit);
  if (hit.u < -kBarycentricSlack || hit.v < -kBarycentricSlack ||
      hit.u + hit.v > 1.0 + kBarycentricSlack || hit.t < 0.0 || hit.t > exact.t_max)
    return false;
  out = hit;
  return true;
}

// Well above float round-off at `scale` metres from the origin, far below any scan step.
double grazing_nudge(double scale) {
  return 64.0 * std::numeric_limits<float>::epsilon() * std::max(scale, 1.0);
}

long recover_grazing_hits(const Mesh& mesh, const raycast::Scene& scene,
                          const raycast::RayGrid& grid, std::vector<raycast::Hit>& hits) {
  const auto index = [&](int r, int c) {
    return static_cast<size_t>(r) * static_cast<size_t>(grid.cols) + static_cast<size_t>(c);
  };
  const double scale = grid.corner.cwiseAbs().maxCoeff() + grid.step_row.norm() * grid.rows +
                       grid.step_col.norm() * grid.cols;
  const double nudge = grazing_nudge(scale);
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
        if (!recast_grazing(mesh, scene, {origin, grid.direction, grid.t_max}, toward, nudge,
                            hits[index(r, c)]))
          continue;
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
  // The aligned start as an offset into the buffer, not a pointer cast back
  // from an integer.
  char* const base = reinterpret_cast<char*>(v.data());
  if (last > first)
    madvise(base + (first - reinterpret_cast<uintptr_t>(base)), last - first, MADV_HUGEPAGE);
}

// Line rays per along step on a surface-spaced row: arc length is measured on
// chords of ~step/8, and a surface steeper than acos(1/8) (~83°) shows as a
// jump of more than a step, which ends the run.
constexpr int kLinePerStep = 8;
// Line rays cast at a time, so a row's memory is bounded whatever its length.
constexpr size_t kLineChunk = 2048;

// A point of a surface-spaced row: a line ray's hit (a run's ends, a step
// landing on a line ray) or a ray of its own between two line rays.
struct Sample {
  double v = 0.0;
  raycast::Hit hit;
  int run = 0;
  int col = 0;
  bool own_ray = false;
  bool ok = true;  // makes a waypoint
};

struct SurfaceRow {
  std::vector<Sample> samples;  // only those making waypoints once walked, col set
  long rays = 0, misses = 0, back_faces = 0, grazing = 0;
};

// The rows of plan_ray_grid_surface, each walked on its own.
class SurfaceRows {
 public:
  SurfaceRows(const raycast::Scene& scene, const HitContext& context, const Approach& a,
              double along)
      : scene_(scene),
        c_(context),
        a_(a),
        o_(a.T_world_approach.translation()),
        t_max_(a.max_distance_m),
        along_(along),
        half_w_(0.5 * std::max(0.0, a.width_m)),
        half_h_(0.5 * std::max(0.0, a.height_m)),
        segments_(along > 0.0 ? std::max(1L, static_cast<long>(std::ceil(
                                                 2.0 * half_h_ / along * kLinePerStep - 1e-9)))
                              : 0),
        line_step_(segments_ > 0 ? 2.0 * half_h_ / static_cast<double>(segments_) : 0.0),
        nudge_(grazing_nudge(o_.cwiseAbs().maxCoeff() + a.width_m + a.height_m)) {}

  // The exact (double) origin of the ray at approach (u, v).
  [[nodiscard]] Eigen::Vector3d origin(double u, double v) const {
    return o_ + u * c_.across + v * c_.row_dir;
  }

  [[nodiscard]] SurfaceRow walk(double u) const;

 private:
  [[nodiscard]] double line_v(size_t j) const {
    if (segments_ == 0) return 0.0;
    if (j == static_cast<size_t>(segments_)) return half_h_;
    return -half_h_ + 2.0 * half_h_ * static_cast<double>(j) / static_cast<double>(segments_);
  }
  bool recover(const raycast::Ray& exact, bool below, bool above, const Eigen::Vector3d& inward,
               raycast::Hit& hit) const;
  void cast_own_rays(SurfaceRow& row, size_t from, double u, const Eigen::Vector3d& inward) const;
  [[nodiscard]] bool inside(double u, double v, const raycast::Hit& hit) const {
    return in_region(a_, u, v) && in_face_region(a_, hit.face);
  }
  std::pair<double, raycast::Hit> border(SurfaceRow& row, double u, double v_in,
                                         const raycast::Hit& hit_in, double v_out) const;
  void cut_at_region_border(SurfaceRow& row, double u) const;

  const raycast::Scene& scene_;
  const HitContext& c_;
  const Approach& a_;
  Eigen::Vector3d o_;
  double t_max_, along_, half_w_, half_h_;
  long segments_;  // line rays - 1; 0 for a single point per row
  double line_step_, nudge_;
};

// A missed ray cast again toward its line neighbours that hit and, on a row
// along the rectangle's edge (on a panel's boundary edge when the rectangle
// is the panel, as the plain grid's edge rows are), into the rectangle.
bool SurfaceRows::recover(const raycast::Ray& exact, bool below, bool above,
                          const Eigen::Vector3d& inward, raycast::Hit& hit) const {
  const Eigen::Vector3d& y = c_.row_dir;
  if (below && recast_grazing(c_.mesh, scene_, exact, -y, nudge_, hit)) return true;
  if (above && recast_grazing(c_.mesh, scene_, exact, y, nudge_, hit)) return true;
  if (inward.isZero()) return false;
  // Diagonally too: a ray on a panel's corner lies on two boundary edges.
  for (const Eigen::Vector3d& toward :
       {Eigen::Vector3d(inward), Eigen::Vector3d(inward - y), Eigen::Vector3d(inward + y)})
    if (recast_grazing(c_.mesh, scene_, exact, toward, nudge_, hit)) return true;
  return false;
}

// Casts the rays of the samples from `from` on that lie between line rays.
// One that makes no waypoint (a sliver the line stepped over) is dropped
// later and leaves a gap in col.
void SurfaceRows::cast_own_rays(SurfaceRow& row, size_t from, double u,
                                const Eigen::Vector3d& inward) const {
  std::vector<size_t> which;
  for (size_t i = from; i < row.samples.size(); ++i)
    if (row.samples[i].own_ray) which.push_back(i);
  std::vector<raycast::Ray> rays(which.size());
  std::vector<raycast::Hit> hits(which.size());
  for (size_t k = 0; k < which.size(); ++k)
    rays[k] = {origin(u, row.samples[which[k]].v), c_.direction, t_max_};
  scene_.intersect(rays, hits);
  row.rays += static_cast<long>(which.size());
  for (size_t k = 0; k < which.size(); ++k) {
    Sample& sample = row.samples[which[k]];
    if (!hits[k].is_hit() && recover(rays[k], true, true, inward, hits[k])) ++row.grazing;
    sample.hit = hits[k];
    sample.ok = classify(c_, hits[k]) == Outcome::waypoint;
  }
}

// Where the row leaves the region (polygon or face set) between a line ray
// inside it (v_in) and one outside (v_out): halved down to 1e-9 of the
// line (below the float rays' own precision), the last point inside and
// its hit.
std::pair<double, raycast::Hit> SurfaceRows::border(SurfaceRow& row, double u, double v_in,
                                                    const raycast::Hit& hit_in,
                                                    double v_out) const {
  raycast::Hit best = hit_in;
  for (int k = 0; k < 48 && std::abs(v_out - v_in) > 1e-9 * (line_step_ + half_h_); ++k) {
    const double mid = 0.5 * (v_in + v_out);
    const raycast::Ray ray{origin(u, mid), c_.direction, t_max_};
    raycast::Hit hit = scene_.intersect(ray);
    ++row.rays;
    if (classify(c_, hit) == Outcome::waypoint && inside(u, mid, hit)) {
      v_in = mid;
      best = hit;
    } else {
      v_out = mid;
    }
  }
  return {v_in, best};
}

// Between two line rays inside the region the row may still leave it (a
// face set's jagged border, a polygon's corner): an own ray outside ends its
// run there. The block of such samples becomes the two border points, the
// row's exit and its re-entry, and the re-entry starts a new run.
void SurfaceRows::cut_at_region_border(SurfaceRow& row, double u) const {
  std::vector<Sample>& s = row.samples;
  const auto outside = [&](const Sample& x) { return x.own_ray && x.ok && !inside(u, x.v, x.hit); };
  if (std::none_of(s.begin(), s.end(), outside)) return;
  int next_run = 0;
  for (const Sample& x : s) next_run = std::max(next_run, x.run + 1);
  const auto border_sample = [&](const Sample& in, double v_out, int run) {
    auto [v, hit] = border(row, u, in.v, in.hit, v_out);
    raycast::refine_hit(c_.mesh, {origin(u, v), c_.direction, t_max_}, hit);
    return Sample{v, hit, run, 0, false, true};
  };
  std::vector<Sample> out;
  out.reserve(s.size() + 2);
  for (size_t i = 0; i < s.size();) {
    if (!outside(s[i])) {
      out.push_back(s[i++]);
      continue;
    }
    size_t j = i;
    while (j < s.size() && s[j].run == s[i].run && outside(s[j])) ++j;
    const int run = s[i].run;
    const Sample* before =
        !out.empty() && out.back().run == run && out.back().ok ? &out.back() : nullptr;
    const Sample* after = j < s.size() && s[j].run == run && s[j].ok ? &s[j] : nullptr;
    if (before) out.push_back(border_sample(*before, s[i].v, run));
    if (after) {
      out.push_back(border_sample(*after, s[j - 1].v, next_run));
      for (size_t k = j; k < s.size() && s[k].run == run; ++k) s[k].run = next_run;
      ++next_run;
    }
    i = j;
  }
  s = std::move(out);
}

SurfaceRow SurfaceRows::walk(double u) const {
  SurfaceRow row;
  const bool edge = half_w_ > 0.0 && std::abs(u) == half_w_;
  const Eigen::Vector3d inward =
      edge ? Eigen::Vector3d(-std::copysign(1.0, u) * c_.across) : Eigen::Vector3d::Zero();
  const size_t lines = static_cast<size_t>(segments_) + 1;
  row.rays = static_cast<long>(lines);

  // The run being walked: its last line hit, its arc length so far and how
  // many steps (multiples of the along step, as plan_slices resamples) it has.
  bool in_run = false;
  int run = -1;
  long steps = 0;
  Eigen::Vector3d last_p = Eigen::Vector3d::Zero();
  double last_v = 0.0, last_s = 0.0;
  raycast::Hit last_hit;
  const auto add = [&](double v, const raycast::Hit& hit, bool own_ray) {
    row.samples.push_back({v, hit, run, 0, own_ray, !own_ray});
  };
  const auto end_run = [&] {
    if (!in_run) return;
    in_run = false;
    if (!(along_ > 0.0 && last_s > 0.0)) return;
    // A step within round-off past the end lands on the end; the end itself
    // is added when the remainder exceeds half a step.
    const auto count = static_cast<long>(std::floor(last_s / along_ + 1e-9));
    if (steps < count) add(last_v, last_hit, false);
    if (last_s - static_cast<double>(count) * along_ > 0.5 * along_) add(last_v, last_hit, false);
  };

  // The last line ray: no waypoint, a waypoint inside the region, or one outside it.
  enum class Line { none, inside, outside };
  Line prev = Line::none;
  double prev_v = 0.0;
  raycast::Hit prev_hit;
  std::vector<raycast::Hit> tiles, raw;
  for (size_t a = 0; a < lines; a += kLineChunk) {
    const size_t b = std::min(lines, a + kLineChunk);
    // One line ray more on either side: recovery asks whether a neighbour hit.
    const size_t lo = a > 0 ? a - 1 : 0, hi = std::min(lines, b + 1);
    // The chunk as a 4-row grid whose 4 x 4 tiles are 16 consecutive line
    // rays: coherent packets, as the plain grid casts.
    raycast::RayGrid grid;
    grid.rows = 4;
    grid.cols = static_cast<int>((hi - lo + 3) / 4);
    grid.corner = origin(u, line_v(lo));
    grid.step_row = line_step_ * c_.row_dir;
    grid.step_col = 4.0 * line_step_ * c_.row_dir;
    grid.direction = c_.direction;
    grid.t_max = t_max_;
    tiles.resize(4 * static_cast<size_t>(grid.cols));
    scene_.intersect_grid(grid, tiles);
    raw.resize(hi - lo);
    for (size_t i = 0; i < raw.size(); ++i)
      raw[i] = tiles[(i % 4) * static_cast<size_t>(grid.cols) + i / 4];
    const size_t first_new = row.samples.size();
    // A hit the run takes at v (a line ray's, or the region's border).
    const auto take = [&](double v, raycast::Hit hit) {
      const raycast::Ray ray{origin(u, v), c_.direction, t_max_};
      raycast::refine_hit(c_.mesh, ray, hit);
      const Eigen::Vector3d p = ray.origin + hit.t * ray.direction;
      const double d = (p - last_p).norm();
      if (in_run && d > along_) end_run();  // a wall or step edge the line rays cannot see
      if (!in_run) {
        in_run = true;
        ++run;
        steps = 0;
        last_s = 0.0;
        add(v, hit, false);
      } else {
        const double s = last_s + d;
        for (double target = static_cast<double>(steps + 1) * along_; target <= s;
             target = static_cast<double>(steps + 1) * along_) {
          ++steps;
          if (target == s)
            add(v, hit, false);
          else
            add(last_v + (target - last_s) / d * (v - last_v), {}, true);
        }
        last_s = s;
      }
      last_p = p;
      last_v = v;
      last_hit = hit;
    };
    for (size_t j = a; j < b; ++j) {
      const raycast::Ray ray{origin(u, line_v(j)), c_.direction, t_max_};
      raycast::Hit hit = raw[j - lo];
      if (!hit.is_hit() && recover(ray, j > 0 && raw[j - 1 - lo].is_hit(),
                                   j + 1 < lines && raw[j + 1 - lo].is_hit(), inward, hit))
        ++row.grazing;
      const Outcome outcome = classify(c_, hit);
      const double v = line_v(j);
      if (outcome != Outcome::waypoint) {
        row.misses += outcome == Outcome::miss ? 1 : 0;
        row.back_faces += outcome == Outcome::back_face ? 1 : 0;
        end_run();
        prev = Line::none;
        continue;
      }
      // Across the region's border (not a hole or an edge of the part) the
      // run starts or ends exactly on it.
      if (!inside(u, v, hit)) {
        if (prev == Line::inside) {
          const auto [bv, bh] = border(row, u, prev_v, prev_hit, v);
          take(bv, bh);
        }
        end_run();
        prev = Line::outside;
        prev_v = v;
        prev_hit = hit;
        continue;
      }
      if (prev == Line::outside) {
        const auto [bv, bh] = border(row, u, v, hit, prev_v);
        take(bv, bh);
      }
      take(v, hit);
      prev = Line::inside;
      prev_v = v;
      prev_hit = hit;
    }
    cast_own_rays(row, first_new, u, inward);
  }
  end_run();
  cut_at_region_border(row, u);

  // col: +1 along a run, +2 across a gap (a new run or a dropped sample).
  int col = -1;
  bool gap = false;
  int last_run = -1;
  size_t kept = 0;
  for (Sample& sample : row.samples) {
    if (!sample.ok) {
      gap = true;
      continue;
    }
    col += col >= 0 && (gap || sample.run != last_run) ? 2 : 1;
    sample.col = col;
    gap = false;
    last_run = sample.run;
    row.samples[kept++] = sample;
  }
  row.samples.resize(kept);
  return row;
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

ApproachStats plan_ray_grid_surface(const Mesh& mesh, const raycast::Scene& scene,
                                    const Approach& approach, const PlanOptions& options,
                                    int segment, std::vector<Waypoint>& out) {
  const std::vector<double> us = surface_row_positions(mesh, scene, approach, options);
  const Eigen::Matrix3d& R = approach.T_world_approach.linear();
  const ShadingNormals normals(mesh, options.crease_angle_rad);
  const HitContext context{mesh, normals, options, -R.col(2), R.col(1), R.col(0)};
  const SurfaceRows walker(scene, context, approach, surface_steps(approach)[1]);

  std::vector<SurfaceRow> rows(us.size());
  tbb::parallel_for(size_t{0}, us.size(), [&](size_t r) { rows[r] = walker.walk(us[r]); });

  ApproachStats stats;
  stats.misses_per_row.assign(us.size(), 0);
  std::vector<size_t> row_start(us.size() + 1, 0);
  std::vector<int> row_index(us.size(), -1);
  int made = 0;
  for (size_t r = 0; r < us.size(); ++r) {
    const SurfaceRow& row = rows[r];
    stats.rays += row.rays;
    stats.misses += row.misses;
    stats.back_faces += row.back_faces;
    stats.grazing_hits += row.grazing;
    stats.misses_per_row[r] = static_cast<int>(row.misses);
    row_start[r + 1] = row_start[r] + row.samples.size();
    if (!row.samples.empty()) row_index[r] = made++;
  }
  stats.hits = static_cast<long>(row_start.back());

  const size_t first = out.size();
  reserve_with_huge_pages(out, first + row_start.back());
  out.resize(first + row_start.back());
  tbb::parallel_for(size_t{0}, us.size(), [&](size_t r) {
    size_t slot = first + row_start[r];
    for (const Sample& sample : rows[r].samples) {
      const raycast::Ray ray{walker.origin(us[r], sample.v), context.direction,
                             approach.max_distance_m};
      Waypoint& w = out[slot++];
      build_waypoint(context, ray, sample.hit, w);
      w.segment = segment;
      w.row = row_index[r];
      w.col = sample.col;
      w.u = us[r];
      w.v = sample.v;
    }
  });
  return stats;
}

}  // namespace nde5d::plan
