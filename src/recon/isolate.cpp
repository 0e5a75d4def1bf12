#include "nde5d/recon/isolate.hpp"

#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/utility/Logging.h>
#include <open3d/utility/Random.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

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
  std::vector<size_t> points;     // per cell
  std::vector<double> band;       // per cell
  std::vector<std::vector<int>> cell_of;  // per view, per point
};

Grid make_grid(const std::vector<View>& views, const DataScale& scale, double g,
               const std::optional<double>& fixed_band) {
  Grid grid;
  std::unordered_map<std::uint64_t, int> index;
  std::vector<double> noise_sum;
  // 21 bits per axis: 2 million cells of a few millimetres is kilometres.
  const auto key = [g](const Eigen::Vector3d& p) {
    const auto axis = [g](double x) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / g)) + (1 << 20)) &
             0x1FFFFFu;
    };
    return axis(p.x()) | (axis(p.y()) << 21) | (axis(p.z()) << 42);
  };
  grid.cell_of.resize(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    const double noise = v < scale.views.size() && scale.views[v].noise_m > 0
                             ? scale.views[v].noise_m
                             : scale.noise_m;
    const auto& pts = views[v].cloud.points;
    grid.cell_of[v].resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto [it, fresh] = index.try_emplace(key(pts[i]), static_cast<int>(grid.centres.size()));
      if (fresh) {
        grid.centres.emplace_back(Eigen::Vector3d::Zero());
        grid.points.push_back(0);
        noise_sum.push_back(0.0);
      }
      const auto c = static_cast<size_t>(it->second);
      grid.centres[c] += pts[i];
      ++grid.points[c];
      noise_sum[c] += noise;
      grid.cell_of[v][i] = it->second;
    }
  }
  grid.band.resize(grid.centres.size());
  for (size_t c = 0; c < grid.centres.size(); ++c) {
    const auto n = static_cast<double>(grid.points[c]);
    grid.centres[c] /= n;
    grid.band[c] = fixed_band ? *fixed_band : std::max(3.0 * noise_sum[c] / n, g);
  }
  o3d::PointCloud pcd;
  pcd.points_ = grid.centres;
  pcd.EstimateNormals(o3d::KDTreeSearchParamHybrid(3.0 * g, 30));
  grid.normals = std::move(pcd.normals_);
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

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * fraction);
  return text;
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
  const double g = o.grid_m.value_or(
      1.5 * std::max({scale.coarse_spacing_m, scale.spacing_m, 1e-4}));
  out.grid_m = g;
  const Grid grid = make_grid(views, scale, g, o.planes.distance_m);
  const size_t n = grid.centres.size();
  out.cells = n;

  std::vector<Aim> aims;
  for (const View& v : views)
    if (v.camera_axis.norm() > 0.5) aims.push_back({v.camera_position, v.camera_axis.normalized()});

  std::vector<bool> alive(n, true);
  {
    std::vector<double> bands = grid.band;
    std::nth_element(bands.begin(), bands.begin() + static_cast<long>(n / 2), bands.end());
    out.plane_band_m = bands[n / 2];
  }

  // Supporting planes, largest first. A plane most views aim at is the
  // part's own face (a box's top, a bracket's leg): kept, and left out of
  // the next searches so that the table behind it can still be found.
  std::vector<bool> candidate(n, true);
  for (int k = 0; o.planes.enabled && k < o.planes.max_planes; ++k) {
    std::vector<size_t> ids;
    for (size_t c = 0; c < n; ++c)
      if (alive[c] && candidate[c]) ids.push_back(c);
    if (ids.size() < 3) break;
    o3d::PointCloud pcd;
    for (size_t c : ids) pcd.points_.push_back(grid.centres[c]);
    open3d::utility::random::Seed(static_cast<int>(o.planes.seed + static_cast<unsigned>(k)));
    const auto [model, sample_inliers] =
        pcd.SegmentPlane(out.plane_band_m, 3, o.planes.iterations);
    if (sample_inliers.empty() || !(model.head<3>().norm() > 0) || !model.allFinite()) break;
    Eigen::Vector4d plane = model / model.head<3>().norm();
    // Toward the cameras: they see the side of a support that things stand on.
    double side = 0;
    for (const Aim& a : aims) side += plane.head<3>().dot(a.origin) + plane[3];
    if (side < 0) plane = -plane;

    PlaneDecision d;
    d.plane = plane;
    std::vector<bool> on_plane(n, false);
    for (size_t c : ids) {
      if (std::abs(plane.head<3>().dot(grid.centres[c]) + plane[3]) >= grid.band[c]) continue;
      // A wall standing on the plane reaches into its band; it faces across.
      if (std::abs(grid.normals[c].dot(plane.head<3>())) < 0.5) {
        ++d.wall_cells;
        continue;
      }
      on_plane[c] = true;
      ++d.cells;
    }
    d.fraction = static_cast<double>(d.cells) / static_cast<double>(n);
    for (const Aim& a : aims) {
      const int hit = first_hit(grid, a, g, [&](size_t c) { return alive[c]; });
      if (hit >= 0 && on_plane[static_cast<size_t>(hit)]) ++d.aims_on_it;
    }
    if (d.fraction < o.planes.min_fraction) {
      d.reason = "holds " + percent(d.fraction) + " of the cloud, under planes.min_fraction";
      out.planes.push_back(d);
      break;  // the next planes are smaller still
    }
    if (!aims.empty() && 2 * d.aims_on_it > aims.size()) {
      d.reason = std::to_string(d.aims_on_it) + " of " + std::to_string(aims.size()) +
                 " views aim at it: a face of the part";
      for (size_t c = 0; c < n; ++c)
        if (on_plane[c]) candidate[c] = false;
    } else {
      d.removed = true;
      d.reason = "a support: holds " + percent(d.fraction) + " of the cloud, " +
                 std::to_string(d.aims_on_it) + " of " + std::to_string(aims.size()) +
                 " views aim at it";
      for (size_t c = 0; c < n; ++c)
        if (on_plane[c]) alive[c] = false;
    }
    out.planes.push_back(d);
  }
  const auto points_alive = [&] {
    size_t p = 0;
    for (size_t c = 0; c < n; ++c)
      if (alive[c]) p += grid.points[c];
    return p;
  };
  out.points_after_planes = points_alive();

  if (o.clusters.enabled) {
    out.cluster_eps_m = o.clusters.eps_m.value_or(3.0 * g);
    std::vector<size_t> ids;
    for (size_t c = 0; c < n; ++c)
      if (alive[c]) ids.push_back(c);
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
    std::vector<ClusterDecision> stats(static_cast<size_t>(clusters));
    std::vector<Eigen::Vector3d> lo(stats.size(), Eigen::Vector3d::Constant(1e300));
    std::vector<Eigen::Vector3d> hi(stats.size(), Eigen::Vector3d::Constant(-1e300));
    for (size_t c = 0; c < n; ++c) {
      if (label[c] < 0) continue;
      ClusterDecision& s = stats[static_cast<size_t>(label[c])];
      ++s.cells;
      s.points += grid.points[c];
      s.centroid += grid.centres[c];
      lo[static_cast<size_t>(label[c])] = lo[static_cast<size_t>(label[c])].cwiseMin(grid.centres[c]);
      hi[static_cast<size_t>(label[c])] = hi[static_cast<size_t>(label[c])].cwiseMax(grid.centres[c]);
    }
    for (ClusterDecision& s : stats) s.centroid /= static_cast<double>(std::max<size_t>(s.cells, 1));
    for (const Aim& a : aims) {
      const int hit = first_hit(grid, a, g, [&](size_t c) { return label[c] >= 0; });
      if (hit < 0) continue;
      ++out.aimed_views;
      ++stats[static_cast<size_t>(label[static_cast<size_t>(hit)])].votes;
    }
    std::vector<size_t> order(stats.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return stats[a].cells != stats[b].cells ? stats[a].cells > stats[b].cells : a < b;
    });
    size_t top_votes = 0;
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
      const double needed =
          std::max(1.0, o.clusters.min_vote_fraction * static_cast<double>(top_votes));
      s.kept = static_cast<double>(s.votes) >= needed;
      s.reason = s.kept ? std::to_string(s.votes) + " of " + std::to_string(out.aimed_views) +
                              " views aim at it"
                 : s.votes == 0 ? "no view aims at it"
                                : std::to_string(s.votes) + " views aim at it, fewer than " +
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
    std::vector<bool> keep(views[v].cloud.points.size());
    for (size_t i = 0; i < keep.size(); ++i)
      keep[i] = alive[static_cast<size_t>(grid.cell_of[v][i])];
    out.views[v].cloud = keep_points(views[v].cloud, keep);
  }
  quiet.Exit();
  return out;
}

}  // namespace nde5d::recon
