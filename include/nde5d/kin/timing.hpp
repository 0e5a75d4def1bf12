#pragma once
// Scan-time estimates: surface rows at a Cartesian scan speed, every other
// move a synchronized joint move with trapezoidal velocity profiles.

#include <functional>
#include <vector>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/robot.hpp"

namespace nde5d::kin {

/// Options of the time estimate; YAML names under `robot:` in brackets.
struct TimingOptions {
  /// [scan_speed] TCP speed along a surface row (m/s, > 0; default 50 mm/s).
  double scan_speed_mps = 0.05;
  /// [joint_speed_scale] fraction (0, 1] of every joint's velocity and
  /// acceleration limit used by joint moves (a program's J-move override).
  double joint_speed_scale = 1.0;

  /// Throws OptionError "robot.scan_speed" / "robot.joint_speed_scale".
  void validate() const;
};

/// Time (s) of a rest-to-rest move over `distance` (>= 0) with a trapezoidal
/// (or, when too short to reach full speed, triangular) velocity profile:
///   d >= v^2/a: t = d/v + v/a;  else t = 2 sqrt(d/a).
/// Requires v > 0, a > 0; never throws.
double trapezoid_time_s(double distance, double max_velocity, double max_acceleration);

/// A synchronized joint move from `from` to `to` (radians): every joint's
/// profile is stretched to the slowest joint's, so all finish together and
/// the move takes max over joints of trapezoid_time_s(|dq|, scale v, scale a).
double joint_move_time_s(const RobotModel& robot, const Joints& from, const Joints& to,
                         double speed_scale = 1.0);

/// A move along a surface row: the TCP distance at scan speed, unless a joint
/// would exceed its speed limit, in which case the controller slows down to
/// that joint's speed: max(|p_to - p_from| / v_scan, max_j |dq_j| / v_j).
double scan_move_time_s(const RobotModel& robot, const Eigen::Vector3d& p_from,
                        const Eigen::Vector3d& p_to, const Joints& q_from, const Joints& q_to,
                        const TimingOptions& options);

struct SegmentTime {
  int segment = 0;
  double scan_s = 0.0;  ///< surface-row moves into waypoints of this segment
  double move_s = 0.0;  ///< every other move into waypoints of this segment
};

struct ScanTime {
  double scan_s = 0.0, move_s = 0.0;
  std::vector<SegmentTime> segments;  ///< in order of first appearance
  /// Moves with an unreachable end, timed as TCP distance at scan speed.
  int moves_estimated = 0;
  [[nodiscard]] double total_s() const { return scan_s + move_s; }
};

/// The time to run `path` with the joint solution `solution` (from
/// solve_path on the same path). A move from waypoint i to i+1 is a scan move
/// when both are surface waypoints of the same segment and row, otherwise a
/// joint move. Throws OptionError from options.validate(), InputError when
/// solution and path differ in size.
ScanTime estimate_time(const RobotModel& robot, const Toolpath& path, const PathSolution& solution,
                       const TimingOptions& options);

/// Each move's time as estimate_time counts it: element i is the move into
/// waypoint i (0 for the first), NaN where an end is unreachable (which
/// estimate_time times as TCP distance at scan speed). Throws as
/// estimate_time does.
std::vector<double> move_times_s(const RobotModel& robot, const Toolpath& path,
                                 const PathSolution& solution, const TimingOptions& options);

/// A weight for order::OrderOptions::time_cost: seconds from waypoint i to
/// waypoint j of `path` (any order), using the joints solve_path finds for
/// `path` as given (so each segment keeps one configuration). Same-row surface
/// pairs are scan moves, the rest joint moves; a pair with an unreachable end
/// costs its TCP distance at scan speed. Solves the path once, up front;
/// the callable is thread-safe and does not allocate. Throws what solve_path
/// and options.validate() throw.
std::function<double(int i, int j)> time_weight(const RobotModel& robot, const CellFrames& cell,
                                                const Toolpath& path,
                                                const PathSolveOptions& solve_options,
                                                const TimingOptions& options);

}  // namespace nde5d::kin
