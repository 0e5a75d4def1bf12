#include "nde5d/plan/slice.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/plan/shading_normals.hpp"
#include "nde5d/plan/surface_frame.hpp"

namespace nde5d::plan {

namespace {

// Steeper than this (|t.x| < 0.2, ~78°) the planes stop closing up, so a
// near-vertical wall cannot turn one approach into thousands of rows.
constexpr double kMinRate = 0.2;
// Fine planes per row step for measuring dx/ds: a slope change is located
// to step/8, so a row straddling a kink is off by at most ~step/16.
constexpr int kFinePerStep = 8;
constexpr long kMaxFinePlanes = long{1} << 20;

// Row and along-row spacing; 0 means a single row (at x = 0) or a single
// point (at y = 0), as the ray grid does for a size of 0 or a count of 1.
struct Steps {
  double row = 0.0;
  double along = 0.0;
};

Steps steps_of(const Approach& a) {
  NDE5D_ASSERT(a.resolution.has_value() != a.step_m.has_value());
  Steps s;
  if (a.resolution) {
    const auto [rows, cols] = *a.resolution;
    s.row = rows > 1 ? a.width_m / (rows - 1) : 0.0;
    s.along = cols > 1 ? a.height_m / (cols - 1) : 0.0;
  } else {
    s.row = (*a.step_m)[0];
    s.along = (*a.step_m)[1];
  }
  if (a.width_m <= 0.0) s.row = 0.0;
  if (a.height_m <= 0.0) s.along = 0.0;
  return s;
}

// One triangle's chord in one plane, oriented toward +approach y.
struct Chord {
  int face = -1;
  int side = 1;  // +1 faces the approach, -1 faces away
  uint64_t start_edge = 0, end_edge = 0;
  Eigen::Vector3d a, b;  // world
  double ya = 0, yb = 0, za = 0, zb = 0;
  double rate = 1.0;  // |t.x|: dx per metre on the surface across the row
};

uint64_t edge_key(int i, int j) {
  const auto lo = static_cast<uint64_t>(std::min(i, j));
  const auto hi = static_cast<uint64_t>(std::max(i, j));
  return lo << 32 | hi;
}

struct Context {
  Context(const Mesh& m, const raycast::Scene& s, const PlanOptions& o, const Approach& a)
      : mesh(m),
        scene(s),
        options(o),
        approach(a),
        ax(a.T_world_approach.linear().col(0)),
        ay(a.T_world_approach.linear().col(1)),
        az(a.T_world_approach.linear().col(2)) {}
  const Mesh& mesh;
  const raycast::Scene& scene;
  const PlanOptions& options;
  const Approach& approach;        // its polygon and face set bound the region
  Eigen::Vector3d ax, ay, az;      // approach axes in world
  std::vector<Eigen::Vector3d> q;  // vertices in approach coordinates
  Steps steps;
  // The planes' range along x: the rectangle's, narrowed to the polygon's
  // and the face set's extent, so the first and last rows lie on the
  // region's border; x_lo > x_hi when they do not overlap.
  double x_lo = 0.0, x_hi = 0.0;
  double y_lo = 0.0, y_hi = 0.0;  // the row window; [0, 0] for a single point per piece
  double max_distance = 0.0;
  double eps = 0.0;  // self-occlusion offset, well above float round-off at the mesh's size
  bool keep_back = false;
  // Faces by x-extent: bin k covers [-w/2 + k * bin_width, ...); a face is
  // listed in every bin its extent overlaps.
  double bin_width = 1.0;
  int bins = 1;
  std::vector<int> bin_offsets;
  std::vector<int> bin_faces;

  int bin_of(double x) const {
    const double k = std::floor((x - x_lo) / bin_width);
    return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(bins - 1)));
  }
  std::span<const int> faces_near(double c) const {
    const auto k = static_cast<size_t>(bin_of(c));
    return {bin_faces.data() + bin_offsets[k],
            static_cast<size_t>(bin_offsets[k + 1] - bin_offsets[k])};
  }
  Eigen::Vector3d world_normal(int face, int side) const {
    return side * face_normal_area(mesh, face).normalized();
  }
};

// Vertices exactly on a plane count as lying on the side of the rectangle's
// centre (the plane is nudged outward by an infinitesimal). Every edge then
// crosses or not as a whole, shared by both its faces, so no chord is lost or
// doubled; and a boundary edge lying on the first or last plane (a panel cut
// exactly at its edges) belongs to the faces inside, so that row is kept.
bool is_positive(double x, double c) { return c < 0.0 ? x > c : x >= c; }

bool cut_face(const Context& ctx, int f, double c, Chord& out) {
  const Eigen::Vector3i& t = ctx.mesh.triangles[static_cast<size_t>(f)];
  const std::array<bool, 3> s{is_positive(ctx.q[static_cast<size_t>(t[0])].x(), c),
                              is_positive(ctx.q[static_cast<size_t>(t[1])].x(), c),
                              is_positive(ctx.q[static_cast<size_t>(t[2])].x(), c)};
  if (s[0] == s[1] && s[1] == s[2]) return false;
  const Eigen::Vector3d& q0 = ctx.q[static_cast<size_t>(t[0])];
  const Eigen::Vector3d n =
      (ctx.q[static_cast<size_t>(t[1])] - q0).cross(ctx.q[static_cast<size_t>(t[2])] - q0);
  // Edge-on faces (and degenerate ones) are never what a ray along -z hits.
  if (!(n.z() != 0.0) || !std::isfinite(n.z())) return false;
  const int k = s[0] == s[1] ? 2 : (s[0] == s[2] ? 1 : 0);  // the lone vertex
  const int vk = t[k], vn = t[(k + 1) % 3], vp = t[(k + 2) % 3];
  // For a counter-clockwise face, walking along n x x (toward +y on a front
  // face) keeps the positive side on the right: the chord enters through the
  // edge before the lone vertex when that vertex is positive. This is
  // combinatorial, so it orients even a chord of zero length.
  std::pair<int, int> start{vp, vk}, end{vk, vn};
  if (!s[static_cast<size_t>(k)]) std::swap(start, end);
  out.side = n.z() > 0.0 ? 1 : -1;
  if (out.side < 0) std::swap(start, end);
  const auto point = [&](std::pair<int, int> e, Eigen::Vector3d& p, double& y, double& z) {
    // From the lower vertex index, so both faces of an edge get the same bits.
    const int lo = std::min(e.first, e.second), hi = std::max(e.first, e.second);
    const Eigen::Vector3d& ql = ctx.q[static_cast<size_t>(lo)];
    const Eigen::Vector3d& qh = ctx.q[static_cast<size_t>(hi)];
    const double u = std::clamp((c - ql.x()) / (qh.x() - ql.x()), 0.0, 1.0);
    const Eigen::Vector3d& pl = ctx.mesh.vertices[static_cast<size_t>(lo)];
    p = pl + u * (ctx.mesh.vertices[static_cast<size_t>(hi)] - pl);
    y = ql.y() + u * (qh.y() - ql.y());
    z = ql.z() + u * (qh.z() - ql.z());
  };
  point(start, out.a, out.ya, out.za);
  point(end, out.b, out.yb, out.zb);
  out.face = f;
  out.start_edge = edge_key(start.first, start.second);
  out.end_edge = edge_key(end.first, end.second);
  // The across-row tangent is x projected onto the face: |t.x| = sqrt(1 - n_x^2).
  out.rate = std::hypot(n.y(), n.z()) / n.norm();
  return true;
}

// The part of chord parameter [0, 1] whose y lies in [y_lo, y_hi].
bool clip_to_span(const Chord& ch, double y_lo, double y_hi, double& t0, double& t1) {
  if (ch.yb == ch.ya) {
    t0 = 0.0;
    t1 = 1.0;
    return ch.ya >= y_lo && ch.ya <= y_hi;
  }
  double ta = (y_lo - ch.ya) / (ch.yb - ch.ya);
  double tb = (y_hi - ch.ya) / (ch.yb - ch.ya);
  if (ta > tb) std::swap(ta, tb);
  t0 = std::max(0.0, ta);
  t1 = std::min(1.0, tb);
  return t0 <= t1;
}

bool clip_to_window(const Context& ctx, const Chord& ch, double& t0, double& t1) {
  return clip_to_span(ch, ctx.y_lo, ctx.y_hi, t0, t1);
}

// The stretches of plane x = c inside the row window and the region
// polygon, by increasing y (the polygon's edges crossed, half-open at their
// ends so a corner on the plane is crossed once).
std::vector<std::pair<double, double>> region_spans(const Context& ctx, double c) {
  const std::vector<Eigen::Vector2d>& poly = ctx.approach.region;
  if (poly.size() < 3) return {{ctx.y_lo, ctx.y_hi}};
  std::vector<double> ys;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d &p = poly[i], &q = poly[j];
    if ((p.x() <= c) != (q.x() <= c))
      ys.push_back(p.y() + (c - p.x()) / (q.x() - p.x()) * (q.y() - p.y()));
  }
  std::sort(ys.begin(), ys.end());
  std::vector<std::pair<double, double>> spans;
  for (size_t k = 0; k + 1 < ys.size(); k += 2) {
    const double lo = std::max(ys[k], ctx.y_lo), hi = std::min(ys[k + 1], ctx.y_hi);
    if (lo <= hi) spans.emplace_back(lo, hi);
  }
  return spans;
}

// Whether a surface point is what a ray from the approach plane along -z
// would reach first: within max_distance and nothing above it.
bool is_seen(const Context& ctx, const Eigen::Vector3d& p, double z, int face, int side) {
  if (z > 0.0 || z < -ctx.max_distance) return false;
  // Off the surface along its own normal, so the ray cannot graze its face in float.
  const Eigen::Vector3d from = p + ctx.eps * ctx.world_normal(face, side);
  return !ctx.scene.occluded(from, from - z * ctx.az, ctx.eps);
}

// Per-face visibility (from the centroid), only to weight the slope median.
class FaceVisibility {
 public:
  explicit FaceVisibility(const Context& ctx) : ctx_(ctx), state_(ctx.mesh.triangles.size(), 0) {}
  bool operator()(int f, int side) {
    std::atomic_ref<unsigned char> s(state_[static_cast<size_t>(f)]);
    const unsigned char known = s.load(std::memory_order_relaxed);
    if (known != 0) return known == 1;
    const Eigen::Vector3i& t = ctx_.mesh.triangles[static_cast<size_t>(f)];
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), qc = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      p += ctx_.mesh.vertices[static_cast<size_t>(t[k])] / 3.0;
      qc += ctx_.q[static_cast<size_t>(t[k])] / 3.0;
    }
    // The chord's own depth is checked by the caller; here only what lies above.
    const double z = std::clamp(qc.z(), -ctx_.max_distance, 0.0);
    const bool seen = is_seen(ctx_, p, z, f, side);
    s.store(seen ? 1 : 2, std::memory_order_relaxed);
    return seen;
  }

 private:
  const Context& ctx_;
  std::vector<unsigned char> state_;
};

// dx per metre across the rows at plane c: the length-weighted median of
// |t.x| over the region's chords (the flat majority wins over a kink's few
// faces), 1 where the plane cuts nothing.
double rate_at(const Context& ctx, double c, FaceVisibility& visible) {
  std::vector<std::pair<double, double>> rates;  // rate, weight
  double total = 0.0;
  for (const int f : ctx.faces_near(c)) {
    Chord ch;
    if (!cut_face(ctx, f, c, ch)) continue;
    if (ch.side < 0 && !ctx.keep_back) continue;
    double t0 = 0.0, t1 = 0.0;
    if (!clip_to_window(ctx, ch, t0, t1)) continue;
    const double z = ch.za + 0.5 * (t0 + t1) * (ch.zb - ch.za);
    if (z > 0.0 || z < -ctx.max_distance || !visible(f, ch.side)) continue;
    const double w = (ch.b - ch.a).norm() * (t1 - t0);
    rates.emplace_back(ch.rate, w);
    total += w;
  }
  if (rates.empty()) return 1.0;
  if (total <= 0.0) {  // a single point per piece: every chord through it counts once
    for (auto& r : rates) r.second = 1.0;
    total = static_cast<double>(rates.size());
  }
  std::sort(rates.begin(), rates.end());
  double sum = 0.0;
  for (const auto& [rate, w] : rates) {
    sum += w;
    if (sum >= 0.5 * total) return std::clamp(rate, kMinRate, 1.0);
  }
  return std::clamp(rates.back().first, kMinRate, 1.0);
}

// Plane positions along approach x; see the header for the rule.
std::vector<double> place_planes(const Context& ctx) {
  const double step = ctx.steps.row;
  if (step <= 0.0) return {0.0};
  if (ctx.x_lo > ctx.x_hi) return {};  // the polygon or face set misses the rectangle
  const double w = ctx.x_hi - ctx.x_lo;
  const long fine = std::clamp(static_cast<long>(std::ceil(w / step * kFinePerStep - 1e-9)),
                               long{1}, kMaxFinePlanes);
  std::vector<double> xs(static_cast<size_t>(fine) + 1), inv(xs.size());
  for (size_t j = 0; j < xs.size(); ++j)
    xs[j] = ctx.x_lo + w * static_cast<double>(j) / static_cast<double>(fine);
  xs.back() = ctx.x_hi;
  FaceVisibility visible(ctx);
  tbb::parallel_for(size_t{0}, xs.size(),
                    [&](size_t j) { inv[j] = 1.0 / rate_at(ctx, xs[j], visible); });
  // s[j]: metres on the surface from the first plane to fine plane j.
  std::vector<double> s(xs.size(), 0.0);
  for (size_t j = 1; j < xs.size(); ++j)
    s[j] = s[j - 1] + (xs[j] - xs[j - 1]) * 0.5 * (inv[j - 1] + inv[j]);
  const auto x_at = [&](double target) {
    const auto it = std::upper_bound(s.begin(), s.end(), target);
    const auto j = static_cast<size_t>(std::max<std::ptrdiff_t>(1, it - s.begin())) - 1;
    if (j + 1 >= s.size()) return ctx.x_hi;
    const double f = (target - s[j]) / (s[j + 1] - s[j]);
    return xs[j] + std::clamp(f, 0.0, 1.0) * (xs[j + 1] - xs[j]);
  };

  const double end = s.back();
  const double tol = 1e-9 * step;  // an exact multiple keeps its last row
  std::vector<double> planes;
  double last = 0.0;
  for (long k = 0;; ++k) {
    const double target = static_cast<double>(k) * step;
    if (target > end + tol) break;
    if (target >= end - tol) {
      planes.push_back(ctx.x_hi);
      last = end;
      break;
    }
    planes.push_back(k == 0 ? ctx.x_lo : x_at(target));
    last = target;
  }
  if (planes.back() < ctx.x_hi && end - last > 0.5 * step) planes.push_back(ctx.x_hi);
  return planes;
}

// A stretch of a cut on one face.
struct Sub {
  int face;
  Eigen::Vector3d a, b;
  double ya, yb;
};

struct Piece {
  std::vector<Sub> subs;
  int side = 1;
};

struct PlaneResult {
  std::vector<Waypoint> waypoints;
  long dropped_back = 0;
};

// The region's pieces of one plane's cut, by increasing y.
std::vector<Piece> region_pieces(const Context& ctx, double c, long& dropped_back) {
  std::vector<Chord> chords;
  for (const int f : ctx.faces_near(c)) {
    Chord ch;
    if (cut_face(ctx, f, c, ch)) chords.push_back(ch);
  }
  const size_t n = chords.size();

  // Join chords through shared edges: on a manifold edge one chord ends
  // where the next starts; anything else (a boundary, a non-manifold edge,
  // a silhouette between front and back faces) ends the chain.
  struct End {
    uint64_t edge;
    int chord;
    bool is_start;
  };
  std::vector<End> ends;
  ends.reserve(2 * n);
  for (size_t i = 0; i < n; ++i) {
    ends.push_back({chords[i].start_edge, static_cast<int>(i), true});
    ends.push_back({chords[i].end_edge, static_cast<int>(i), false});
  }
  std::sort(ends.begin(), ends.end(), [](const End& l, const End& r) {
    return l.edge != r.edge ? l.edge < r.edge
                            : (l.is_start != r.is_start ? r.is_start : l.chord < r.chord);
  });
  std::vector<int> next(n, -1), prev(n, -1);
  for (size_t i = 0; i < ends.size();) {
    size_t j = i;
    while (j < ends.size() && ends[j].edge == ends[i].edge) ++j;
    if (j - i == 2 && !ends[i].is_start && ends[i + 1].is_start) {
      const auto from = static_cast<size_t>(ends[i].chord);
      const auto to = static_cast<size_t>(ends[i + 1].chord);
      if (from != to && chords[from].side == chords[to].side) {
        next[from] = static_cast<int>(to);
        prev[to] = static_cast<int>(from);
      }
    }
    i = j;
  }

  std::vector<Piece> pieces;
  Piece current;
  const auto close = [&] {
    if (current.subs.empty()) return;
    if (current.side > 0 || ctx.keep_back)
      pieces.push_back(std::move(current));
    else
      ++dropped_back;
    current = Piece{};
  };
  const std::vector<std::pair<double, double>> spans = region_spans(ctx, c);
  std::vector<unsigned char> seen(n, 0);
  // One stretch [t0, t1] of a chord, in its visible parts of at most a step.
  const auto stretch = [&](const Chord& ch, double t0, double t1) {
    // Visibility per stretch of at most one along-row step, so a waypoint
    // is at most a step inside an occluded area on a coarse mesh.
    const double length = (ch.b - ch.a).norm() * (t1 - t0);
    const long parts = ctx.steps.along > 0.0
                           ? std::max(1L, static_cast<long>(std::ceil(length / ctx.steps.along)))
                           : 1L;
    for (long k = 0; k < parts; ++k) {
      const double s0 = t0 + (t1 - t0) * static_cast<double>(k) / static_cast<double>(parts);
      const double s1 = t0 + (t1 - t0) * static_cast<double>(k + 1) / static_cast<double>(parts);
      const double sm = 0.5 * (s0 + s1);
      const Eigen::Vector3d mid = ch.a + sm * (ch.b - ch.a);
      if (!is_seen(ctx, mid, ch.za + sm * (ch.zb - ch.za), ch.face, ch.side)) {
        close();
        continue;
      }
      current.side = ch.side;
      current.subs.push_back({ch.face, ch.a + s0 * (ch.b - ch.a), ch.a + s1 * (ch.b - ch.a),
                              ch.ya + s0 * (ch.yb - ch.ya), ch.ya + s1 * (ch.yb - ch.ya)});
    }
  };
  const auto walk = [&](size_t head) {
    for (auto i = static_cast<int>(head); i >= 0 && !seen[static_cast<size_t>(i)];
         i = next[static_cast<size_t>(i)]) {
      seen[static_cast<size_t>(i)] = 1;
      const Chord& ch = chords[static_cast<size_t>(i)];
      // A face outside the face set ends the piece at its edge: exactly on
      // the set's border.
      if (!in_face_region(ctx.approach, ch.face)) {
        close();
        continue;
      }
      // The chord's parts in the window and the polygon; the piece goes on
      // through a chord only if it is inside from end to end.
      std::vector<std::pair<double, double>> parts;  // by t (a back face's chord runs toward -y)
      for (const auto& [y0, y1] : spans)
        if (double t0 = 0.0, t1 = 0.0; clip_to_span(ch, y0, y1, t0, t1)) parts.emplace_back(t0, t1);
      std::sort(parts.begin(), parts.end());
      bool through = false;
      for (const auto& [t0, t1] : parts) {
        if (t0 > 0.0) close();
        stretch(ch, t0, t1);
        through = t1 >= 1.0;
        if (!through) close();
      }
      if (!through) close();
    }
    close();
  };
  for (size_t i = 0; i < n; ++i)
    if (prev[i] < 0) walk(i);
  // Only a numerically degenerate cut closes on itself (front chords rise in y).
  for (size_t i = 0; i < n; ++i)
    if (!seen[i]) walk(i);

  std::sort(pieces.begin(), pieces.end(), [](const Piece& l, const Piece& r) {
    const double a = l.subs.front().ya, b = r.subs.front().ya;
    return a != b ? a < b : l.subs.back().yb < r.subs.back().yb;
  });
  return pieces;
}

// Barycentric (u, v) of a point on `face`: p = (1 - u - v) p0 + u p1 + v p2.
std::pair<double, double> barycentric(const Mesh& mesh, int face, const Eigen::Vector3d& p) {
  const Eigen::Vector3i& t = mesh.triangles[static_cast<size_t>(face)];
  const Eigen::Vector3d& p0 = mesh.vertices[static_cast<size_t>(t[0])];
  const Eigen::Vector3d e1 = mesh.vertices[static_cast<size_t>(t[1])] - p0;
  const Eigen::Vector3d e2 = mesh.vertices[static_cast<size_t>(t[2])] - p0;
  const Eigen::Vector3d d = p - p0;
  const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
  const double denom = d11 * d22 - d12 * d12;
  if (!(denom > 0.0)) return {1.0 / 3.0, 1.0 / 3.0};
  double u = (d22 * e1.dot(d) - d12 * e2.dot(d)) / denom;
  double v = (d11 * e2.dot(d) - d12 * e1.dot(d)) / denom;
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0 - u);
  return {u, v};
}

struct Frames {
  const Context& ctx;
  const ShadingNormals& normals;
};

Waypoint make_waypoint(const Frames& fr, const Sub& sub, int side, double tau, double u_plane) {
  const Context& ctx = fr.ctx;
  const PlanOptions& o = ctx.options;
  const Eigen::Vector3d p = sub.a + tau * (sub.b - sub.a);
  const Eigen::Vector3d view = -ctx.az;
  Eigen::Vector3d n = ctx.world_normal(sub.face, side);
  if (o.orientation != Orientation::face) {
    const auto [bu, bv] = barycentric(ctx.mesh, sub.face, p);
    const Eigen::Vector3d smooth = side * fr.normals.at(sub.face, bu, bv);
    // At a silhouette the blend can turn away from the approach; the face is then the honest
    // normal.
    if (smooth.dot(view) < 0.0) n = smooth;
  }
  const Eigen::Matrix3d R = o.orientation == Orientation::fixed ? o.fixed_R_world_tool
                            : o.orientation == Orientation::ray
                                ? tool_rotation(view, ctx.ay, ctx.ax)
                                : tool_rotation(-n, ctx.ay, ctx.ax);
  Waypoint w;
  w.T_world_tool.linear() = R;
  w.T_world_tool.translation() = p - o.standoff_m * R.col(2);
  w.kind = WaypointKind::surface;
  w.u = u_plane;
  w.v = sub.ya + tau * (sub.yb - sub.ya);
  w.face = sub.face;
  w.normal = n;
  return w;
}

// Samples a piece from its start every `along` metres of 3D arc length.
void resample(const Frames& fr, const Piece& piece, double u_plane, int first_col,
              std::vector<Waypoint>& out) {
  std::vector<double> lengths(piece.subs.size());
  double total = 0.0;
  for (size_t i = 0; i < piece.subs.size(); ++i) {
    lengths[i] = (piece.subs[i].b - piece.subs[i].a).norm();
    total += lengths[i];
  }
  const double along = fr.ctx.steps.along;
  std::vector<double> targets{0.0};
  if (along > 0.0 && total > 0.0) {
    const auto count = static_cast<long>(std::floor(total / along + 1e-9));
    for (long j = 1; j <= count; ++j)
      targets.push_back(std::min(static_cast<double>(j) * along, total));
    if (total - static_cast<double>(count) * along > 0.5 * along) targets.push_back(total);
  }
  size_t i = 0;
  double before = 0.0;  // arc length up to the start of subs[i]
  int col = first_col;
  for (const double s : targets) {
    while (i + 1 < piece.subs.size() && before + lengths[i] < s) before += lengths[i++];
    const double tau = lengths[i] > 0.0 ? std::clamp((s - before) / lengths[i], 0.0, 1.0) : 0.0;
    Waypoint w = make_waypoint(fr, piece.subs[i], piece.side, tau, u_plane);
    w.col = col++;
    out.push_back(w);
  }
}

// The approach's vertices, steps, window and face bins: what cutting needs.
Context make_context(const Mesh& mesh, const raycast::Scene& scene, const Approach& approach,
                     const PlanOptions& options) {
  const Pose& T = approach.T_world_approach;
  Context ctx(mesh, scene, options, approach);
  ctx.steps = steps_of(approach);
  const double half_w = 0.5 * std::max(0.0, approach.width_m);
  const double half_h = 0.5 * std::max(0.0, approach.height_m);
  ctx.y_lo = ctx.steps.along > 0.0 ? -half_h : 0.0;
  ctx.y_hi = -ctx.y_lo;
  ctx.max_distance = approach.max_distance_m;
  ctx.keep_back = options.back_faces == BackFaces::keep;

  const Eigen::Matrix3d Rt = T.linear().transpose();
  const Eigen::Vector3d o = T.translation();
  ctx.q.resize(mesh.vertices.size());
  tbb::parallel_for(size_t{0}, mesh.vertices.size(),
                    [&](size_t i) { ctx.q[i] = Rt * (mesh.vertices[i] - o); });
  double extent = 0.0;
  for (const Eigen::Vector3d& p : mesh.vertices) extent = std::max(extent, p.cwiseAbs().maxCoeff());
  ctx.x_lo = -half_w;
  ctx.x_hi = half_w;
  if (approach.region.size() >= 3) {
    double lo = approach.region.front().x(), hi = lo;
    for (const Eigen::Vector2d& c : approach.region) {
      lo = std::min(lo, c.x());
      hi = std::max(hi, c.x());
    }
    ctx.x_lo = std::max(ctx.x_lo, lo);
    ctx.x_hi = std::min(ctx.x_hi, hi);
  }
  if (approach.face_mask) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t f = 0; f < mesh.triangles.size(); ++f)
      if ((*approach.face_mask)[f] != 0)
        for (int k = 0; k < 3; ++k) {
          const double x = ctx.q[static_cast<size_t>(mesh.triangles[f][k])].x();
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
    ctx.x_lo = std::max(ctx.x_lo, lo);
    ctx.x_hi = std::min(ctx.x_hi, hi);
  }
  // Float round-off at this size is ~6e-8 of it; this is 170 times that.
  ctx.eps = 1e-5 * std::max(extent, 1e-3);

  // Bucket faces by x-extent so a plane looks only at faces it can cut.
  ctx.bin_width = ctx.steps.row > 0.0 ? ctx.steps.row : 1.0;
  ctx.bins = ctx.steps.row > 0.0
                 ? static_cast<int>(std::min(
                       std::ceil(std::max(0.0, ctx.x_hi - ctx.x_lo) / ctx.bin_width), 1e8)) +
                       1
                 : 1;
  const size_t faces = mesh.triangles.size();
  std::vector<std::pair<int, int>> span(faces, {0, -1});
  tbb::parallel_for(size_t{0}, faces, [&](size_t f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    const double x0 = ctx.q[static_cast<size_t>(t[0])].x(),
                 x1 = ctx.q[static_cast<size_t>(t[1])].x(),
                 x2 = ctx.q[static_cast<size_t>(t[2])].x();
    const double lo = std::min({x0, x1, x2}), hi = std::max({x0, x1, x2});
    if (hi < ctx.x_lo || lo > ctx.x_hi) return;
    span[f] = {ctx.bin_of(lo), ctx.bin_of(hi)};
  });
  ctx.bin_offsets.assign(static_cast<size_t>(ctx.bins) + 1, 0);
  for (const auto& [b0, b1] : span)
    for (int b = b0; b <= b1; ++b) ++ctx.bin_offsets[static_cast<size_t>(b) + 1];
  for (size_t b = 1; b < ctx.bin_offsets.size(); ++b) ctx.bin_offsets[b] += ctx.bin_offsets[b - 1];
  ctx.bin_faces.resize(static_cast<size_t>(ctx.bin_offsets.back()));
  {
    std::vector<int> fill(ctx.bin_offsets.begin(), ctx.bin_offsets.end() - 1);
    for (size_t f = 0; f < faces; ++f)
      for (int b = span[f].first; b <= span[f].second; ++b)
        ctx.bin_faces[static_cast<size_t>(fill[static_cast<size_t>(b)]++)] = static_cast<int>(f);
  }
  return ctx;
}

}  // namespace

std::array<double, 2> surface_steps(const Approach& approach) {
  const Steps s = steps_of(approach);
  return {s.row, s.along};
}

std::vector<double> surface_row_positions(const Mesh& mesh, const raycast::Scene& scene,
                                          const Approach& approach, const PlanOptions& options) {
  return place_planes(make_context(mesh, scene, approach, options));
}

ApproachStats plan_slices(const Mesh& mesh, const raycast::Scene& scene, const Approach& approach,
                          const PlanOptions& options, int segment, std::vector<Waypoint>& out) {
  const Context ctx = make_context(mesh, scene, approach, options);
  const std::vector<double> planes = place_planes(ctx);
  const ShadingNormals normals(mesh, options.crease_angle_rad);
  const Frames frames{ctx, normals};

  // The spacing recursion is done (place_planes), so the cuts are independent.
  std::vector<PlaneResult> results(planes.size());
  tbb::parallel_for(size_t{0}, planes.size(), [&](size_t k) {
    PlaneResult& r = results[k];
    // A plane exactly on a boundary edge of the part (its edge at a whole
    // number of steps from the rectangle's) cuts it only along that edge,
    // which no face crosses: cut just beside it instead, on either side, so
    // the part's edge row is not lost (a full step of the part left unread).
    double c = planes[k];
    std::vector<Piece> pieces = region_pieces(ctx, c, r.dropped_back);
    const double nudge = 1e-6 * std::max(ctx.steps.row, ctx.eps);
    for (const double side : {1.0, -1.0}) {
      if (!pieces.empty()) break;
      const double beside = std::clamp(planes[k] + side * nudge, ctx.x_lo, ctx.x_hi);
      if (beside == planes[k]) continue;
      long dropped = 0;
      pieces = region_pieces(ctx, beside, dropped);
      if (!pieces.empty()) {
        c = beside;
        r.dropped_back = dropped;
      }
    }
    int col = 0;
    for (const Piece& piece : pieces) {
      resample(frames, piece, c, col, r.waypoints);
      col = r.waypoints.back().col + 2;  // a gap in col: the linker leaves and re-enters the row
    }
  });

  ApproachStats stats;
  stats.rays = static_cast<long>(planes.size());
  size_t total = 0;
  for (const PlaneResult& r : results) total += r.waypoints.size();
  out.reserve(out.size() + total);
  int row = 0;
  for (PlaneResult& r : results) {
    stats.back_faces += r.dropped_back;
    if (r.waypoints.empty()) {
      ++stats.misses;
      continue;
    }
    for (Waypoint& w : r.waypoints) {
      w.segment = segment;
      w.row = row;
      out.push_back(w);
    }
    stats.hits += static_cast<long>(r.waypoints.size());
    ++row;
  }
  return stats;
}

ApproachStats plan_slices(const Mesh& mesh, const Approach& approach, const PlanOptions& options,
                          int segment, std::vector<Waypoint>& out) {
  const raycast::Scene scene(mesh);
  return plan_slices(mesh, scene, approach, options, segment, out);
}

}  // namespace nde5d::plan
