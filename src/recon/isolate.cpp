#include "nde5d/recon/isolate.hpp"

#include "voxel_key.hpp"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/utility/Logging.h>
#include <open3d/utility/Random.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "nde5d/core/error.hpp"
#include "nde5d/recon/clean.hpp"

namespace nde5d::recon {

namespace {

namespace o3d = open3d::geometry;

// A grid cell: the mean of the points in it and the band their views' noise
// allows about a plane through it.
struct Grid {
  std::vector<Eigen::Vector3d> centres;
  std::vector<Eigen::Vector3d> normals;
  std::vector<size_t> points;             // per cell
  std::vector<double> band;               // per cell
  std::vector<std::vector<int>> cell_of;  // per view, per point
  std::vector<Eigen::Vector3i> coords;    // per cell
  std::unordered_map<std::uint64_t, int> index;

  [[nodiscard]] int find(const Eigen::Vector3i& c) const {
    const auto it = index.find(voxel_key(c));
    return it == index.end() ? -1 : it->second;
  }
};

// The cells of the points of `views` whose mask is true (all when `keep`
// is null); a dropped point's cell is -1. Normals only when asked: the
// plane search needs them, clustering does not.
Grid make_grid(const std::vector<const View*>& views, const std::vector<ViewScale>& scales,
               double pooled_noise, double g, const std::optional<double>& fixed_band,
               const std::vector<std::vector<bool>>* keep, bool with_normals) {
  Grid grid;
  std::vector<double> noise_sum;
  std::vector<Eigen::Matrix3d> second;  // per cell: sum of p p^T, p about `origin`
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const View* v : views)
    if (!v->cloud.points.empty()) {
      origin = v->cloud.points.front();
      break;
    }
  grid.cell_of.resize(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewScale measured = scales[v].noise_m > 0 ? scales[v] : ViewScale{0, pooled_noise, 0, 0};
    const auto& pts = views[v]->cloud.points;
    grid.cell_of[v].assign(pts.size(), -1);
    for (size_t i = 0; i < pts.size(); ++i) {
      if (keep && !(*keep)[v][i]) continue;
      const Eigen::Vector3d p = pts[i] - origin;
      const Eigen::Vector3i cell = (p / g).array().floor().cast<int>();
      const auto [it, fresh] =
          grid.index.try_emplace(voxel_key(cell), static_cast<int>(grid.centres.size()));
      if (fresh) {
        grid.centres.emplace_back(Eigen::Vector3d::Zero());
        grid.points.push_back(0);
        noise_sum.push_back(0.0);
        grid.coords.push_back(cell);
        if (with_normals) second.emplace_back(Eigen::Matrix3d::Zero());
      }
      const auto c = static_cast<size_t>(it->second);
      grid.centres[c] += p;
      if (with_normals) second[c] += p * p.transpose();
      ++grid.points[c];
      noise_sum[c] += measured.noise_at(views[v]->depth_of(pts[i]));
      grid.cell_of[v][i] = it->second;
    }
  }
  // A cell's normal is that of the points in it and its 26 neighbours,
  // from the summed moments: 1.5 cells around, sharp enough that a wall's
  // foot is not tilted by the floor it stands on.
  if (with_normals) {
    grid.normals.resize(grid.centres.size());
    tbb::parallel_for(size_t{0}, grid.centres.size(), [&](size_t c) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
      double count = 0;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const int found = grid.find(grid.coords[c] + Eigen::Vector3i(dx, dy, dz));
            if (found < 0) continue;
            const auto k = static_cast<size_t>(found);
            sum += grid.centres[k];
            sum2 += second[k];
            count += static_cast<double>(grid.points[k]);
          }
      const Eigen::Vector3d mean = sum / count;
      const Eigen::Matrix3d cov = sum2 / count - mean * mean.transpose();
      grid.normals[c] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    });
  }
  grid.band.resize(grid.centres.size());
  for (size_t c = 0; c < grid.centres.size(); ++c) {
    const auto n = static_cast<double>(grid.points[c]);
    grid.centres[c] = grid.centres[c] / n + origin;
    grid.band[c] = fixed_band ? *fixed_band : std::max(3.0 * noise_sum[c] / n, g);
  }
  return grid;
}

struct Aim {
  Eigen::Vector3d origin, axis;
};

// The cell a view's optical axis meets first: the nearest in front among
// those within 1.5 cells of the axis, else the one closest to the axis.
template <typename Usable>
int first_hit(const Grid& grid, const Aim& aim, double g, Usable usable) {
  int best_near = -1, best_any = -1;
  double t_near = std::numeric_limits<double>::infinity();
  double perp_any = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < grid.centres.size(); ++c) {
    if (!usable(c)) continue;
    const Eigen::Vector3d d = grid.centres[c] - aim.origin;
    const double t = d.dot(aim.axis);
    if (t <= 0) continue;
    const double perp = (d - t * aim.axis).norm();
    if (perp < 1.5 * g && t < t_near) {
      t_near = t;
      best_near = static_cast<int>(c);
    }
    if (perp < perp_any) {
      perp_any = perp;
      best_any = static_cast<int>(c);
    }
  }
  return best_near >= 0 ? best_near : best_any;
}

// RANSAC's plane comes from three noisy cells: over a 1.5 m table a tilt
// of a few tenths of a degree puts its far edge outside the band. A few
// least-squares refits on the cells within the band, facing along it, fix it.
Eigen::Vector4d refit(const Grid& grid, const std::vector<size_t>& ids, Eigen::Vector4d plane) {
  for (int it = 0; it < 3; ++it) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<size_t> in;
    for (size_t c : ids)
      if (std::abs(plane.head<3>().dot(grid.centres[c]) + plane[3]) < grid.band[c] &&
          std::abs(grid.normals[c].dot(plane.head<3>())) >= 0.5) {
        in.push_back(c);
        mean += grid.centres[c];
      }
    if (in.size() < 3) break;
    mean /= static_cast<double>(in.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (size_t c : in) cov += (grid.centres[c] - mean) * (grid.centres[c] - mean).transpose();
    Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    if (n.dot(plane.head<3>()) < 0) n = -n;
    plane << n, -n.dot(mean);
  }
  return plane;
}

// A support has nothing under it: of the cells still in the cloud whose
// projection falls within the plane's outline (its inliers' footprint,
// grown by a margin), those beyond its band on the side away from the
// cameras. A box's top or a bracket's leg has the table under its edges.
constexpr double kMaxBeneath = 0.05;  // of the plane's cells

size_t cells_beneath(const Grid& grid, const std::vector<bool>& alive,
                     const std::vector<bool>& on_plane, const Eigen::Vector4d& plane, double g) {
  const Eigen::Vector3d normal = plane.head<3>();
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  const double cell = std::max(4.0 * g, 0.01);
  const auto key = [&](const Eigen::Vector3d& p, int du, int dv) {
    const auto a = static_cast<std::int64_t>(std::floor(p.dot(u) / cell)) + du;
    const auto b = static_cast<std::int64_t>(std::floor(p.dot(v) / cell)) + dv;
    return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(b & 0xFFFFFFFF);
  };
  std::unordered_set<std::uint64_t> outline;
  for (size_t c = 0; c < grid.centres.size(); ++c)
    if (on_plane[c])
      for (int du = -1; du <= 1; ++du)
        for (int dv = -1; dv <= 1; ++dv) outline.insert(key(grid.centres[c], du, dv));
  size_t beneath = 0;
  for (size_t c = 0; c < grid.centres.size(); ++c)
    if (alive[c] && !on_plane[c] && normal.dot(grid.centres[c]) + plane[3] < -grid.band[c] &&
        outline.count(key(grid.centres[c], 0, 0)))
      ++beneath;
  return beneath;
}

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * fraction);
  return text;
}

// Points kept this close to a removed support (in bands) are `low`: a
// wall's foot, or the support's own noise tail and flying pixels, which
// would otherwise join everything on the table into one cluster.
constexpr double kLowBands = 2.0;
constexpr int kFaceNeighbours = 6;  // of the 26 around a cell, also just above the plane

// One view's supporting planes, largest first, removed; returns the mask
// of the points kept, and marks those kept close above a removed plane in
// `low`. A plane with things beneath it is a face (a box's top, a
// bracket's leg): kept, and left out of the next searches so that the
// table under it can still be found.
std::vector<bool> remove_support_planes(const View& view, const ViewScale& scale,
                                        double pooled_noise, double g, const SupportPlaneOptions& o,
                                        size_t index, std::vector<PlaneDecision>& decisions,
                                        std::vector<double>& bands, std::vector<bool>& low) {
  std::vector<Eigen::Vector4d> removed;
  const Grid grid = make_grid({&view}, {scale}, pooled_noise, g, o.distance_m, nullptr, true);
  const size_t n = grid.centres.size();
  std::vector<bool> alive(n, true), candidate(n, true);
  if (n < 3) return std::vector<bool>(view.cloud.points.size(), true);
  std::vector<double> sorted = grid.band;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(n / 2), sorted.end());
  const double band = sorted[n / 2];
  bands.push_back(band);
  for (int k = 0; k < o.max_planes; ++k) {
    std::vector<size_t> ids;
    for (size_t c = 0; c < n; ++c)
      if (alive[c] && candidate[c]) ids.push_back(c);
    if (ids.size() < 3) break;
    o3d::PointCloud pcd;
    for (size_t c : ids) pcd.points_.push_back(grid.centres[c]);
    open3d::utility::random::Seed(static_cast<int>(o.seed + static_cast<unsigned>(k)));
    const auto [model, sample_inliers] = pcd.SegmentPlane(band, 3, o.iterations);
    if (sample_inliers.empty() || !(model.head<3>().norm() > 0) || !model.allFinite()) break;
    Eigen::Vector4d plane = refit(grid, ids, model / model.head<3>().norm());
    // Toward the camera: it sees the side of a support that things stand on.
    if (plane.head<3>().dot(view.camera_position) + plane[3] < 0) plane = -plane;

    PlaneDecision d;
    d.view = index;
    d.plane = plane;
    std::vector<bool> on_plane(n, false);
    std::vector<size_t> walls;
    for (size_t c : ids) {
      if (std::abs(plane.head<3>().dot(grid.centres[c]) + plane[3]) >= grid.band[c]) continue;
      // A wall standing on the plane reaches into its band; it faces across.
      if (std::abs(grid.normals[c].dot(plane.head<3>())) < 0.5)
        walls.push_back(c);
      else
        on_plane[c] = true;
    }
    // Only a wall that rises out of the band is one; a noisy normal on the
    // table is not.
    {
      o3d::PointCloud above;
      for (size_t c = 0; c < n; ++c)
        if (alive[c] && plane.head<3>().dot(grid.centres[c]) + plane[3] >= grid.band[c])
          above.points_.push_back(grid.centres[c]);
      const o3d::KDTreeFlann tree(above);
      std::vector<int> idx;
      std::vector<double> d2;
      for (size_t c : walls) {
        if (!above.points_.empty() && tree.SearchRadius(grid.centres[c], 2.5 * g, idx, d2) > 0)
          ++d.wall_cells;
        else
          on_plane[c] = true;
      }
    }
    for (size_t c = 0; c < n; ++c) d.cells += on_plane[c] ? 1 : 0;
    d.fraction = static_cast<double>(d.cells) / static_cast<double>(n);
    if (d.fraction < o.min_fraction) {
      d.reason = "holds " + percent(d.fraction) + " of the view, under planes.min_fraction";
      decisions.push_back(d);
      break;  // the next planes are smaller still
    }
    d.cells_beneath = cells_beneath(grid, alive, on_plane, plane, g);
    if (static_cast<double>(d.cells_beneath) > kMaxBeneath * static_cast<double>(d.cells)) {
      d.reason = std::to_string(d.cells_beneath) +
                 " cells lie beneath it within its outline: a face of the part or of a fixture";
      for (size_t c = 0; c < n; ++c)
        if (on_plane[c]) candidate[c] = false;
    } else {
      d.removed = true;
      removed.push_back(plane);
      d.reason = "a support: holds " + percent(d.fraction) + " of the view, nothing beneath it";
      for (size_t c = 0; c < n; ++c)
        if (on_plane[c]) alive[c] = false;
    }
    decisions.push_back(d);
  }
  // Cells kept just above a removed plane. A face lying there (a thin
  // bracket leg on the table) has such cells all round; the support's
  // noise tail and flying pixels are scattered, and a wall's foot is a line.
  std::vector<bool> near(n, false), is_low(n, false);
  for (size_t c = 0; c < n; ++c)
    for (const Eigen::Vector4d& plane : removed) {
      // Signed, toward the cameras: what lies under a removed face is not
      // its noise.
      const double above = plane.head<3>().dot(grid.centres[c]) + plane[3];
      if (alive[c] && above > -grid.band[c] && above < kLowBands * grid.band[c]) near[c] = true;
    }
  for (size_t c = 0; c < n; ++c) {
    if (!near[c]) continue;
    int around = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int k = grid.find(grid.coords[c] + Eigen::Vector3i(dx, dy, dz));
          if (k >= 0 && static_cast<size_t>(k) != c && near[static_cast<size_t>(k)]) ++around;
        }
    is_low[c] = around < kFaceNeighbours;
  }
  std::vector<bool> keep(view.cloud.points.size());
  low.assign(keep.size(), false);
  for (size_t i = 0; i < keep.size(); ++i) {
    const auto c = static_cast<size_t>(grid.cell_of[0][i]);
    keep[i] = alive[c];
    low[i] = is_low[c];
  }
  return keep;
}

void check(const IsolateOptions& o) {
  const auto positive = [](const std::optional<double>& x, const char* field) {
    if (x && !(*x > 0 && std::isfinite(*x)))
      throw OptionError(field, "must be a positive length, got " + std::to_string(*x));
  };
  positive(o.grid_m, "grid");
  positive(o.planes.distance_m, "planes.distance");
  positive(o.clusters.eps_m, "clusters.eps");
  if (!(o.planes.min_fraction >= 0 && o.planes.min_fraction <= 1))
    throw OptionError("planes.min_fraction", "must be in [0, 1]");
  if (o.planes.max_planes < 0) throw OptionError("planes.max_planes", "must be at least 0");
  if (o.planes.iterations < 1) throw OptionError("planes.iterations", "must be at least 1");
  if (o.clusters.min_points < 1) throw OptionError("clusters.min_points", "must be at least 1");
  if (o.clusters.keep < 1) throw OptionError("clusters.keep", "must be at least 1");
  if (!(o.clusters.min_vote_fraction >= 0 && o.clusters.min_vote_fraction <= 1))
    throw OptionError("clusters.min_vote_fraction", "must be in [0, 1]");
}

}  // namespace

Isolation isolate_part(const std::vector<View>& views, const DataScale& scale,
                       const IsolateOptions& o) {
  check(o);
  Isolation out;
  for (const View& v : views) out.points_in += v.cloud.points.size();
  out.views = views;
  out.points_after_planes = out.points_out = out.points_in;
  if ((!o.planes.enabled && !o.clusters.enabled) || out.points_in < 30) return out;

  open3d::utility::VerbosityContextManager quiet(open3d::utility::VerbosityLevel::Error);
  quiet.Enter();
  const double g =
      o.grid_m.value_or(1.5 * std::max({scale.coarse_spacing_m, scale.spacing_m, 1e-4}));
  out.grid_m = g;
  std::vector<Aim> aims;
  for (const View& v : views)
    if (v.camera_axis.norm() > 0.5) aims.push_back({v.camera_position, v.camera_axis.normalized()});

  // Supporting planes, view by view: before registration each view's table
  // agrees with itself, but not with the others' by the hand-eye error.
  std::vector<std::vector<bool>> keep(views.size()), low(views.size());
  std::vector<double> bands;
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewScale measured = v < scale.views.size() ? scale.views[v] : ViewScale{};
    keep[v] = o.planes.enabled ? remove_support_planes(views[v], measured, scale.noise_m, g,
                                                       o.planes, v, out.planes, bands, low[v])
                               : std::vector<bool>(views[v].cloud.points.size(), true);
    low[v].resize(keep[v].size(), false);
  }
  if (!bands.empty()) {
    std::nth_element(bands.begin(), bands.begin() + static_cast<long>(bands.size() / 2),
                     bands.end());
    out.plane_band_m = bands[bands.size() / 2];
  }
  std::vector<const View*> all;
  for (const View& v : views) all.push_back(&v);
  std::vector<ViewScale> scales(views.size());
  for (size_t v = 0; v < views.size() && v < scale.views.size(); ++v) scales[v] = scale.views[v];
  const Grid grid = make_grid(all, scales, scale.noise_m, g, std::nullopt, &keep, false);
  const size_t n = grid.centres.size();
  out.cells = n;
  std::vector<bool> alive(n, true);
  const auto points_alive = [&] {
    size_t p = 0;
    for (size_t c = 0; c < n; ++c)
      if (alive[c]) p += grid.points[c];
    return p;
  };
  out.points_after_planes = points_alive();

  if (o.clusters.enabled) {
    out.cluster_eps_m = o.clusters.eps_m.value_or(3.0 * g);
    // A cell most of whose points lie just above a removed support is low.
    // Clusters are found among the cells above (the support's leftovers
    // would join everything on it), and a low cell then goes with the
    // cluster of the nearest cell above within reach of its band.
    std::vector<size_t> low_points(n, 0);
    for (size_t v = 0; v < views.size(); ++v)
      for (size_t i = 0; i < low[v].size(); ++i)
        if (low[v][i] && grid.cell_of[v][i] >= 0)
          ++low_points[static_cast<size_t>(grid.cell_of[v][i])];
    std::vector<bool> is_low(n);
    std::vector<size_t> ids, low_ids;
    for (size_t c = 0; c < n; ++c) {
      is_low[c] = 2 * low_points[c] > grid.points[c];
      (is_low[c] ? low_ids : ids).push_back(c);
    }
    if (ids.size() < static_cast<size_t>(o.clusters.min_points)) {  // a part flat on its support
      ids.insert(ids.end(), low_ids.begin(), low_ids.end());
      low_ids.clear();
    }
    out.low_cells = low_ids.size();
    o3d::PointCloud pcd;
    for (size_t c : ids) pcd.points_.push_back(grid.centres[c]);
    const std::vector<int> found =
        pcd.ClusterDBSCAN(out.cluster_eps_m, static_cast<size_t>(o.clusters.min_points));
    std::vector<int> label(n, -1);
    int clusters = 0;
    for (size_t k = 0; k < ids.size(); ++k) {
      label[ids[k]] = found[k];
      clusters = std::max(clusters, found[k] + 1);
      if (found[k] < 0) ++out.noise_cells;
    }
    if (!low_ids.empty() && !pcd.points_.empty()) {
      const o3d::KDTreeFlann tree(pcd);
      std::vector<int> nearest(1);
      std::vector<double> d2(1);
      for (size_t c : low_ids) {
        const double reach = out.cluster_eps_m + kLowBands * grid.band[c];
        if (tree.SearchKNN(grid.centres[c], 1, nearest, d2) == 1 && d2[0] <= reach * reach)
          label[c] = found[static_cast<size_t>(nearest[0])];
        if (label[c] < 0) ++out.low_cells_dropped;
      }
    }
    std::vector<ClusterDecision> stats(static_cast<size_t>(clusters));
    std::vector<Eigen::Vector3d> lo(stats.size(), Eigen::Vector3d::Constant(1e300));
    std::vector<Eigen::Vector3d> hi(stats.size(), Eigen::Vector3d::Constant(-1e300));
    for (size_t c = 0; c < n; ++c) {
      if (label[c] < 0) continue;
      ClusterDecision& s = stats[static_cast<size_t>(label[c])];
      ++s.cells;
      s.points += grid.points[c];
      s.centroid += grid.centres[c];
      lo[static_cast<size_t>(label[c])] =
          lo[static_cast<size_t>(label[c])].cwiseMin(grid.centres[c]);
      hi[static_cast<size_t>(label[c])] =
          hi[static_cast<size_t>(label[c])].cwiseMax(grid.centres[c]);
    }
    for (ClusterDecision& s : stats)
      s.centroid /= static_cast<double>(std::max<size_t>(s.cells, 1));
    // Each view's vote is shared among the clusters in proportion to their
    // cells within 10 degrees of its optical axis (what the middle of its
    // image shows); a view whose cone holds nothing votes for the cluster
    // its axis passes closest to.
    const double cos_cone = std::cos(10.0 * 3.14159265358979 / 180.0);
    for (const Aim& a : aims) {
      std::vector<double> in_cone(stats.size(), 0.0);
      double total = 0;
      for (size_t c = 0; c < n; ++c) {
        if (label[c] < 0) continue;
        const Eigen::Vector3d d = grid.centres[c] - a.origin;
        if (d.dot(a.axis) > cos_cone * d.norm()) {
          in_cone[static_cast<size_t>(label[c])] += 1.0;
          total += 1.0;
        }
      }
      if (total == 0) {
        const int hit = first_hit(grid, a, g, [&](size_t c) { return label[c] >= 0; });
        if (hit < 0) continue;
        in_cone[static_cast<size_t>(label[static_cast<size_t>(hit)])] = total = 1.0;
      }
      ++out.aimed_views;
      for (size_t k = 0; k < stats.size(); ++k) stats[k].votes += in_cone[k] / total;
    }
    std::vector<size_t> order(stats.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return stats[a].cells != stats[b].cells ? stats[a].cells > stats[b].cells : a < b;
    });
    double top_votes = 0;
    for (const ClusterDecision& s : stats) top_votes = std::max(top_votes, s.votes);
    const bool by_aim = o.clusters.select == ClusterSelect::aimed && top_votes > 0;
    for (size_t rank = 0; rank < order.size(); ++rank) {
      ClusterDecision& s = stats[order[rank]];
      if (!by_aim) {
        s.kept = rank < static_cast<size_t>(o.clusters.keep);
        s.reason = s.kept ? (o.clusters.select == ClusterSelect::aimed
                                 ? "no view's optical axis is known: kept the largest"
                                 : "among the largest clusters.keep")
                          : "smaller than the clusters kept";
        continue;
      }
      s.kept = s.votes > 0 && s.votes >= o.clusters.min_vote_fraction * top_votes;
      char votes[64];
      std::snprintf(votes, sizeof votes, "%.2f of %zu views' aim", s.votes, out.aimed_views);
      s.reason = s.kept         ? std::string(votes) + " is on it"
                 : s.votes == 0 ? "no view aims at it"
                                : std::string(votes) + " is on it, under " +
                                      percent(o.clusters.min_vote_fraction) +
                                      " of the most aimed-at cluster's";
    }
    if (by_aim) {
      // Pieces of the part the camera saw apart from the rest (a pocket's
      // floor, an edge past a shadow) lie within the part's bounds.
      Eigen::Vector3d part_lo = Eigen::Vector3d::Constant(1e300), part_hi = -part_lo;
      for (size_t k = 0; k < stats.size(); ++k)
        if (stats[k].kept) {
          part_lo = part_lo.cwiseMin(lo[k]);
          part_hi = part_hi.cwiseMax(hi[k]);
        }
      const Eigen::Vector3d margin = Eigen::Vector3d::Constant(out.cluster_eps_m);
      for (size_t k = 0; k < stats.size(); ++k)
        if (!stats[k].kept && (lo[k].array() >= (part_lo - margin).array()).all() &&
            (hi[k].array() <= (part_hi + margin).array()).all()) {
          stats[k].kept = true;
          stats[k].reason = "lies within the bounds of the clusters the views aim at";
        }
    }
    for (size_t c = 0; c < n; ++c)
      if (alive[c] && (label[c] < 0 || !stats[static_cast<size_t>(label[c])].kept))
        alive[c] = false;
    for (size_t k : order) out.clusters.push_back(stats[k]);
  }
  out.points_out = points_alive();

  for (size_t v = 0; v < views.size(); ++v) {
    std::vector<bool> keep_point(views[v].cloud.points.size());
    for (size_t i = 0; i < keep_point.size(); ++i)
      keep_point[i] = grid.cell_of[v][i] >= 0 && alive[static_cast<size_t>(grid.cell_of[v][i])];
    out.views[v].cloud = keep_points(views[v].cloud, keep_point);
  }
  quiet.Exit();
  return out;
}

}  // namespace nde5d::recon
