#include "nde5d/motion/check.hpp"

#include <spdlog/fmt/fmt.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "nde5d/core/error.hpp"
#include "nde5d/motion/arm_check.hpp"

namespace nde5d::motion {

std::string_view to_string(ViolationKind kind) {
  switch (kind) {
    case ViolationKind::waypoint_inside_part:
      return "waypoint_inside_part";
    case ViolationKind::body_collision:
      return "body_collision";
    case ViolationKind::clearance:
      return "clearance";
    case ViolationKind::segment_cuts_part:
      return "segment_cuts_part";
    case ViolationKind::off_surface:
      return "off_surface";
    case ViolationKind::outside_workspace:
      return "outside_workspace";
    case ViolationKind::link_collision:
      return "link_collision";
    case ViolationKind::link_clearance:
      return "link_clearance";
    case ViolationKind::self_collision:
      return "self_collision";
    case ViolationKind::unreachable_motion:
      return "unreachable_motion";
  }
  return "unknown";
}

std::string to_string(const Violation& v) {
  return fmt::format("{} {} (segment {} row {}): {} {:.6g} m{} against {}",
                     v.is_move ? "move after waypoint" : "waypoint", v.waypoint, v.segment, v.row,
                     to_string(v.kind), v.distance_m, v.link.empty() ? "" : ": " + v.link,
                     v.against);
}

std::array<size_t, kViolationKinds> Certificate::counts() const {
  std::array<size_t, kViolationKinds> n{};
  for (const Violation& v : violations) ++n[static_cast<int>(v.kind)];
  return n;
}

namespace {

// The checker's own view of the probe: the axis coordinates it samples and
// the radius up to which distances are exact.
struct Probe {
  std::vector<double> a_m;  // sample coordinates from the TCP (a = 0) back to the flange end
  double face_a_m = 0.0;
  double nose_end_a_m = 0.0;
  double query_radius_m = 0.0;
};

Probe sample_axis(const SafetyOptions& o) {
  Probe p;
  const double h = o.sample_spacing_m();
  p.face_a_m = o.probe.tcp_offset_m;
  p.nose_end_a_m = p.face_a_m + o.nose_m();
  // Query radius >= h keeps the inside/outside chain sound (see signed_chain).
  p.query_radius_m = std::max(h, o.probe.radius_m + o.clearance_m + o.report_distance_m);
  p.a_m.push_back(0.0);
  const auto fill = [&](double from, double to) {
    const int n = static_cast<int>(std::ceil((to - from) / h));
    for (int k = 1; k <= n; ++k) p.a_m.push_back(from + (to - from) * k / n);
  };
  fill(0.0, p.face_a_m);
  fill(p.face_a_m, p.face_a_m + o.probe.length_m);
  return p;
}

// What one task accumulates: violations keyed by (waypoint, move), the
// nearest body approach, counters.
struct Tally {
  std::vector<Violation> violations;
  MinClearance min;
  std::vector<MinClearance> link_min;  // per arm link, with a commanded path
  ArmChecker::Memo memo;               // valid across any poses this task checks
  size_t poses = 0;
  size_t queries = 0;
  size_t on_surface = 0;
};

// The worst body sample of one waypoint or one move.
struct Worst {
  double clearance_m = raycast::kInfinity;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  int body = -1;
  // What the rules allow on top (a contact probe's body against the part).
  double slack_m = 0.0;
  [[nodiscard]] double judged_m() const { return clearance_m + slack_m; }
};

class Checker {
 public:
  Checker(const Toolpath& path, const Cell& cell, const SafetyOptions& o,
          const CommandedPath* commanded, unsigned char* is_on_surface)
      : path_(path),
        cell_(cell),
        o_(o),
        probe_(sample_axis(o)),
        bodies_(cell.body_count()),
        commanded_(commanded),
        is_on_surface_(is_on_surface) {
    if (commanded_) arm_.emplace(commanded_->arm, cell, o, commanded_->arm_spacing_m);
  }

  void check_waypoint_and_move(size_t i, Tally& t) const {
    const Waypoint& w = path_.waypoints[i];
    // Inside/outside state of the TCP for each body: the anchor of every
    // chain of samples that starts at this waypoint.
    std::vector<char> inside(bodies_);
    const Eigen::Vector3d tcp = w.T_world_tool.translation();
    const Eigen::Vector3d back = -w.T_world_tool.linear().col(2);
    for (int b = 0; b < bodies_; ++b) inside[b] = cell_.is_inside(b, tcp, back) ? 1 : 0;
    t.queries += bodies_;

    const double out = o_.workspace.outside_by(tcp);
    if (out > 0.0) add(t, i, false, ViolationKind::outside_workspace, out, tcp, "workspace");

    classify(i, w, t);

    Worst worst;
    double face_s = raycast::kInfinity;
    sample_pose(w.T_world_tool, w.kind == WaypointKind::surface, inside, worst, &face_s, t,
                {i, false});
    if (inside[0] != 0 || face_s < -o_.standoff_tolerance_m) {
      const raycast::ClosestPoint c = cell_.scene(0).closest_point(tcp, probe_.query_radius_m);
      double depth = -face_s;
      if (inside[0] != 0) depth = c.face >= 0 ? c.distance : probe_.query_radius_m;
      // A contact probe's TCP lies on the surface, inside it by round-off
      // half the time; within the standoff tolerance it is where it should be.
      if (depth > o_.standoff_tolerance_m)
        add(t, i, false, ViolationKind::waypoint_inside_part, depth, tcp, "part");
    }
    emit_body(t, i, false, worst);
    if (commanded_ && commanded_->q[i]) {
      ArmWorst arm;
      check_arm(*commanded_->q[i], {i, false}, arm, t);
      emit_arm(t, i, false, arm);
    }
    if (i + 1 < path_.waypoints.size()) {
      if (commanded_)
        check_commanded_move(i, t);
      else
        check_move(i, inside, t);
    }
  }

 private:
  struct At {
    size_t waypoint;
    bool is_move;
  };

  void classify(size_t i, const Waypoint& w, Tally& t) const {
    raycast::Ray ray;
    ray.origin = w.T_world_tool.translation();
    ray.direction = w.T_world_tool.linear().col(2);
    ray.t_max = o_.standoff_m + o_.standoff_tolerance_m + o_.report_distance_m;
    raycast::Hit hit = cell_.scene(0).intersect(ray);
    ++t.queries;
    if (hit.is_hit()) raycast::refine_hit(cell_.mesh(0), ray, hit);
    double gap_error = hit.is_hit() ? hit.t - o_.standoff_m : raycast::kInfinity;
    // A ray through a mesh edge or vertex (where a slicing planner puts its
    // waypoints) can slip between the triangles in Embree's float test. If
    // nothing is hit nearer than the standoff and the point at standoff lies
    // on the surface to float round-off, the exact ray hits there: on the
    // surface. Nothing farther from it counts.
    if (!(gap_error < -o_.standoff_tolerance_m) && std::abs(gap_error) > o_.standoff_tolerance_m) {
      const raycast::ClosestPoint c = cell_.scene(0).closest_point(
          ray.origin + o_.standoff_m * ray.direction, cell_.round_off_m());
      ++t.queries;
      if (c.face >= 0) gap_error = 0.0;
    }
    const bool on = std::abs(gap_error) <= o_.standoff_tolerance_m;
    if (on) {
      ++t.on_surface;
      is_on_surface_[i] = 1;
    }
    if (!on && w.kind == WaypointKind::surface)
      add(t, i, false, ViolationKind::off_surface, gap_error, ray.origin, "part");
  }

  // Samples the probe axis of one pose. `inside` carries each body's
  // inside/outside state from the TCP of the previous pose of the chain and
  // is left at this pose's TCP state. A sample with no face within the query
  // radius keeps its predecessor's state: consecutive samples are at most h
  // apart and the radius is at least h, so no face lies between them. (A
  // chain that crosses a face has a sample within h/2 <= r/2 of it, which is
  // a collision whatever the sign.)
  void sample_pose(const Pose& T, bool contact, std::vector<char>& inside, Worst& worst,
                   double* face_s, Tally& t, At at) const {
    ++t.poses;
    for (int b = 0; b < bodies_; ++b) {
      char state = inside[b];
      double radius = probe_.query_radius_m;
      Eigen::Vector3d last = Eigen::Vector3d::Zero();
      for (size_t k = 0; k < probe_.a_m.size(); ++k) {
        const double a = probe_.a_m[k];
        const Eigen::Vector3d x = axis_point(T, a);
        // The distance is 1-Lipschitz: the nearest face is at most the last
        // sample's distance plus the step away, so a smaller ball (far fewer
        // triangles on a dense mesh) still finds it exactly.
        if (k > 0) radius = std::min(probe_.query_radius_m, radius + (x - last).norm() + 1e-6);
        last = x;
        SignedDistance sd = cell_.signed_distance(b, x, radius);
        ++t.queries;
        if (!sd.is_near && radius < probe_.query_radius_m) {  // float round-off at the rim
          sd = cell_.signed_distance(b, x, probe_.query_radius_m);
          ++t.queries;
        }
        radius = sd.is_near ? sd.distance_m : probe_.query_radius_m;
        // Signed distance: the sample's own side when a face is near (the
        // cell decides it at edges and vertices too), else the side carried
        // along the chain.
        if (sd.side != 0) state = sd.side < 0 ? 1 : 0;
        const double magnitude = sd.is_near ? sd.distance_m : probe_.query_radius_m;
        const double s = state != 0 ? -magnitude : magnitude;
        if (k == 0) inside[b] = state;
        if (a < probe_.face_a_m) continue;  // between TCP and face: not body
        if (b == 0 && face_s != nullptr && a == probe_.face_a_m) *face_s = s;
        const double clearance = s - o_.probe.radius_m;
        if (b == 0 && contact && a < probe_.nose_end_a_m) {
          // The nose may come near the part by design, never into it.
          if (s < -o_.standoff_tolerance_m && clearance < worst.judged_m())
            worst = {clearance, x, b};
          continue;
        }
        if (sd.is_near && std::tie(clearance, at.waypoint, at.is_move) <
                              std::tie(t.min.distance_m, t.min.waypoint, t.min.is_move))
          t.min = {clearance, at.waypoint, at.is_move, x, cell_.name(b)};
        // In contact the TCP may sit the standoff tolerance into the part
        // (a chord over a convex stretch), and the body above it with it.
        const double slack = b == 0 && contact ? o_.standoff_tolerance_m : 0.0;
        if (clearance + slack < worst.judged_m()) worst = {clearance, x, b, slack};
      }
    }
  }

  // A move longer than the workspace's diagonal leaves it whatever its
  // path: reported at once, not sampled.
  bool leaves_workspace(size_t i, Tally& t) const {
    const Eigen::Vector3d a = path_.waypoints[i].position(), b = path_.waypoints[i + 1].position();
    const double diagonal = o_.workspace.diagonal_m();
    if (!((b - a).norm() > diagonal)) return false;
    add(t, i, true, ViolationKind::outside_workspace, (b - a).norm() - diagonal, b, "workspace");
    return true;
  }

  void check_move(size_t i, std::vector<char> inside, Tally& t) const {
    if (leaves_workspace(i, t)) return;
    const Waypoint& a = path_.waypoints[i];
    const Waypoint& b = path_.waypoints[i + 1];
    const bool contact = is_contact_move(a, b);
    const int steps = move_steps(a.T_world_tool, b.T_world_tool, o_.probe, o_.sample_spacing_m());
    Worst worst;
    for (int j = 1; j < steps; ++j) {
      const Pose T = interpolate(a.T_world_tool, b.T_world_tool, static_cast<double>(j) / steps);
      sample_pose(T, contact, inside, worst, nullptr, t, {i, true});
    }
    emit_body(t, i, true, worst);
    if (is_scan_move(a, b) || is_row_change(a, b))
      check_scan_line(i, a.T_world_tool.translation(), b.T_world_tool.translation(), t);
  }

  // The move as the program commands it: the probe's rules and the arm's
  // links at every sample (arm.hpp).
  void check_commanded_move(size_t i, Tally& t) const {
    if (leaves_workspace(i, t)) return;
    const Waypoint& a = path_.waypoints[i];
    const Waypoint& b = path_.waypoints[i + 1];
    const SampledMove m = sample_commanded_move(*commanded_, i, o_.sample_spacing_m(), o_.probe);
    if (!m.failure.empty()) {
      add(t, i, true, ViolationKind::unreachable_motion, 0.0, m.where, m.failure);
      return;
    }
    const std::vector<Pose>& poses = m.samples.T_world_tool;
    // The chains start afresh: a blended move does not start at waypoint i.
    std::vector<char> inside(bodies_);
    const Eigen::Vector3d back = -poses.front().linear().col(2);
    for (int body = 0; body < bodies_; ++body)
      inside[body] = cell_.is_inside(body, poses.front().translation(), back) ? 1 : 0;
    t.queries += bodies_;
    const bool contact = is_contact_move(a, b);
    Worst worst;
    ArmWorst arm;
    // An end that is a waypoint was checked as one, under its own rules.
    const size_t first = m.starts_at_waypoint ? 1 : 0;
    const size_t last = poses.size() - (m.ends_at_waypoint ? 1 : 0);
    for (size_t k = first; k < last; ++k) {
      sample_pose(poses[k], contact, inside, worst, nullptr, t, {i, true});
      check_arm(m.samples.q[k], {i, true}, arm, t);
    }
    emit_body(t, i, true, worst);
    emit_arm(t, i, true, arm);
    if (is_scan_move(a, b) || is_row_change(a, b))
      check_scan_line(i, a.T_world_tool.translation(), b.T_world_tool.translation(), t);
  }

  // The worst approach of each link over one waypoint or one move.
  struct ArmWorst {
    std::vector<LinkApproach> cell, self;
  };

  void check_arm(const kin::Joints& q, At at, ArmWorst& worst, Tally& t) const {
    std::vector<LinkApproach> cell, self;
    arm_->check(q, cell, self, t.queries, &t.memo);
    const size_t n = cell.size();
    if (worst.cell.empty()) {
      worst.cell.resize(n);
      worst.self.resize(n);
    }
    if (t.link_min.empty()) t.link_min.resize(n);
    // Nearer: a contact of unknown depth (meshes), then the smaller clearance.
    const auto nearer = [](const LinkApproach& a, const LinkApproach& b) {
      return a.is_contact != b.is_contact ? a.is_contact : a.clearance_m < b.clearance_m;
    };
    for (size_t l = 0; l < n; ++l) {
      if (nearer(cell[l], worst.cell[l])) worst.cell[l] = cell[l];
      if (nearer(self[l], worst.self[l])) worst.self[l] = self[l];
      if (cell[l].body >= 0 &&
          std::tie(cell[l].clearance_m, at.waypoint, at.is_move) <
              std::tie(t.link_min[l].distance_m, t.link_min[l].waypoint, t.link_min[l].is_move))
        t.link_min[l] = {cell[l].clearance_m, at.waypoint, at.is_move, cell[l].where,
                         cell_.name(cell[l].body)};
    }
  }

  void emit_arm(Tally& t, size_t i, bool is_move, const ArmWorst& worst) const {
    const std::vector<ArmLink>& links = commanded_->arm.links;
    for (size_t l = 0; l < worst.cell.size(); ++l) {
      const LinkApproach& c = worst.cell[l];
      const bool touches = c.is_contact || c.clearance_m < 0.0;
      if (c.body >= 0 && (touches || c.clearance_m < o_.clearance_m))
        add(t, i, is_move, touches ? ViolationKind::link_collision : ViolationKind::link_clearance,
            c.clearance_m, c.where, cell_.name(c.body), links[l].name);
      const LinkApproach& s = worst.self[l];
      // Each pair once: from its first link.
      if (s.other > static_cast<int>(l) && (s.is_contact || s.clearance_m < 0.0))
        add(t, i, is_move, ViolationKind::self_collision, s.clearance_m, s.where,
            links[static_cast<size_t>(s.other)].name, links[l].name);
    }
  }

  // A scan move's (or a row change's) TCP line: it must not cross the part,
  // and no point of it may come nearer the part than standoff - tolerance.
  void check_scan_line(size_t i, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                       Tally& t) const {
    const double limit = o_.standoff_m - o_.standoff_tolerance_m;
    const int n = std::max(2, static_cast<int>(std::ceil((q - p).norm() / o_.sample_spacing_m())));
    double nearest = raycast::kInfinity;
    Eigen::Vector3d where = p;
    for (int j = 1; j < n; ++j) {
      const Eigen::Vector3d x = p + (q - p) * (static_cast<double>(j) / n);
      const SignedDistance sd = cell_.signed_distance(0, x, probe_.query_radius_m);
      ++t.queries;
      if (sd.is_near && sd.distance_m < nearest) {
        nearest = sd.distance_m;
        where = x;
      }
    }
    const bool crosses = cell_.scene(0).occluded(p, q, 1e-9);
    ++t.queries;
    if (crosses && limit < 0.0) {
      contact_line_depth(i, p, q, limit, t);
      return;
    }
    if (crosses) nearest = std::min(nearest, 0.0);
    if (crosses || nearest < limit)
      add(t, i, true, ViolationKind::segment_cuts_part, nearest, where, "part");
  }

  // A contact probe's TCP line dips into the part by a convex stretch's
  // sag, allowed down to standoff - tolerance (Cell::line_depth).
  void contact_line_depth(size_t i, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                          double limit, Tally& t) const {
    const Eigen::Vector3d back = -path_.waypoints[i].T_world_tool.linear().col(2);
    const LineDepth d = cell_.line_depth(p, q, limit, back, probe_.query_radius_m,
                                         0.0625 * o_.standoff_tolerance_m);
    t.queries += d.queries;
    if (d.depth_m < limit)
      add(t, i, true, ViolationKind::segment_cuts_part, d.depth_m, d.where, "part");
  }

  void emit_body(Tally& t, size_t i, bool is_move, const Worst& worst) const {
    if (worst.body < 0) return;
    if (worst.judged_m() < 0.0)
      add(t, i, is_move, ViolationKind::body_collision, worst.clearance_m, worst.where,
          cell_.name(worst.body));
    // The probe's nose ends exactly at the clearance from a flat surface
    // under it: a shortfall within float round-off is that, not a violation.
    else if (worst.judged_m() < o_.clearance_m - cell_.round_off_m())
      add(t, i, is_move, ViolationKind::clearance, worst.clearance_m, worst.where,
          cell_.name(worst.body));
  }

  void add(Tally& t, size_t i, bool is_move, ViolationKind kind, double distance,
           const Eigen::Vector3d& where, const std::string& against,
           const std::string& link = "") const {
    const Waypoint& w = path_.waypoints[i];
    t.violations.push_back({i, w.segment, w.row, kind, is_move, distance, where, against, link});
  }

  const Toolpath& path_;
  const Cell& cell_;
  const SafetyOptions& o_;
  const Probe probe_;
  const int bodies_;
  const CommandedPath* commanded_;
  std::optional<ArmChecker> arm_;
  unsigned char* is_on_surface_;  // one flag per waypoint; each task writes its own
};

}  // namespace

Certificate check_path(const Toolpath& path, const Cell& cell, const SafetyOptions& options,
                       const CommandedPath* commanded) {
  validate(options);
  const size_t n = path.waypoints.size();
  if (commanded && (commanded->q.size() != n || commanded->moves.size() != n))
    throw InputError("check: the joint solution has " + std::to_string(commanded->q.size()) +
                     " waypoints, the path " + std::to_string(n));
  if (commanded && !(commanded->arm_spacing_m > 0.0))
    throw OptionError("robot.arm_sample_spacing", "must be > 0");
  for (size_t i = 0; i < n; ++i)
    if (!(path.waypoints[i].position().cwiseAbs().maxCoeff() <= kMaxCoordinate_m))
      throw InputError("check: waypoint " + std::to_string(i) + " lies " +
                       std::to_string(path.waypoints[i].position().norm()) +
                       " m from the origin, beyond the " + std::to_string(int(kMaxCoordinate_m)) +
                       " m any cell lies within");
  Certificate cert;
  cert.is_on_surface.assign(n, 0);
  const Checker checker(path, cell, options, commanded, cert.is_on_surface.data());
  tbb::enumerable_thread_specific<Tally> tallies;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t>& r) {
    Tally& t = tallies.local();
    for (size_t i = r.begin(); i != r.end(); ++i) checker.check_waypoint_and_move(i, t);
  });

  cert.waypoints_checked = n;
  cert.segments_checked = n > 0 ? n - 1 : 0;
  cert.sampling_bound_m = options.sample_spacing_m();
  const auto key = [](const MinClearance& m) {
    return std::make_tuple(m.distance_m, m.waypoint, m.is_move);
  };
  for (Tally& t : tallies) {
    cert.poses_sampled += t.poses;
    cert.distance_queries += t.queries;
    cert.on_surface += t.on_surface;
    if (key(t.min) < key(cert.min_clearance)) cert.min_clearance = t.min;
    cert.violations.insert(cert.violations.end(), t.violations.begin(), t.violations.end());
  }
  cert.in_air = n - cert.on_surface;
  if (commanded) {
    ArmReport arm;
    arm.geometry = commanded->arm.geometry;
    arm.sampling_bound_m = commanded->arm_spacing_m;
    arm.moves = commanded->moves;
    for (size_t i = 1; i < n; ++i) {
      ++(commanded->moves[i].move == MoveType::joint ? arm.joint_moves : arm.linear_moves);
      if (commanded->moves[i].zone_m > 0.0) ++arm.blended;
    }
    for (const ArmLink& link : commanded->arm.links) arm.links.push_back({link.name, {}});
    arm.links.back().min = cert.min_clearance;  // the probe: its own rules' nearest approach
    for (Tally& t : tallies)
      for (size_t l = 0; l < t.link_min.size(); ++l)
        if (key(t.link_min[l]) < key(arm.links[l].min)) arm.links[l].min = t.link_min[l];
    cert.arm = std::move(arm);
  }
  std::sort(cert.violations.begin(), cert.violations.end(),
            [](const Violation& a, const Violation& b) {
              return std::make_tuple(a.waypoint, a.is_move, static_cast<int>(a.kind)) <
                     std::make_tuple(b.waypoint, b.is_move, static_cast<int>(b.kind));
            });
  return cert;
}

}  // namespace nde5d::motion
