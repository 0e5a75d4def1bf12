#include "nde5d/motion/link.hpp"

#include <spdlog/fmt/fmt.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace nde5d::motion {

namespace {

void require(bool ok, const std::string& field, const std::string& what, double value) {
  if (!ok) throw OptionError(field, fmt::format("{}, got {}", what, value));
}

// The linker's own clearance test. It is conservative where the path is in
// the air: a sample must clear `need + h`, so every point of the swept axis
// (within h of a sample) clears `need`. Near the part on scan and lead moves
// it asks what the design allows: the nose outside the part, the shaft at
// clearance at the sampled axis points. Inside or outside follows the rule
// of the certificate (safety.hpp): the side of the closest face where it is
// known, else the side carried along the chain of samples from the TCP,
// whose side comes from a ray along the tool axis. A sample inside a body
// is a hit however far it is from the surface.
class ClearanceTest {
 public:
  ClearanceTest(const Cell& cell, const SafetyOptions& o, double extra_m)
      : cell_(cell), o_(o), h_(o.sample_spacing_m()), extra_m_(extra_m) {
    const double face = o.probe.tcp_offset_m;
    // The chain: TCP, then at most h apart to the face and along the body.
    axis_m_.push_back(0.0);
    const auto fill = [&](double from, double to) {
      const int n = static_cast<int>(std::ceil((to - from) / h_));
      for (int k = 1; k <= n; ++k) axis_m_.push_back(from + (to - from) * k / n);
    };
    fill(0.0, face);
    fill(face, face + o.probe.length_m);
    nose_end_m_ = face + o.nose_m();
  }

  /// The first body a pose collides with, or -1.
  [[nodiscard]] int pose_hits(const Pose& T, bool contact) const {
    std::vector<char> inside = tcp_inside(T, contact);
    return pose_hits(T, contact, inside);
  }

  /// The first body the straight move a -> b collides with, or -1. A TCP
  /// that starts inside a body counts: no chain of samples would notice it.
  /// `ends_are_clear`: a and b were checked already (scan waypoints).
  [[nodiscard]] int move_hits(const Pose& a, const Pose& b, bool contact,
                              bool ends_are_clear = false) const {
    std::vector<char> inside = tcp_inside(a, contact);
    for (int k = 0; k < cell_.body_count(); ++k)
      if (inside[k] != 0) return k;
    const int steps = move_steps(a, b, o_.probe, h_);
    const int first = ends_are_clear ? 1 : 0;
    const int last = ends_are_clear ? steps - 1 : steps;
    for (int j = first; j <= last; ++j) {
      const int hit = pose_hits(interpolate(a, b, static_cast<double>(j) / steps), contact, inside);
      if (hit >= 0) return hit;
    }
    return -1;
  }

  /// A scan move's TCP line crosses the part or comes nearer than standoff
  /// - tolerance. A contact probe's line (that limit below 0) crosses the
  /// part on every convex stretch, and cuts it only deeper than the
  /// tolerance, as the certificate judges it.
  [[nodiscard]] bool line_cuts_part(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                    const Eigen::Vector3d& back) const {
    const double limit = o_.standoff_m - o_.standoff_tolerance_m;
    if (cell_.scene(0).occluded(p, q, 1e-9))
      return limit >= 0.0 ||
             cell_.line_depth(p, q, limit, back, need_radius(), 0.0625 * o_.standoff_tolerance_m)
                     .depth_m < limit;
    const int n = std::max(2, static_cast<int>(std::ceil((q - p).norm() / h_)));
    for (int j = 1; j < n; ++j) {
      const raycast::ClosestPoint c =
          cell_.scene(0).closest_point(p + (q - p) * (static_cast<double>(j) / n), limit);
      if (c.face >= 0 && c.distance < limit) return true;
    }
    return false;
  }

 private:
  const Cell& cell_;
  const SafetyOptions& o_;
  const double h_;
  const double extra_m_;
  [[nodiscard]] double need_radius() const {
    return std::max(h_, o_.probe.radius_m + o_.clearance_m + extra_m_ + h_);
  }
  // A contact probe's TCP on the part: inside it by no more than the
  // standoff tolerance (float round-off, or the tolerance the rules give),
  // which the certificate counts as on the surface.
  [[nodiscard]] bool touches_part(const Eigen::Vector3d& p) const {
    const SignedDistance sd = cell_.signed_distance(0, p, o_.standoff_tolerance_m);
    return sd.is_near && sd.distance_m <= o_.standoff_tolerance_m;
  }
  [[nodiscard]] std::vector<char> tcp_inside(const Pose& T, bool contact) const {
    std::vector<char> inside(cell_.body_count());
    for (int b = 0; b < cell_.body_count(); ++b)
      inside[b] = cell_.is_inside(b, T.translation(), -T.linear().col(2)) &&
                          !(contact && b == 0 && touches_part(T.translation()))
                      ? 1
                      : 0;
    return inside;
  }

  // Samples the chain of one pose; `inside` holds each body's side at the
  // previous pose's TCP and is left at this pose's TCP.
  [[nodiscard]] int pose_hits(const Pose& T, bool contact, std::vector<char>& inside) const {
    const double need = o_.probe.radius_m + o_.clearance_m + extra_m_;
    for (int b = 0; b < cell_.body_count(); ++b) {
      const bool near_part_ok = contact && b == 0;
      const double need_b = near_part_ok ? need : need + h_;
      char state = inside[b];
      for (size_t k = 0; k < axis_m_.size(); ++k) {
        const double a = axis_m_[k];
        // Radius >= h: no face lies unseen between two samples of the chain.
        const SignedDistance sd = cell_.signed_distance(b, axis_point(T, a), need_b + h_);
        if (sd.side != 0) state = sd.side < 0 ? 1 : 0;
        if (k == 0 && near_part_ok && sd.side < 0 && sd.distance_m <= o_.standoff_tolerance_m)
          state = 0;  // the TCP on the surface (touches_part)
        if (k == 0) inside[b] = state;
        if (a < o_.probe.tcp_offset_m) continue;  // TCP to face: not body
        if (state != 0) return b;                 // inside, however deep
        if (!sd.is_near) continue;
        const bool is_nose = near_part_ok && a < nose_end_m_;
        // As the certificate judges it: short by float round-off is met (the
        // nose's end sits exactly at the clearance above a flat part), and
        // in contact the body may come the standoff tolerance nearer the
        // part, as its TCP may sit that far into it.
        const double slack = near_part_ok ? o_.standoff_tolerance_m : 0.0;
        if (!is_nose && sd.distance_m < need_b - slack - cell_.round_off_m()) return b;
      }
    }
    return -1;
  }

  std::vector<double> axis_m_;
  double nose_end_m_ = 0.0;
};

Waypoint linking_waypoint(const Pose& T, WaypointKind kind, const Waypoint& of_run) {
  Waypoint w;
  w.T_world_tool = T;
  w.kind = kind;
  w.segment = of_run.segment;
  w.row = of_run.row;
  w.col = -1;
  return w;
}

Eigen::Vector3d outward(const Waypoint& w) {
  if (w.normal.squaredNorm() > 0.25) return w.normal.normalized();
  return -w.T_world_tool.linear().col(2);  // no normal recorded: back along the tool axis
}

Pose translated(const Pose& T, const Eigen::Vector3d& d) {
  Pose out = T;
  out.translation() += d;
  return out;
}

std::string where(const Waypoint& w) { return fmt::format("segment {} row {}", w.segment, w.row); }

double polyline_length(const Pose& start, const std::vector<Pose>& via, const Pose& end) {
  double length = 0.0;
  Eigen::Vector3d at = start.translation();
  for (const Pose& p : via) {
    length += (p.translation() - at).norm();
    at = p.translation();
  }
  return length + (end.translation() - at).norm();
}

// Point where the ray p + t u (t >= 0) meets the plane, or p itself when it
// is already on the safe side or the ray never gets there.
std::optional<Eigen::Vector3d> up_to_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& u,
                                           const SafePlane& plane) {
  const Eigen::Vector3d n = plane.normal.normalized();
  const double height = (p - plane.point_m).dot(n);
  if (height >= 0.0) return p;
  const double rate = u.dot(n);
  if (rate <= 1e-9) return std::nullopt;
  return p + (-height / rate) * u;
}

std::optional<Eigen::Vector3d> up_to_sphere(const Eigen::Vector3d& p, const Eigen::Vector3d& u,
                                            const SafeSphere& s) {
  const Eigen::Vector3d d = p - s.centre_m;
  if (d.norm() >= s.radius_m) return p;
  if (u.squaredNorm() < 0.25) return std::nullopt;
  // |d + t u|^2 = R^2, u unit: the positive root.
  const double b = d.dot(u);
  const double t = -b + std::sqrt(b * b - (d.squaredNorm() - s.radius_m * s.radius_m));
  return p + t * u;
}

Pose at(const Pose& rotation_of, const Eigen::Vector3d& p) {
  Pose out = rotation_of;
  out.translation() = p;
  return out;
}

}  // namespace

void validate(const LinkOptions& o, const std::string& prefix) {
  validate(o.safety, prefix);
  const std::string p = prefix + ".";
  require(std::isfinite(o.lead_m) && o.lead_m > 0.0, p + "lead", "must be a positive length",
          o.lead_m);
  require(std::isfinite(o.blend_radius_m) && o.blend_radius_m >= 0.0 &&
              o.blend_radius_m <= o.lead_m / 2.0,
          p + "blend_radius", "must be in [0, lead / 2]", o.blend_radius_m);
  require(std::isfinite(o.retract_height_m) && o.retract_height_m > 0.0, p + "retract_height",
          "must be a positive length", o.retract_height_m);
  require(o.retract_levels >= 1 && o.retract_levels <= 20, p + "retract_levels", "must be in 1..20",
          o.retract_levels);
  require(std::isfinite(o.lateral_step_m) && o.lateral_step_m > 0.0, p + "lateral_step",
          "must be a positive length", o.lateral_step_m);
  require(o.lateral_steps >= 0 && o.lateral_steps <= 10, p + "lateral_steps", "must be in 0..10",
          o.lateral_steps);
  require(o.max_subdivisions >= 0 && o.max_subdivisions <= 10, p + "max_subdivisions",
          "must be in 0..10", o.max_subdivisions);
  if (o.T_world_home) {
    const Eigen::Matrix3d R = o.T_world_home->linear();
    if (!o.T_world_home->matrix().allFinite()) throw OptionError(p + "home", "must be finite");
    if (!(R.transpose() * R).isIdentity(1e-6) || R.determinant() < 0.0)
      throw OptionError(p + "home", "rotation must be orthonormal and right-handed");
  }
  if (o.safe_plane) {
    if (!o.safe_plane->point_m.allFinite() || !o.safe_plane->normal.allFinite() ||
        o.safe_plane->normal.norm() < 1e-9)
      throw OptionError(p + "safe_plane", "needs a finite point and a non-zero normal");
  }
  if (o.safe_sphere) {
    if (!o.safe_sphere->centre_m.allFinite())
      throw OptionError(p + "safe_sphere", "centre must be finite");
    require(std::isfinite(o.safe_sphere->radius_m) && o.safe_sphere->radius_m > 0.0,
            p + "safe_sphere", "radius must be a positive length", o.safe_sphere->radius_m);
  }
}

std::vector<TransitCandidate> transit_candidates(const Pose& start, const Eigen::Vector3d& up_start,
                                                 const Pose& end, const Eigen::Vector3d& up_end,
                                                 const LinkOptions& o) {
  std::vector<TransitCandidate> out;
  const auto push = [&](std::string label, const std::vector<Pose>& via) {
    // Zero-length legs (an up leg from home, which has none) are dropped.
    std::vector<Pose> kept;
    Eigen::Vector3d last = start.translation();
    for (const Pose& p : via) {
      if ((p.translation() - last).norm() < 1e-12) continue;
      kept.push_back(p);
      last = p.translation();
    }
    if (!kept.empty() && (kept.back().translation() - end.translation()).norm() < 1e-12)
      kept.pop_back();
    const double length = polyline_length(start, kept, end);
    out.push_back({std::move(label), std::move(kept), length});
  };
  push("direct", {});

  const Eigen::Vector3d s = start.translation();
  const Eigen::Vector3d e = end.translation();
  Eigen::Vector3d up = up_start + up_end;
  if (up.norm() < 1e-9) up = Eigen::Vector3d::UnitZ();
  up.normalize();
  Eigen::Vector3d side = (e - s).cross(up);
  if (side.norm() < 1e-9) side = up.unitOrthogonal();
  side.normalize();

  for (int level = 0; level <= o.retract_levels; ++level) {
    const double h = level * o.retract_height_m;
    const Pose p1 = at(start, s + h * up_start);
    const Pose p2 = at(end, e + h * up_end);
    if (level > 0) push(fmt::format("up {:g} m", h), {p1, p2});
    for (int j = 1; j <= o.lateral_steps; ++j) {
      for (const double sign : {1.0, -1.0}) {
        const Eigen::Vector3d w = sign * j * o.lateral_step_m * side;
        push(fmt::format("up {:g} m, side {:+g} m", h, sign * j * o.lateral_step_m),
             {p1, translated(p1, w), translated(p2, w), p2});
      }
    }
  }
  if (o.safe_plane) {
    const auto a = up_to_plane(s, up_start, *o.safe_plane);
    const auto b = up_to_plane(e, up_end, *o.safe_plane);
    if (a && b) push("plane", {at(start, *a), at(end, *b)});
  }
  if (o.safe_sphere) {
    const auto a = up_to_sphere(s, up_start, *o.safe_sphere);
    const auto b = up_to_sphere(e, up_end, *o.safe_sphere);
    if (a && b) {
      const Eigen::Vector3d c = o.safe_sphere->centre_m;
      const Eigen::Vector3d da = (*a - c).normalized();
      const Eigen::Vector3d db = (*b - c).normalized();
      const double angle = std::atan2(da.cross(db).norm(), da.dot(db));
      // Antipodal ends have no unique great circle; that candidate is left out.
      if (angle < std::numbers::pi - 1e-6) {
        const int n =
            std::max(1, static_cast<int>(std::ceil(angle / (10.0 * std::numbers::pi / 180.0))));
        std::vector<Pose> via{at(start, *a)};
        const Eigen::Quaterniond qa = Eigen::Quaterniond::FromTwoVectors(da, db);
        for (int k = 1; k < n; ++k) {
          const double t = static_cast<double>(k) / n;
          const Eigen::Vector3d d = Eigen::Quaterniond::Identity().slerp(t, qa) * da;
          // Arc points lie on the sphere itself, so an arc point may be a
          // little inside where a chord would be: the radius is what is safe.
          via.push_back(at(interpolate(start, end, t), c + o.safe_sphere->radius_m * d));
        }
        via.push_back(at(end, *b));
        push("sphere", via);
      }
    }
  }
  std::stable_sort(
      out.begin(), out.end(),
      [](const TransitCandidate& x, const TransitCandidate& y) { return x.length_m < y.length_m; });
  return out;
}

namespace {

class Linker {
 public:
  Linker(const Cell& cell, const LinkOptions& o)
      : cell_(cell),
        o_(o),
        scan_test_(cell, o.safety, 0.0),
        transit_test_(cell, o.safety, o.blend_radius_m) {}

  LinkResult run(const Toolpath& in) {
    std::vector<std::vector<Waypoint>> runs = split_runs(fitting(in));
    std::vector<std::vector<Waypoint>> fixed;
    for (auto& run : runs) fix_run(run, scan_moves_that_cut(run), fixed);
    trim_to_leads(fixed);

    std::optional<Pose> from;  // where the tool is
    Eigen::Vector3d from_up = Eigen::Vector3d::Zero();
    const Waypoint* from_run = nullptr;
    if (o_.T_world_home && !fixed.empty()) {
      push(linking_waypoint(*o_.T_world_home, WaypointKind::home, fixed.front().front()));
      from = *o_.T_world_home;
    }
    for (const auto& run : fixed) {
      const Waypoint& first = run.front();
      const Waypoint& last = run.back();
      const Pose lead_in = lead_point(first, true);
      const Pose lead_out = lead_point(last, true);
      if (from) transit(*from, from_up, lead_in, outward(first), from_run, first);
      push(linking_waypoint(lead_in, WaypointKind::approach, first));
      ++result_.report.rows_entered;
      for (const Waypoint& w : run) push(w);
      push(linking_waypoint(lead_out, WaypointKind::retract, last));
      from = lead_out;
      from_up = outward(last);
      from_run = &last;
    }
    if (o_.T_world_home && from_run != nullptr) {
      transit(*from, from_up, *o_.T_world_home, Eigen::Vector3d::Zero(), from_run, *from_run, true);
      push(linking_waypoint(*o_.T_world_home, WaypointKind::home, *from_run));
    }
    return std::move(result_);
  }

 private:
  // Runs of scan moves: a new run at a new (segment, row) and at a gap of
  // columns within a row (is_scan_move), which is left and re-entered.
  std::vector<std::vector<Waypoint>> split_runs(const std::vector<Waypoint>& surface) {
    std::vector<std::vector<Waypoint>> runs;
    for (const Waypoint& w : surface) {
      if (runs.empty() || !is_scan_move(runs.back().back(), w)) {
        if (!runs.empty() && runs.back().back().segment == w.segment &&
            runs.back().back().row == w.row)
          ++result_.report.row_gaps;
        runs.emplace_back();
      }
      runs.back().push_back(w);
    }
    return runs;
  }

  // The surface waypoints where the probe body fits, checked in parallel;
  // the first (in path order) that does not is dropped or is the error.
  std::vector<Waypoint> fitting(const Toolpath& in) {
    std::vector<const Waypoint*> all;
    for (const Waypoint& w : in.waypoints)
      if (w.kind == WaypointKind::surface) all.push_back(&w);
    std::vector<int> hits(all.size(), -1);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, all.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t i = r.begin(); i != r.end(); ++i)
                          hits[i] = scan_test_.pose_hits(all[i]->T_world_tool, true);
                      });
    std::vector<Waypoint> kept;
    kept.reserve(all.size());
    for (size_t i = 0; i < all.size(); ++i) {
      if (hits[i] < 0) {
        kept.push_back(*all[i]);
        continue;
      }
      if (o_.unfit_waypoints == UnfitWaypoints::drop) {
        ++result_.report.waypoints_unfit;
        continue;
      }
      const Waypoint& w = *all[i];
      throw LinkError(fmt::format(
          "motion: {} col {}: the probe body does not fit at this surface waypoint (it comes "
          "within clearance of {}); plan without it, change the probe, or set "
          "motion.unfit_waypoints: drop",
          where(w), w.col, cell_.name(hits[i])));
    }
    return kept;
  }

  // Scan moves between checked scan poses: the TCP line and the swept body.
  [[nodiscard]] bool scan_move_is_bad(const Waypoint& a, const Waypoint& b) const {
    return scan_test_.line_cuts_part(a.T_world_tool.translation(), b.T_world_tool.translation(),
                                     -a.T_world_tool.linear().col(2)) ||
           scan_test_.move_hits(a.T_world_tool, b.T_world_tool, true, true) >= 0;
  }

  // Flag i: the move from run[i] to run[i + 1] cuts; computed in parallel.
  [[nodiscard]] std::vector<char> scan_moves_that_cut(const std::vector<Waypoint>& run) const {
    std::vector<char> bad(run.size() > 0 ? run.size() - 1 : 0, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, bad.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t i = r.begin(); i != r.end(); ++i)
                          bad[i] = scan_move_is_bad(run[i], run[i + 1]) ? 1 : 0;
                      });
    return bad;
  }

  // A surface waypoint between a and b: the part's closest point to the
  // middle of their surface points, at standoff along its face normal, with
  // the tool x kept along the row.
  [[nodiscard]] std::optional<Waypoint> project_between(const Waypoint& a,
                                                        const Waypoint& b) const {
    const double standoff = o_.safety.standoff_m;
    const Eigen::Vector3d pa = a.T_world_tool * Eigen::Vector3d(0, 0, standoff);
    const Eigen::Vector3d pb = b.T_world_tool * Eigen::Vector3d(0, 0, standoff);
    const raycast::ClosestPoint c = cell_.scene(0).closest_point(0.5 * (pa + pb));
    if (c.face < 0) return std::nullopt;
    const Eigen::Vector3d n = face_normal_area(cell_.mesh(0), c.face).normalized();
    const Pose mid = interpolate(a.T_world_tool, b.T_world_tool, 0.5);
    const Eigen::Vector3d z = -n;
    Eigen::Vector3d x = mid.linear().col(0) - mid.linear().col(0).dot(z) * z;
    if (x.norm() < 1e-6) return std::nullopt;
    x.normalize();
    Waypoint m = a;
    m.T_world_tool.linear().col(0) = x;
    m.T_world_tool.linear().col(1) = z.cross(x);
    m.T_world_tool.linear().col(2) = z;
    m.T_world_tool.translation() = c.point + standoff * n;
    m.u = 0.5 * (a.u + b.u);
    m.v = 0.5 * (a.v + b.v);
    m.face = c.face;
    m.normal = n;
    if (scan_test_.pose_hits(m.T_world_tool, true) >= 0) return std::nullopt;
    return m;
  }

  // Waypoints to insert between a and b so no scan move cuts the part, or
  // nullopt when halving `max_subdivisions` times does not get there.
  [[nodiscard]] std::optional<std::vector<Waypoint>> subdivide(const Waypoint& a, const Waypoint& b,
                                                               int depth) const {
    if (depth > 0 && !scan_move_is_bad(a, b)) return std::vector<Waypoint>{};
    if (o_.row_fix == RowFix::split || depth >= o_.max_subdivisions) return std::nullopt;
    const std::optional<Waypoint> m = project_between(a, b);
    if (!m) return std::nullopt;
    auto left = subdivide(a, *m, depth + 1);
    if (!left) return std::nullopt;
    auto right = subdivide(*m, b, depth + 1);
    if (!right) return std::nullopt;
    left->push_back(*m);
    left->insert(left->end(), right->begin(), right->end());
    return left;
  }

  void fix_run(const std::vector<Waypoint>& run, const std::vector<char>& cuts,
               std::vector<std::vector<Waypoint>>& out) {
    out.push_back({run.front()});
    for (size_t i = 1; i < run.size(); ++i) {
      std::optional<std::vector<Waypoint>> inserted = std::vector<Waypoint>{};
      if (cuts[i - 1] != 0) inserted = subdivide(run[i - 1], run[i], 0);
      if (!inserted) {
        ++result_.report.rows_split;
        out.push_back({});
      } else if (!inserted->empty()) {
        ++result_.report.scan_moves_subdivided;
        result_.report.waypoints_inserted += static_cast<int>(inserted->size());
        out.back().insert(out.back().end(), inserted->begin(), inserted->end());
      }
      out.back().push_back(run[i]);
    }
  }

  // The lead point of a run's end waypoint: `lead` out along its normal, or
  // a multiple of it (up to retract_levels) where the probe there would not
  // clear the part for a transit (a tilted face by a rising or folded
  // surface, a long probe body): the contact move to the surface is then
  // longer, and every transit can start or end in the air.
  [[nodiscard]] Pose lead_point(const Waypoint& w, bool count) {
    const Eigen::Vector3d out = outward(w);
    for (int k = 1; k <= o_.retract_levels; ++k) {
      Pose p = translated(w.T_world_tool, k * o_.lead_m * out);
      if (o_.safety.workspace.outside_by(p.translation()) > 0.0) break;
      if (transit_test_.pose_hits(p, false) >= 0) continue;
      if (k > 1 && count) ++result_.report.leads_lengthened;
      return p;
    }
    return translated(w.T_world_tool, o_.lead_m * out);
  }

  // Why the lead move a -> b of run end `w` cannot be made ("" when it can).
  [[nodiscard]] std::string lead_blocker(const Pose& a, const Pose& b, const Waypoint& w,
                                         const char* what) const {
    const double outside = std::max(o_.safety.workspace.outside_by(a.translation()),
                                    o_.safety.workspace.outside_by(b.translation()));
    if (outside > 0.0)
      return fmt::format("motion: {} of {}: the lead point is {:.6g} m outside the workspace", what,
                         where(w), outside);
    const int hit = scan_test_.move_hits(a, b, true);
    if (hit >= 0)
      return fmt::format("motion: {} of {} comes within clearance of {}", what, where(w),
                         cell_.name(hit));
    return {};
  }

  // Each run's ends whose lead move cannot be made are left out (counted as
  // unfit) until one can, or the path is refused (unfit_waypoints: error).
  void trim_to_leads(std::vector<std::vector<Waypoint>>& runs) {
    const auto blocked = [&](const Waypoint& w, bool is_start) {
      const Pose lead = lead_point(w, false);
      std::string why = is_start ? lead_blocker(lead, w.T_world_tool, w, "lead-in")
                                 : lead_blocker(w.T_world_tool, lead, w, "lead-out");
      if (!why.empty() && o_.unfit_waypoints == UnfitWaypoints::error) throw LinkError(why);
      return !why.empty();
    };
    for (auto& run : runs) {
      while (!run.empty() && blocked(run.front(), true)) {
        run.erase(run.begin());
        ++result_.report.waypoints_unfit;
      }
      while (!run.empty() && blocked(run.back(), false)) {
        run.pop_back();
        ++result_.report.waypoints_unfit;
      }
    }
    std::erase_if(runs, [](const std::vector<Waypoint>& r) { return r.empty(); });
  }

  // What stops a candidate: "" when it is clear, else the leg and the body.
  [[nodiscard]] std::string candidate_blocker(const Pose& from, const TransitCandidate& c,
                                              const Pose& to) const {
    for (size_t k = 0; k < c.via.size(); ++k)
      if (o_.safety.workspace.outside_by(c.via[k].translation()) > 0.0)
        return fmt::format("via point {} is outside the workspace", k + 1);
    Pose at = from;
    for (size_t k = 0; k <= c.via.size(); ++k) {
      const Pose& next = k < c.via.size() ? c.via[k] : to;
      const int hit = transit_test_.move_hits(at, next, false);
      if (hit >= 0)
        return fmt::format("leg {} of {} comes within clearance of {}", k + 1, c.via.size() + 1,
                           cell_.name(hit));
      at = next;
    }
    return {};
  }

  // The retract leg from a lead-out and the descent leg to a lead-in of a
  // candidate with via points are clear (legs from and to home are joint
  // moves like the ones between) and its via points in the workspace.
  [[nodiscard]] bool ends_are_clear(const Pose& from, bool from_home, const TransitCandidate& c,
                                    const Pose& to, bool to_home) const {
    for (const Pose& p : c.via)
      if (o_.safety.workspace.outside_by(p.translation()) > 0.0) return false;
    return (from_home || transit_test_.move_hits(from, c.via.front(), false) < 0) &&
           (to_home || transit_test_.move_hits(c.via.back(), to, false) < 0);
  }

  // A transit from the lead-out of `from_run` (home when null) to the lead-in
  // of `to_run`, or to home when `to_home`.
  void transit(const Pose& from, const Eigen::Vector3d& up_from, const Pose& to,
               const Eigen::Vector3d& up_to, const Waypoint* from_run, const Waypoint& to_run,
               bool to_home = false) {
    const std::vector<TransitCandidate> candidates =
        transit_candidates(from, up_from, to, up_to, o_);
    std::string first_blocker;
    for (const TransitCandidate& c : candidates) {
      ++result_.report.candidates_checked;
      const std::string blocker = candidate_blocker(from, c, to);
      if (!blocker.empty()) {
        if (first_blocker.empty()) first_blocker = fmt::format("'{}': {}", c.label, blocker);
        continue;
      }
      if (c.via.empty())
        ++result_.report.transits_direct;
      else
        ++result_.report.transits_retracted;
      result_.report.transit_length_m += c.length_m;
      const Waypoint& owner = from_run != nullptr ? *from_run : to_run;
      for (const Pose& p : c.via) push(linking_waypoint(p, WaypointKind::transit, owner));
      return;
    }
    if (o_.defer_blocked_transits) {
      for (const TransitCandidate& c : candidates) {
        if (c.via.empty() || !ends_are_clear(from, from_run == nullptr, c, to, to_home)) continue;
        ++result_.report.transits_deferred;
        result_.report.transit_length_m += c.length_m;
        const Waypoint& owner = from_run != nullptr ? *from_run : to_run;
        for (const Pose& p : c.via) push(linking_waypoint(p, WaypointKind::transit, owner));
        return;
      }
    }
    throw LinkError(fmt::format(
        "motion: no clear transit from {} to {} ({} alternatives tried, clearance {} m; the "
        "shortest, {})",
        from_run != nullptr ? where(*from_run) : std::string("home"),
        to_home ? std::string("home") : where(to_run), candidates.size(), o_.safety.clearance_m,
        first_blocker));
  }

  void push(const Waypoint& w) {
    const bool exact = w.kind == WaypointKind::surface || w.kind == WaypointKind::home;
    result_.path.waypoints.push_back(w);
    result_.blend_radius_m.push_back(exact ? 0.0 : o_.blend_radius_m);
  }

  const Cell& cell_;
  const LinkOptions& o_;
  const ClearanceTest scan_test_;
  const ClearanceTest transit_test_;
  LinkResult result_;
};

}  // namespace

LinkResult link_toolpath(const Toolpath& path, const Cell& cell, const LinkOptions& options) {
  validate(options);
  Linker linker(cell, options);
  return linker.run(path);
}

}  // namespace nde5d::motion
