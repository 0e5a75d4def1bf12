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

// How well one turn about tool z serves a group of waypoints (a row): how
// many it reaches, then the worst and the summed margin ratio (capped at 1,
// so beyond "good" nothing counts).
struct GroupScore {
  int reached = 0;
  double worst = kInf, sum = 0.0;
  [[nodiscard]] bool is_all_good(int n) const { return reached == n && worst >= 1.0; }
  [[nodiscard]] bool beats(const GroupScore& o) const {
    constexpr double kEps = 1e-9;  // a tie keeps the smaller turn
    if (reached != o.reached) return reached > o.reached;
    if (worst > o.worst + kEps) return true;
    if (worst < o.worst - kEps) return false;
    return sum > o.sum + kEps;
  }
};

GroupScore score_turn(const RobotModel& robot, const CellFrames& cell, const PathSolveOptions& o,
                      const std::vector<Waypoint>& wps, int first, int last, int b, double angle,
                      std::vector<Candidate>* out) {
  GroupScore g;
  std::array<Branch, 8> branches;
  for (int i = first; i <= last; ++i) {
    inverse_branches(
        robot, base_flange_target(cell, rotate_about_tool_z(wps[i].T_world_tool, angle)), branches);
    const double q = quality(robot, o, branches[b]);
    if (out) (*out)[i] = {branches[b], angle, q};
    if (q == -kInf) continue;
    ++g.reached;
    g.worst = std::min(g.worst, std::min(q, 1.0));
    g.sum += std::min(q, 1.0);
  }
  return g;
}

// One turn about tool z for the whole group [first, last] in branch b, so a
// row keeps one heading and the wrist does not swing from waypoint to
// waypoint: the smallest turn (0, +step, -step, +2 step, ...) that makes every
// waypoint good, else the best-scoring one. Writes the group's candidates.
void search_tool_z(const RobotModel& robot, const CellFrames& cell, const PathSolveOptions& o,
                   const std::vector<Waypoint>& wps,
                   const std::vector<std::array<Branch, 8>>& nominal, int first, int last, int b,
                   std::vector<Candidate>& chosen) {
  const int n = last - first + 1;
  GroupScore best;
  for (int i = first; i <= last; ++i) {
    const double q = quality(robot, o, nominal[i][b]);
    chosen[i] = {nominal[i][b], 0.0, q};
    if (q == -kInf) continue;
    ++best.reached;
    best.worst = std::min(best.worst, std::min(q, 1.0));
    best.sum += std::min(q, 1.0);
  }
  if (best.is_all_good(n) || !o.is_tool_z_free) return;
  const int steps = static_cast<int>(std::floor(o.tool_z_range_rad / o.tool_z_step_rad + 1e-9));
  double best_angle = 0.0;
  for (int k = 1; k <= steps && !best.is_all_good(n); ++k) {
    for (const double sign : {1.0, -1.0}) {
      const double angle = sign * k * o.tool_z_step_rad;
      const GroupScore g = score_turn(robot, cell, o, wps, first, last, b, angle, nullptr);
      if (g.beats(best)) best = g, best_angle = angle;
      if (best.is_all_good(n)) break;
    }
  }
  if (best_angle != 0.0) score_turn(robot, cell, o, wps, first, last, b, best_angle, &chosen);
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

// A joint that moved more than half a turn between neighbours: its limit
// stopped it from continuing, so it unwinds (a full-turn joint move).
bool is_wrap(const Joints& a, const Joints& b) {
  for (int j = 0; j < 6; ++j)
    if (std::abs(a[j] - b[j]) > std::numbers::pi) return true;
  return false;
}

// How many wraps the continuity sweep meets in branch b over [first, last].
int count_wraps(const RobotModel& robot, const std::vector<std::array<Branch, 8>>& nominal,
                int first, int last, int b) {
  int wraps = 0;
  std::optional<Joints> prev;
  for (int i = first; i <= last; ++i) {
    if (nominal[i][b].failure != ReachFailure::none) continue;
    const Joints q = unwrap(robot, nominal[i][b].q, prev);
    if (prev && is_wrap(*prev, q)) ++wraps;
    prev = q;
  }
  return wraps;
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

  // Rows within runs: the groups that share one tool-z turn.
  struct Group {
    int first, last, run;
  };
  std::vector<Group> groups;
  for (std::size_t r = 0; r < out.runs.size(); ++r)
    for (int i = out.runs[r].first; i <= out.runs[r].last;) {
      int last = i;
      while (last + 1 <= out.runs[r].last && wps[last + 1].row == wps[i].row) ++last;
      groups.push_back({i, last, static_cast<int>(r)});
      i = last + 1;
    }
  std::vector<Candidate> chosen(wps.size());
  auto search_groups = [&](int run, int b, std::vector<Candidate>& into) {
    tbb::parallel_for(std::size_t{0}, groups.size(), [&](std::size_t g) {
      if (groups[g].run == run)
        search_tool_z(robot, cell, options, wps, nominal, groups[g].first, groups[g].last, b, into);
    });
  };

  // Pass 2: each run's branch: the one that reaches most waypoints as given,
  // then meets the fewest joint wraps, then has the most good waypoints.
  std::vector<int> run_branch(out.runs.size(), 0);
  for (std::size_t r = 0; r < out.runs.size(); ++r) {
    const SegmentRun& run = out.runs[r];
    std::array<long, 8> reached{}, good{};
    for (int i = run.first; i <= run.last; ++i)
      for (int b = 0; b < 8; ++b) {
        const double q = quality(robot, options, nominal[i][b]);
        reached[b] += q > -kInf;
        good[b] += q >= 1.0;
      }
    const long most = *std::max_element(reached.begin(), reached.end());
    int best = -1, best_wraps = 0;
    for (int b = 0; b < 8 && most > 0; ++b) {
      if (reached[b] != most) continue;
      const int wraps = count_wraps(robot, nominal, run.first, run.last, b);
      if (best < 0 || wraps < best_wraps || (wraps == best_wraps && good[b] > good[best]))
        best = b, best_wraps = wraps;
    }
    if (best < 0 && options.is_tool_z_free) {
      // Nothing reachable as given: the branch whose tool-z search reaches most.
      long best_count = 0;
      for (int b = 0; b < 8; ++b) {
        search_groups(static_cast<int>(r), b, chosen);
        long count = 0;
        for (int i = run.first; i <= run.last; ++i) count += chosen[i].quality > -kInf;
        if (count > best_count) best_count = count, best = b;
      }
    }
    run_branch[r] = std::max(best, 0);
  }
  // The tool-z search in each row where the run's branch is bad.
  tbb::parallel_for(std::size_t{0}, groups.size(), [&](std::size_t g) {
    search_tool_z(robot, cell, options, wps, nominal, groups[g].first, groups[g].last,
                  run_branch[groups[g].run], chosen);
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
      // Within a run a wrap is a stop to unwind a joint mid-scan: report it.
      w.is_wrap = run_of[i] >= 0 && i > 0 && run_of[i - 1] == run_of[i] && prev &&
                  out.waypoints[i - 1].is_reachable && is_wrap(*prev, w.q);
      if (w.is_wrap) out.wraps.push_back(i);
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
