#include "nde5d/plan/coverage.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "nde5d/core/error.hpp"
#include "nde5d/core/point_tree.hpp"
#include "nde5d/plan/slice.hpp"

namespace nde5d::plan {

namespace {

// At most about this many surface samples, whatever the footprint: the
// sample spacing grows on a large region instead of the memory or the time.
constexpr double kMaxSamples = 8e6;
// A face is cut into at most this many strips per side.
constexpr int kMaxSubdivisions = 256;
// Readings looked at per sample for one on the sample's side of the
// surface, times the footprint's aspect ratio (an ellipse's covering reading
// may be farther than nearer ones beside it).
constexpr int kNeighbours = 8;
constexpr int kMaxNeighbours = 64;

struct Readings {
  PointTree points{{}};                  // surface points
  std::vector<Eigen::Vector3d> normals;  // outward (against tool z)
  std::vector<Eigen::Vector3d> xs, ys;   // tool x (along the row) and y
};

Readings readings_of(const Toolpath& path, double standoff_m) {
  Readings r;
  std::vector<Eigen::Vector3d> points;
  for (const Waypoint& w : path.waypoints) {
    if (w.kind != WaypointKind::surface) continue;
    const Eigen::Matrix3d R = w.T_world_tool.linear();
    points.push_back(w.T_world_tool.translation() + standoff_m * R.col(2));
    r.normals.push_back(-R.col(2));
    r.xs.push_back(R.col(0));
    r.ys.push_back(R.col(1));
  }
  r.points = PointTree(std::move(points));
  return r;
}

// The footprint's semi-axes along tool x and y (a circle: both the radius).
struct Footprint {
  double a = 0.0, b = 0.0;
  [[nodiscard]] int neighbours() const {
    const double aspect = std::max(a, b) / std::min(a, b);
    return std::min(kMaxNeighbours, static_cast<int>(std::ceil(kNeighbours * aspect)));
  }
};

// How far `p` lies from the nearest reading on its side of the surface
// (normal `n`), in footprints: sqrt((dx/a)^2 + (dy/b)^2) in the reading's
// tool frame, so <= 1 is covered; infinity when none of its nearest readings
// is on its side (one on the far side of a thin wall covers nothing here).
double footprints_away(const Readings& r, const Footprint& f, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& n, std::vector<std::uint32_t>& index,
                       std::vector<double>& d2) {
  r.points.nearest(p, static_cast<size_t>(f.neighbours()), index, d2);
  double best = std::numeric_limits<double>::infinity();
  for (const std::uint32_t i : index) {
    if (r.normals[i].dot(n) <= 0.0) continue;
    const Eigen::Vector3d d = p - r.points.point(i);
    const double x = d.dot(r.xs[i]) / f.a, y = d.dot(r.ys[i]) / f.b;
    best = std::min(best, std::sqrt(x * x + y * y));  // not hypot: 10^8 calls on a large part
  }
  return best;
}

// The approach rectangles a point may belong to, by its face's tests.
struct RegionTest {
  const std::vector<Approach>& approaches;
  bool keep_back_faces;
  std::vector<Pose> T_approach_world;  // inverted once, not per sample

  RegionTest(const std::vector<Approach>& a, bool keep) : approaches(a), keep_back_faces(keep) {
    for (const Approach& ap : a) T_approach_world.push_back(ap.T_world_approach.inverse());
  }

  // Approaches whose region may hold `face`: in their face set, facing them, within reach,
  // seen from them (tested at the centroid). Bit a for approach a.
  // `in` is the caller's, reused from face to face (a 10M-face part).
  void face_in(const Mesh& mesh, const raycast::Scene& scene, int face, double epsilon,
               std::vector<char>& in) const {
    in.assign(approaches.size(), 0);
    const Eigen::Vector3i t = mesh.triangles[static_cast<size_t>(face)];
    const Eigen::Vector3d c =
        (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
    const Eigen::Vector3d na = face_normal_area(mesh, face);
    if (na.norm() == 0.0) return;
    const Eigen::Vector3d n = na.normalized();
    for (size_t a = 0; a < approaches.size(); ++a) {
      const Approach& ap = approaches[a];
      if (!in_face_region(ap, face)) continue;
      const Eigen::Vector3d z = ap.T_world_approach.linear().col(2);
      const double facing = n.dot(z);
      if (!keep_back_faces && facing <= 0.0) continue;
      const double d = z.dot(ap.T_world_approach.translation() - c);
      if (!(d > 0.0 && d <= ap.max_distance_m)) continue;
      const Eigen::Vector3d off = (facing >= 0.0 ? 1.0 : -1.0) * epsilon * n;
      if (scene.occluded(c + off, c + d * z, epsilon)) continue;
      in[a] = 1;
    }
  }

  // Whether `p` projects into the region of approach `a` (its rectangle,
  // edge margin included: the footprints reach over it, and its polygon).
  [[nodiscard]] bool inside(size_t a, const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = T_approach_world[a] * p;
    return in_region(approaches[a], q.x(), q.y());
  }
};

struct Tally {
  double region = 0.0, covered = 0.0, worst = -1.0;
  size_t worst_face = 0;
  Eigen::Vector3d worst_at = Eigen::Vector3d::Zero();
  // Sums in a fixed order and ties to the lower face: the same report on
  // every run (parallel_deterministic_reduce splits the same way each time).
  void join(const Tally& o) {
    region += o.region;
    covered += o.covered;
    if (o.worst > worst || (o.worst == worst && o.worst_face < worst_face)) {
      worst = o.worst;
      worst_face = o.worst_face;
      worst_at = o.worst_at;
    }
  }
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

SpacingStats stats_of(const std::vector<double>& d, const std::vector<double>& step) {
  SpacingStats s;
  s.count = d.size();
  if (d.empty()) return s;
  double sum = 0.0;
  for (size_t i = 0; i < d.size(); ++i) {
    sum += d[i];
    if (step[i] > 0.0)
      s.max_deviation = std::max(s.max_deviation, std::abs(d[i] - step[i]) / step[i]);
  }
  s.mean_m = sum / static_cast<double>(d.size());
  s.p05_m = percentile(d, 0.05);
  s.p95_m = percentile(d, 0.95);
  return s;
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Along: consecutive cols of a row. Across: each reading to the polyline of
// the next row of its segment (its nearest point there and the two
// segments beside it), so rows whose points do not line up are measured
// between the rows, not between points.
void measure_spacing(const Toolpath& path, double standoff_m,
                     const std::vector<Approach>& approaches, CoverageReport& out) {
  struct Point {
    int col;
    Eigen::Vector3d p;
  };
  std::map<std::pair<int, int>, std::vector<Point>> rows;
  for (const Waypoint& w : path.waypoints) {
    if (w.kind != WaypointKind::surface) continue;
    rows[{w.segment, w.row}].push_back(
        {w.col, w.T_world_tool.translation() + standoff_m * w.T_world_tool.linear().col(2)});
  }
  for (auto& [key, points] : rows)
    std::sort(points.begin(), points.end(),
              [](const Point& a, const Point& b) { return a.col < b.col; });
  const auto step_of = [&](int segment, int k) {
    return segment >= 0 && static_cast<size_t>(segment) < approaches.size()
               ? surface_steps(approaches[static_cast<size_t>(segment)])[static_cast<size_t>(k)]
               : 0.0;
  };
  std::vector<double> along, along_step, across, across_step;
  for (const auto& [key, points] : rows) {
    for (size_t i = 0; i + 1 < points.size(); ++i) {
      if (points[i + 1].col - points[i].col != 1) continue;
      along.push_back((points[i + 1].p - points[i].p).norm());
      along_step.push_back(step_of(key.first, 1));
    }
    const auto next = rows.find({key.first, key.second + 1});
    if (next == rows.end() || next->second.empty()) continue;
    const std::vector<Point>& other = next->second;
    std::vector<Eigen::Vector3d> data;
    for (const Point& q : other) data.push_back(q.p);
    const PointTree tree(std::move(data));
    std::vector<std::uint32_t> index;
    std::vector<double> d2;
    for (const Point& pt : points) {
      tree.nearest(pt.p, 1, index, d2);
      if (index.empty()) continue;
      const size_t j = index[0];
      double d = std::sqrt(d2[0]);
      if (j > 0 && other[j].col - other[j - 1].col == 1)
        d = std::min(d, segment_distance(pt.p, other[j - 1].p, other[j].p));
      if (j + 1 < other.size() && other[j + 1].col - other[j].col == 1)
        d = std::min(d, segment_distance(pt.p, other[j].p, other[j + 1].p));
      across.push_back(d);
      across_step.push_back(step_of(key.first, 0));
    }
  }
  out.along = stats_of(along, along_step);
  out.across = stats_of(across, across_step);
  // Rows follow one another along tool y: the footprint's width across them.
  const double across_width = 2.0 * out.footprint_axes_m[1];
  if (!across.empty() && across_width > 0.0) {
    double overlap = 0.0;
    for (const double d : across) overlap += std::max(0.0, 1.0 - d / across_width);
    out.row_overlap = overlap / static_cast<double>(across.size());
  }
}

}  // namespace

CoverageReport measure_coverage(const Mesh& mesh, const raycast::Scene& scene,
                                const std::vector<Approach>& approaches, const Toolpath& path,
                                double standoff_m, const CoverageOptions& options,
                                bool keep_back_faces) {
  CoverageReport out;
  double largest_step = 0.0;
  for (const Approach& a : approaches)
    for (const double s : surface_steps(a)) largest_step = std::max(largest_step, s);
  if (options.footprint_m && options.ellipse_m)
    throw OptionError("plan.coverage", "give footprint or ellipse, not both");
  Footprint fp;
  if (options.ellipse_m) {
    fp = {(*options.ellipse_m)[0], (*options.ellipse_m)[1]};
  } else {
    fp.a = fp.b = options.footprint_m.value_or(0.75 * largest_step);
  }
  if (!(std::min(fp.a, fp.b) > 0.0) || !std::isfinite(std::max(fp.a, fp.b)))
    throw OptionError(options.ellipse_m ? "plan.coverage.ellipse" : "plan.coverage.footprint",
                      "must be > 0 (no approach has a step to derive it from)");
  out.footprint_m = fp.a;
  out.footprint_axes_m = {fp.a, fp.b};
  out.face_coverage.assign(mesh.triangles.size(), -1.0F);
  const double r = std::min(fp.a, fp.b);  // sets the sampling

  // Sample spacing: a third of the footprint, coarser only on a part too
  // large for kMaxSamples at that. A face is cut into k x k sub-triangles
  // (k^2 samples) with k from its longest edge, which on a fine mesh is more
  // than its area's share: the spacing grows until the faces' k^2 fit the
  // budget (or every face is down to one sample).
  const auto subdivisions = [&](size_t f, double spacing) {
    const Eigen::Vector3i tri = mesh.triangles[f];
    const Eigen::Vector3d a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]],
                          c = mesh.vertices[tri[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    // A sliver (a long face of little area) gets no more than its area needs.
    const double extent =
        std::min(longest, 4.0 * std::sqrt(face_normal_area(mesh, static_cast<int>(f)).norm()));
    return std::clamp(static_cast<int>(std::ceil(extent / spacing)), 1, kMaxSubdivisions);
  };
  const auto sum_over_faces = [&](const auto& of_face) {
    return tbb::parallel_deterministic_reduce(
        tbb::blocked_range<size_t>(0, mesh.triangles.size(), 4096), 0.0,
        [&](const tbb::blocked_range<size_t>& range, double sum) {
          for (size_t f = range.begin(); f != range.end(); ++f) sum += of_face(f);
          return sum;
        },
        std::plus<>());
  };
  const double area = sum_over_faces(
      [&](size_t f) { return 0.5 * face_normal_area(mesh, static_cast<int>(f)).norm(); });
  double spacing = std::max(r / 3.0, std::sqrt(2.0 * area / kMaxSamples));
  for (int pass = 0; pass < 4; ++pass) {
    const double samples = sum_over_faces([&](size_t f) {
      const double k = subdivisions(f, spacing);
      return k * k;
    });
    if (samples <= kMaxSamples || samples <= static_cast<double>(mesh.triangles.size())) break;
    spacing *= std::sqrt(samples / kMaxSamples);
  }
  const auto [lo, hi] = bounding_box(mesh);
  // Off the surface by far more than float round-off (Embree casts in float).
  const double epsilon = 1e-5 * std::max((hi - lo).norm(), 1e-3);

  const Readings readings = readings_of(path, standoff_m);
  const RegionTest region{approaches, keep_back_faces};
  const auto faces = [&](const tbb::blocked_range<size_t>& range, Tally t) {
    std::vector<std::uint32_t> index;
    std::vector<double> d2;
    std::vector<char> in;
    for (size_t f = range.begin(); f != range.end(); ++f) {
      region.face_in(mesh, scene, static_cast<int>(f), epsilon, in);
      if (std::none_of(in.begin(), in.end(), [](char c) { return c != 0; })) continue;
      const Eigen::Vector3i tri = mesh.triangles[f];
      const Eigen::Vector3d a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]],
                            c = mesh.vertices[tri[2]];
      const Eigen::Vector3d na = face_normal_area(mesh, static_cast<int>(f));
      // The side the first approach that holds the face sees (a kept back
      // face is read from behind, its readings' normals flipped).
      const size_t first = static_cast<size_t>(std::find(in.begin(), in.end(), 1) - in.begin());
      const double side =
          na.dot(approaches[first].T_world_approach.linear().col(2)) < 0.0 ? -1.0 : 1.0;
      const Eigen::Vector3d n = side * na.normalized();
      const int k = subdivisions(f, spacing);
      const double weight = 0.5 * na.norm() / (k * k);
      double face_region = 0.0, face_covered = 0.0;
      const auto sample = [&](double u, double v) {
        const Eigen::Vector3d p = a + u * (b - a) + v * (c - a);
        bool inside = false;
        for (size_t ap = 0; ap < in.size() && !inside; ++ap)
          inside = in[ap] != 0 && region.inside(ap, p);
        if (!inside) return;
        face_region += weight;
        const double d = footprints_away(readings, fp, p, n, index, d2);
        if (d <= 1.0) face_covered += weight;
        if (d > t.worst) {
          t.worst = d;
          t.worst_face = f;
          t.worst_at = p;
        }
      };
      // Centroids of the k x k sub-triangles: k(k+1)/2 upright, k(k-1)/2 inverted.
      for (int i = 0; i < k; ++i)
        for (int j = 0; i + j < k; ++j) {
          sample((i + 1.0 / 3.0) / k, (j + 1.0 / 3.0) / k);
          if (i + j < k - 1) sample((i + 2.0 / 3.0) / k, (j + 2.0 / 3.0) / k);
        }
      if (face_region <= 0.0) continue;
      t.region += face_region;
      t.covered += face_covered;
      out.face_coverage[f] = static_cast<float>(face_covered / face_region);
    }
    return t;
  };
  const Tally total =
      tbb::parallel_deterministic_reduce(tbb::blocked_range<size_t>(0, mesh.triangles.size(), 256),
                                         Tally{}, faces, [](Tally x, const Tally& y) {
                                           x.join(y);
                                           return x;
                                         });
  out.region_area_m2 = total.region;
  out.covered_area_m2 = total.covered;
  // An empty region (no approach sees the part) covers nothing.
  out.fraction = total.region > 0.0 ? total.covered / total.region : 0.0;
  for (const float c : out.face_coverage) out.region_faces += c >= 0.0F ? 1 : 0;
  if (total.worst > 1.0) {
    // In the smaller semi-axis (for a circle: twice the distance to the
    // nearest reading less the radius). With no reading at all the gap is
    // the region itself: its bounds' diagonal.
    out.largest_gap_m =
        std::isfinite(total.worst) ? 2.0 * (total.worst - 1.0) * r : (hi - lo).norm();
    out.largest_gap_at = total.worst_at;
  }
  measure_spacing(path, standoff_m, approaches, out);
  return out;
}

}  // namespace nde5d::plan
