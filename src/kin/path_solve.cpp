// Path solving in four passes: (1) the eight nominal IK branches of every
// waypoint, in parallel; (2) each run's candidate branches, ranked by how many
// of its waypoints they reach well, and a tool-z search at the waypoints where
// a candidate is bad, in parallel; (3) the whole path's choice at once, a
// shortest path through the free waypoints' IK solutions and the runs'
// candidates, weighted by joint-move time; (4) a sequential sweep that writes
// the choice, taking within a run, joint by joint, the 2-pi equivalent nearest
// the previous waypoint, so the arm never spins a joint by a full turn between
// neighbours.

#include "nde5d/kin/path_solve.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <span>
#include <tuple>
#include <utility>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

bool starts_run(WaypointKind k) { return k != WaypointKind::transit && k != WaypointKind::home; }

// min of the two margin ratios of reachable joints q (>= 1: good).
double margin_quality(const RobotModel& robot, const PathSolveOptions& o, const Joints& q) {
  const double w = wrist_angle_rad(robot, q);
  const double l = limit_margin(robot, q).margin_rad;
  const double rw = o.wrist_margin_rad > 0.0 ? w / o.wrist_margin_rad : kInf;
  const double rl = o.joint_margin_rad > 0.0 ? l / o.joint_margin_rad : kInf;
  return std::min(rw, rl);
}

// margin_quality, -inf when unreachable.
double quality(const RobotModel& robot, const PathSolveOptions& o, const Branch& b) {
  return b.failure == ReachFailure::none ? margin_quality(robot, o, b.q) : -kInf;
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

// `out`, when not empty, holds the candidates of waypoints first..last.
GroupScore score_turn(const RobotModel& robot, const CellFrames& cell, const PathSolveOptions& o,
                      const std::vector<Waypoint>& wps, int first, int last, int b, double angle,
                      std::span<Candidate> out) {
  GroupScore g;
  std::array<Branch, 8> branches;
  for (int i = first; i <= last; ++i) {
    inverse_branches(
        robot, base_flange_target(cell, rotate_about_tool_z(wps[i].T_world_tool, angle)), branches);
    const double q = quality(robot, o, branches[b]);
    if (!out.empty()) out[i - first] = {branches[b], angle, q};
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
// waypoint good, else the best-scoring one. Writes the group's candidates
// into `out` (waypoint first at out[0]).
void search_tool_z(const RobotModel& robot, const CellFrames& cell, const PathSolveOptions& o,
                   const std::vector<Waypoint>& wps,
                   const std::vector<std::array<Branch, 8>>& nominal, int first, int last, int b,
                   std::span<Candidate> out) {
  const int n = last - first + 1;
  GroupScore best;
  for (int i = first; i <= last; ++i) {
    const double q = quality(robot, o, nominal[i][b]);
    out[i - first] = {nominal[i][b], 0.0, q};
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
      const GroupScore g = score_turn(robot, cell, o, wps, first, last, b, angle, {});
      if (g.beats(best)) best = g, best_angle = angle;
      if (best.is_all_good(n)) break;
    }
  }
  if (best_angle != 0.0) score_turn(robot, cell, o, wps, first, last, b, best_angle, out);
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

// Per joint, the 2-pi equivalents of q within the limits, q[j] first.
struct Equivalents {
  std::array<std::array<double, 5>, 6> values;
  std::array<int, 6> n{};
  [[nodiscard]] std::size_t count() const {
    std::size_t c = 1;
    for (const int k : n) c *= static_cast<std::size_t>(k);
    return c;
  }
};

Equivalents equivalents_of(const RobotModel& robot, const Joints& q) {
  Equivalents e;
  for (int j = 0; j < 6; ++j) {
    e.values[j][e.n[j]++] = q[j];
    for (int k = -2; k <= 2; ++k) {
      const double v = q[j] + k * kTwoPi;
      if (k != 0 && v >= robot.lower_rad[j] && v <= robot.upper_rad[j]) e.values[j][e.n[j]++] = v;
    }
  }
  return e;
}

// Appends every combination of `e` (q itself first) while `out` holds fewer
// than kMaxIkSolutions.
void append_equivalents(const Equivalents& e, std::vector<Joints>& out) {
  std::array<int, 6> pick{};
  while (out.size() < static_cast<std::size_t>(kMaxIkSolutions)) {
    Joints& v = out.emplace_back();
    for (int j = 0; j < 6; ++j) v[j] = e.values[j][pick[j]];
    int j = 0;  // odometer over the per-joint choices
    while (j < 6 && ++pick[j] == e.n[j]) pick[j++] = 0;
    if (j == 6) break;
  }
}

// How many choices a free waypoint has: its IK solutions (every reachable
// branch's equivalents), at most kMaxIkSolutions.
std::size_t count_free_choices(const RobotModel& robot, const std::array<Branch, 8>& branches) {
  std::size_t count = 0;
  for (const Branch& b : branches)
    if (b.failure == ReachFailure::none) count += equivalents_of(robot, b.q).count();
  return std::min(count, static_cast<std::size_t>(kMaxIkSolutions));
}

// Those choices, larger margins first (so a tie in the whole-path choice
// keeps them), written to `out` (count_free_choices entries); `scratch` is
// working space.
void free_choices(const RobotModel& robot, const PathSolveOptions& o,
                  const std::array<Branch, 8>& branches, std::vector<Joints>& scratch,
                  std::span<Joints> out) {
  scratch.clear();
  for (const Branch& b : branches)
    if (b.failure == ReachFailure::none) append_equivalents(equivalents_of(robot, b.q), scratch);
  std::array<std::pair<double, std::size_t>, kMaxIkSolutions> order;
  for (std::size_t k = 0; k < scratch.size(); ++k)
    order[k] = {-margin_quality(robot, o, scratch[k]), k};
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(scratch.size()));
  for (std::size_t k = 0; k < scratch.size(); ++k) out[k] = scratch[order[k].second];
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

// What the whole-path choice minimises, in this order: moves the caller's
// check rejected, the synchronised joint-move time (the slowest joint at
// full speed), the summed joint travel.
struct Cost {
  int blocked = 0;
  double time_s = 0.0;
  double travel_rad = 0.0;
  Cost operator+(const Cost& o) const {
    return {blocked + o.blocked, time_s + o.time_s, travel_rad + o.travel_rad};
  }
  bool operator<(const Cost& o) const {
    return std::tie(blocked, time_s, travel_rad) < std::tie(o.blocked, o.time_s, o.travel_rad);
  }
  // Below by more than rounding, so choices that differ only by it (the 2-pi
  // equivalents of a joint that never meets its limit) keep the one listed
  // first rather than the one the rounding favours.
  [[nodiscard]] bool is_clearly_below(const Cost& o) const {
    constexpr double kTie = 1e-9;  // s, rad
    if (blocked != o.blocked) return blocked < o.blocked;
    if (std::abs(time_s - o.time_s) > kTie) return time_s < o.time_s;
    return travel_rad < o.travel_rad - kTie;
  }
};

Cost move_cost(const RobotModel& robot, const Joints& a, const Joints& b) {
  Cost c;
  for (int j = 0; j < 6; ++j) {
    const double d = std::abs(a[j] - b[j]);
    c.time_s = std::max(c.time_s, d / robot.max_velocity_radps[j]);
    c.travel_rad += d;
  }
  return c;
}

// A run's choice in the whole-path search: one candidate, started at its
// first reached waypoint from one equivalent of its joints and swept as pass
// 4 writes it; the joints it arrives and leaves with and its travel inside.
struct RunState {
  Joints entry{}, exit{};
  Cost inner;
  std::size_t candidate = 0;  ///< index into the run's candidates
  int entry_waypoint = 0;
};

// A reachable free waypoint or a run that reaches any waypoint, in path order,
// with `size` choices; choice k is at first + k in the search's arrays.
struct Stage {
  int run = -1;  ///< -1: the free waypoint `waypoint`
  int waypoint = 0;
  std::size_t first = 0, size = 0;
};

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
  const std::size_t n_runs = out.runs.size();
  auto run_size = [&](std::size_t r) {
    return static_cast<std::size_t>(out.runs[r].last - out.runs[r].first) + 1;
  };

  // Rows within runs: the groups that share one tool-z turn; run r's are
  // groups[run_groups[r], run_groups[r + 1]).
  struct Group {
    int first, last, run;
  };
  std::vector<Group> groups;
  std::vector<std::size_t> run_groups(n_runs + 1, 0);
  for (std::size_t r = 0; r < n_runs; ++r) {
    run_groups[r] = groups.size();
    for (int i = out.runs[r].first; i <= out.runs[r].last;) {
      int last = i;
      while (last + 1 <= out.runs[r].last && wps[last + 1].row == wps[i].row) ++last;
      groups.push_back({i, last, static_cast<int>(r)});
      i = last + 1;
    }
  }
  run_groups[n_runs] = groups.size();

  // Pass 2: each run's candidate branches: those that reach most waypoints as
  // given, then meet the fewest joint wraps, then have the most good
  // waypoints; the whole-path choice picks among them.
  std::vector<std::vector<int>> candidates(n_runs);
  std::vector<Candidate> scratch;
  for (std::size_t r = 0; r < n_runs; ++r) {
    const SegmentRun& run = out.runs[r];
    std::array<long, 8> reached{}, good{};
    for (int i = run.first; i <= run.last; ++i)
      for (int b = 0; b < 8; ++b) {
        const double q = quality(robot, options, nominal[i][b]);
        reached[b] += q > -kInf;
        good[b] += q >= 1.0;
      }
    const long most = *std::max_element(reached.begin(), reached.end());
    if (most > 0) {
      std::array<int, 8> wraps{};
      int fewest = std::numeric_limits<int>::max();
      long most_good = -1;
      for (int b = 0; b < 8; ++b) {
        if (reached[b] != most) continue;
        wraps[b] = count_wraps(robot, nominal, run.first, run.last, b);
        if (wraps[b] < fewest || (wraps[b] == fewest && good[b] > most_good))
          fewest = wraps[b], most_good = good[b];
      }
      for (int b = 0; b < 8; ++b)
        if (reached[b] == most && wraps[b] == fewest && good[b] == most_good)
          candidates[r].push_back(b);
    } else if (options.is_tool_z_free) {
      // Nothing reachable as given: the branches whose tool-z search reaches most.
      scratch.resize(run_size(r));
      std::array<long, 8> found{};
      for (int b = 0; b < 8; ++b) {
        tbb::parallel_for(run_groups[r], run_groups[r + 1], [&](std::size_t g) {
          search_tool_z(robot, cell, options, wps, nominal, groups[g].first, groups[g].last, b,
                        std::span(scratch).subspan(
                            static_cast<std::size_t>(groups[g].first - run.first),
                            static_cast<std::size_t>(groups[g].last - groups[g].first + 1)));
        });
        for (const Candidate& c : scratch) found[b] += c.quality > -kInf;
      }
      const long best = *std::max_element(found.begin(), found.end());
      for (int b = 0; b < 8 && best > 0; ++b)
        if (found[b] == best) candidates[r].push_back(b);
    }
    // Nothing reachable at all: branch 0 reports the failures.
    if (candidates[r].empty()) candidates[r].push_back(0);
  }

  // The tool-z search in each row where a candidate is bad. Run r's
  // candidate k holds waypoint i at table[table_at[r] + k * size + i - first].
  std::vector<std::size_t> table_at(n_runs, 0);
  std::size_t table_size = 0;
  for (std::size_t r = 0; r < n_runs; ++r) {
    table_at[r] = table_size;
    table_size += run_size(r) * candidates[r].size();
  }
  std::vector<Candidate> table(table_size);
  auto candidate_at = [&](std::size_t r, std::size_t k, int i) -> Candidate& {
    return table[table_at[r] + k * run_size(r) + static_cast<std::size_t>(i - out.runs[r].first)];
  };
  std::vector<std::pair<std::size_t, std::size_t>> searches;  // (group, candidate)
  for (std::size_t g = 0; g < groups.size(); ++g)
    for (std::size_t k = 0; k < candidates[groups[g].run].size(); ++k) searches.emplace_back(g, k);
  tbb::parallel_for(std::size_t{0}, searches.size(), [&](std::size_t t) {
    const auto [g, k] = searches[t];
    const Group& group = groups[g];
    search_tool_z(robot, cell, options, wps, nominal, group.first, group.last,
                  candidates[group.run][k],
                  std::span(&candidate_at(group.run, k, group.first),
                            static_cast<std::size_t>(group.last - group.first + 1)));
  });

  // Pass 3: the whole-path choice, a shortest path through stages in path
  // order: each reachable free waypoint with its IK solutions (larger margins
  // first, so a tie keeps them), each run with its candidates.
  std::vector<std::vector<RunState>> run_states(n_runs);
  tbb::parallel_for(std::size_t{0}, n_runs, [&](std::size_t r) {
    const SegmentRun& run = out.runs[r];
    std::vector<Joints> starts;
    for (std::size_t k = 0; k < candidates[r].size(); ++k) {
      int first = run.first;
      while (first <= run.last && candidate_at(r, k, first).quality == -kInf) ++first;
      if (first > run.last) continue;
      starts.clear();
      append_equivalents(equivalents_of(robot, candidate_at(r, k, first).branch.q), starts);
      for (const Joints& start : starts) {
        if (run_states[r].size() == static_cast<std::size_t>(kMaxIkSolutions)) return;
        RunState st{start, start, {}, k, first};
        for (int i = first + 1; i <= run.last; ++i) {
          const Candidate& c = candidate_at(r, k, i);
          if (c.quality == -kInf) continue;
          const Joints q = unwrap(robot, c.branch.q, st.exit);
          st.inner = st.inner + move_cost(robot, st.exit, q);
          st.exit = q;
        }
        run_states[r].push_back(st);
      }
    }
  });
  std::vector<Stage> stages;
  for (int i = 0; i < n; ++i)
    if (const int r = run_of[i]; r < 0)
      stages.push_back({-1, i});
    else if (i == out.runs[r].first)
      stages.push_back({r, i, 0, run_states[r].size()});
  tbb::parallel_for(std::size_t{0}, stages.size(), [&](std::size_t s) {
    if (stages[s].run < 0) stages[s].size = count_free_choices(robot, nominal[stages[s].waypoint]);
  });
  std::erase_if(stages, [](const Stage& s) { return s.size == 0; });  // unreachable: passed over
  std::size_t n_choices = 0;
  for (Stage& s : stages) s.first = n_choices, n_choices += s.size;
  std::vector<Joints> free_joints(n_choices);  // a run's slots stay unused
  auto fill_free = [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<Joints> scratch;
    for (std::size_t s = range.begin(); s != range.end(); ++s)
      if (stages[s].run < 0)
        free_choices(robot, options, nominal[stages[s].waypoint], scratch,
                     std::span(free_joints).subspan(stages[s].first, stages[s].size));
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, stages.size(), 256), fill_free);
  auto entry_of = [&](const Stage& s, std::size_t k) -> const Joints& {
    return s.run < 0 ? free_joints[s.first + k] : run_states[s.run][k].entry;
  };
  auto exit_of = [&](const Stage& s, std::size_t k) -> const Joints& {
    return s.run < 0 ? free_joints[s.first + k] : run_states[s.run][k].exit;
  };
  auto inner_of = [&](const Stage& s, std::size_t k) {
    return s.run < 0 ? Cost{} : run_states[s.run][k].inner;
  };
  // Layer by layer, each choice's cheapest way in (`from`: the choice before).
  // With a feasibility check, the moves in are asked cheapest first, until no
  // unasked one could win.
  static_assert(kMaxIkSolutions <= 256, "from holds a choice in a byte");
  std::vector<std::uint8_t> from(n_choices, 0);
  std::vector<Cost> cost, next, via;
  std::vector<std::size_t> order, asked;
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const Stage& c = stages[s];
    next.resize(c.size);
    for (std::size_t x = 0; x < c.size; ++x) {
      if (s == 0) {
        next[x] = inner_of(c, x);
        continue;
      }
      const Stage& p = stages[s - 1];
      via.resize(p.size);
      for (std::size_t a = 0; a < p.size; ++a)
        via[a] = cost[a] + move_cost(robot, exit_of(p, a), entry_of(c, x));
      std::size_t best = 0;
      if (!options.is_joint_move_clear || (p.run >= 0 && c.run >= 0)) {
        for (std::size_t a = 1; a < p.size; ++a)
          if (via[a].is_clearly_below(via[best])) best = a;
      } else {
        order.resize(p.size);
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::sort(order.begin(), order.end(),
                  [&](std::size_t a, std::size_t b) { return via[a] < via[b]; });
        asked.clear();
        std::optional<Cost> least;
        for (const std::size_t a : order) {
          if (least && least->is_clearly_below(via[a])) break;
          if (!options.is_joint_move_clear(exit_of(p, a), entry_of(c, x))) ++via[a].blocked;
          if (!least || via[a] < *least) least = via[a];
          asked.push_back(a);
        }
        std::sort(asked.begin(), asked.end());
        best = asked[0];
        for (const std::size_t a : asked)
          if (via[a].is_clearly_below(via[best])) best = a;
      }
      next[x] = via[best] + inner_of(c, x);
      from[c.first + x] = static_cast<std::uint8_t>(best);
    }
    std::swap(cost, next);
  }
  std::vector<std::size_t> run_pick(n_runs, kNone), free_pick(wps.size(), kNone);
  if (!stages.empty()) {
    std::size_t x = 0;
    for (std::size_t y = 1; y < cost.size(); ++y)
      if (cost[y].is_clearly_below(cost[x])) x = y;
    for (std::size_t s = stages.size(); s-- > 0; x = from[stages[s].first + x]) {
      if (stages[s].run < 0)
        free_pick[stages[s].waypoint] = stages[s].first + x;
      else
        run_pick[stages[s].run] = x;
    }
  }
  for (std::size_t r = 0; r < n_runs; ++r)
    if (run_pick[r] != kNone) {
      // The label of the branch, from its first reached waypoint's joints.
      const RunState& st = run_states[r][run_pick[r]];
      out.runs[r].configuration_index = configuration_index(
          configuration_of(robot, candidate_at(r, st.candidate, st.entry_waypoint).branch.q));
    }

  // Pass 4: the chosen joints, sequentially.
  std::optional<Joints> prev;
  int prev_index = -1;
  for (int i = 0; i < n; ++i) {
    WaypointJoints& w = out.waypoints[i];
    std::optional<Joints> q;
    if (const int r = run_of[i]; r >= 0) {
      // No choice: nothing reachable, and candidate 0 reports the failures.
      const RunState* st = run_pick[r] == kNone ? nullptr : &run_states[r][run_pick[r]];
      const Candidate& c = candidate_at(r, st ? st->candidate : 0, i);
      if (c.quality > -kInf) {
        q = i == st->entry_waypoint ? st->entry : unwrap(robot, c.branch.q, prev);
        w.tool_z_rad = c.tool_z_rad;
      } else {
        w.failure = failure_elsewhere(nominal[i], &w.limit_joint);
        if (c.branch.failure == ReachFailure::joint_limit) w.limit_joint = c.branch.limit_joint;
      }
    } else if (free_pick[i] != kNone) {
      q = free_joints[free_pick[i]];
    } else {
      w.failure = failure_elsewhere(nominal[i], &w.limit_joint);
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
      if (prev) {
        for (int j = 0; j < 6; ++j) out.joint_travel_rad[j] += std::abs(w.q[j] - (*prev)[j]);
        if (run_of[i] < 0 || run_of[prev_index] < 0)
          out.joint_move_time_s += move_cost(robot, *prev, w.q).time_s;
      }
      prev = w.q;
      prev_index = i;
    } else {
      out.unreachable.push_back(i);
      if (wps[i].kind == WaypointKind::surface) ++out.unreachable_surface;
    }
  }
  return out;
}

}  // namespace nde5d::kin
