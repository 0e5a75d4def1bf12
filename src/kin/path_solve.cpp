// Path solving in three passes: (1) the eight nominal IK branches of every
// waypoint, in parallel; (2) one branch per run, chosen by how many of its
// waypoints it reaches well, and a tool-z search at the waypoints where that
// branch is bad, in parallel; (3) a sequential sweep that takes, joint by
// joint, the 2-pi equivalent nearest the previous waypoint, so the arm never
// spins a joint by a full turn between neighbours.

#include "nde5d/kin/path_solve.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool starts_run(WaypointKind k) { return k != WaypointKind::transit && k != WaypointKind::home; }

// min of the two margin ratios (>= 1: good), -inf when unreachable.
double quality(const RobotModel& robot, const PathSolveOptions& o, const Branch& b) {
  if (b.failure != ReachFailure::none) return -kInf;
  const double w = wrist_angle_rad(robot, b.q);
  const double l = limit_margin(robot, b.q).margin_rad;
  const double rw = o.wrist_margin_rad > 0.0 ? w / o.wrist_margin_rad : kInf;
  const double rl = o.joint_margin_rad > 0.0 ? l / o.joint_margin_rad : kInf;
  return std::min(rw, rl);
}

struct Candidate {
  Branch branch;
  double tool_z_rad = 0.0;
  double quality = -kInf;
};

// The best turn about tool z for branch b at waypoint `T_world_tool`,
// starting from the nominal result.
Candidate search_tool_z(const RobotModel& robot, const CellFrames& cell, const PathSolveOptions& o,
                        const Pose& T_world_tool, int b, const Branch& nominal) {
  Candidate best{nominal, 0.0, quality(robot, o, nominal)};
  if (best.quality >= 1.0 || !o.is_tool_z_free) return best;
  const int steps = static_cast<int>(std::floor(o.tool_z_range_rad / o.tool_z_step_rad + 1e-9));
  std::array<Branch, 8> branches;
  for (int k = 1; k <= steps; ++k) {
    for (const double sign : {1.0, -1.0}) {
      const double angle = sign * k * o.tool_z_step_rad;
      inverse_branches(robot, base_flange_target(cell, rotate_about_tool_z(T_world_tool, angle)),
                       branches);
      const double q = quality(robot, o, branches[b]);
      if (q > best.quality) best = {branches[b], angle, q};
      if (best.quality >= 1.0) return best;  // the smallest good turn
    }
  }
  return best;
}

// q[j] + 2 pi k within the limits nearest `ref` (or q itself if none fits).
double nearest_equivalent(double q, double ref, double lo, double hi) {
  double best = q, best_d = kInf;
  for (int k = -2; k <= 2; ++k) {
    const double v = q + k * kTwoPi;
    if (v < lo || v > hi) continue;
    if (std::abs(v - ref) < best_d) best = v, best_d = std::abs(v - ref);
  }
  return best;
}

Joints unwrap(const RobotModel& robot, const Joints& q, const std::optional<Joints>& prev) {
  if (!prev) return q;
  Joints out{};
  for (int j = 0; j < 6; ++j)
    out[j] = nearest_equivalent(q[j], (*prev)[j], robot.lower_rad[j], robot.upper_rad[j]);
  return out;
}

// Time-like distance: the slowest joint's travel time at full speed.
double joint_distance(const RobotModel& robot, const Joints& a, const Joints& b) {
  double d = 0.0;
  for (int j = 0; j < 6; ++j) d = std::max(d, std::abs(a[j] - b[j]) / robot.max_velocity_radps[j]);
  return d;
}

ReachFailure failure_elsewhere(const std::array<Branch, 8>& all, int* limit_joint) {
  bool any_limit = false;
  for (const Branch& b : all) {
    if (b.failure == ReachFailure::none) return ReachFailure::configuration;
    if (b.failure == ReachFailure::joint_limit && !any_limit) {
      any_limit = true;
      *limit_joint = b.limit_joint;
    }
  }
  return any_limit ? ReachFailure::joint_limit : ReachFailure::workspace;
}

}  // namespace

void PathSolveOptions::validate() const {
  if (!(wrist_margin_rad >= 0.0) || !std::isfinite(wrist_margin_rad))
    throw OptionError("robot.wrist_margin", "must be a finite angle >= 0");
  if (!(joint_margin_rad >= 0.0) || !std::isfinite(joint_margin_rad))
    throw OptionError("robot.joint_margin", "must be a finite angle >= 0");
  if (!(tool_z_range_rad >= 0.0) || tool_z_range_rad > std::numbers::pi + 1e-12)
    throw OptionError("robot.tool_z.range", "must be in [0, 180 deg]");
  if (!(tool_z_step_rad > 0.0) || !std::isfinite(tool_z_step_rad))
    throw OptionError("robot.tool_z.step", "must be a positive angle");
}

PathSolution solve_path(const RobotModel& robot, const CellFrames& cell, const Toolpath& path,
                        const PathSolveOptions& options) {
  options.validate();
  cell.validate();
  const auto& wps = path.waypoints;
  const int n = static_cast<int>(wps.size());
  PathSolution out;
  out.waypoints.resize(wps.size());

  // Pass 1: nominal branches.
  std::vector<std::array<Branch, 8>> nominal(wps.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i)
      inverse_branches(robot, base_flange_target(cell, wps[i].T_world_tool), nominal[i]);
  });

  // Runs of one configuration.
  std::vector<int> run_of(wps.size(), -1);
  for (int i = 0; i < n;) {
    if (!starts_run(wps[i].kind)) {
      ++i;
      continue;
    }
    SegmentRun run{i, i, wps[i].segment, -1};
    while (run.last + 1 < n && starts_run(wps[run.last + 1].kind) &&
           wps[run.last + 1].segment == run.segment)
      ++run.last;
    for (int k = run.first; k <= run.last; ++k) run_of[k] = static_cast<int>(out.runs.size());
    out.runs.push_back(run);
    i = run.last + 1;
  }

  // Pass 2: each run's branch, then the tool-z search where it is bad.
  std::vector<int> run_branch(out.runs.size(), -1);
  for (std::size_t r = 0; r < out.runs.size(); ++r) {
    const SegmentRun& run = out.runs[r];
    std::array<long, 8> score{};
    for (int i = run.first; i <= run.last; ++i)
      for (int b = 0; b < 8; ++b) {
        const double q = quality(robot, options, nominal[i][b]);
        score[b] += q >= 1.0 ? 2 : (q > -kInf ? 1 : 0);
      }
    int best = static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
    if (score[best] == 0 && options.is_tool_z_free) {
      // Nothing reachable as given: the branch whose tool-z search reaches most.
      long best_count = 0;
      for (int b = 0; b < 8; ++b) {
        std::atomic<long> count = 0;
        tbb::parallel_for(tbb::blocked_range<int>(run.first, run.last + 1, 64),
                          [&](const tbb::blocked_range<int>& rr) {
                            long c = 0;
                            for (int i = rr.begin(); i != rr.end(); ++i)
                              c += search_tool_z(robot, cell, options, wps[i].T_world_tool, b,
                                                 nominal[i][b])
                                       .quality > -kInf;
                            count += c;
                          });
        if (count > best_count) best_count = count, best = b;
      }
    }
    run_branch[r] = best;
  }
  std::vector<Candidate> chosen(wps.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 64), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) {
      if (run_of[i] < 0) continue;
      const int b = run_branch[run_of[i]];
      chosen[i] = search_tool_z(robot, cell, options, wps[i].T_world_tool, b, nominal[i][b]);
    }
  });
  for (std::size_t r = 0; r < out.runs.size(); ++r) {
    const SegmentRun& run = out.runs[r];
    bool any = false;
    for (int i = run.first; i <= run.last && !any; ++i) any = chosen[i].quality > -kInf;
    if (!any) continue;
    // The label of the branch, from a reachable waypoint's joints.
    for (int i = run.first; i <= run.last; ++i)
      if (chosen[i].quality > -kInf) {
        out.runs[r].configuration_index =
            configuration_index(configuration_of(robot, chosen[i].branch.q));
        break;
      }
  }

  // Pass 3: continuity, sequentially.
  std::optional<Joints> prev;
  for (int i = 0; i < n; ++i) {
    WaypointJoints& w = out.waypoints[i];
    std::optional<Joints> q;
    if (run_of[i] >= 0) {
      const Candidate& c = chosen[i];
      if (c.quality > -kInf) {
        q = unwrap(robot, c.branch.q, prev);
        w.tool_z_rad = c.tool_z_rad;
      } else {
        w.failure = failure_elsewhere(nominal[i], &w.limit_joint);
        if (c.branch.failure == ReachFailure::joint_limit) w.limit_joint = c.branch.limit_joint;
      }
    } else {
      // A joint move: any branch, the one nearest the previous joints.
      double best_d = kInf;
      for (const Branch& b : nominal[i]) {
        if (b.failure != ReachFailure::none) continue;
        const Joints u = unwrap(robot, b.q, prev);
        const double d = prev ? joint_distance(robot, *prev, u) : -quality(robot, options, b);
        if (d < best_d) best_d = d, q = u;
      }
      if (!q) w.failure = failure_elsewhere(nominal[i], &w.limit_joint);
    }
    if (q) {
      w.q = *q;
      w.is_reachable = true;
      w.failure = ReachFailure::none;
      w.limit_joint = -1;
      w.configuration = configuration_of(robot, w.q);
      w.wrist_angle_rad = wrist_angle_rad(robot, w.q);
      const LimitMargin m = limit_margin(robot, w.q);
      w.limit_margin_rad = m.margin_rad;
      w.limit_margin_joint = m.joint;
      w.is_near_singular = w.wrist_angle_rad < options.wrist_margin_rad;
      w.is_near_limit = w.limit_margin_rad < options.joint_margin_rad;
      if (w.is_near_singular) out.near_singular.push_back(i);
      if (w.is_near_limit) out.near_limit.push_back(i);
      if (w.tool_z_rad != 0.0) ++out.tool_z_turned;
      prev = w.q;
    } else {
      out.unreachable.push_back(i);
      if (wps[i].kind == WaypointKind::surface) ++out.unreachable_surface;
    }
  }
  return out;
}

}  // namespace nde5d::kin
