#pragma once
// Joint solutions along a toolpath: IK at every waypoint, one configuration
// per segment, the configurations and turns of the whole path chosen for the
// least joint travel, rotation about the probe axis where the nominal
// orientation is out of reach or near the wrist singularity, and a
// reachability report that lists every waypoint it could not solve.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/joints.hpp"
#include "nde5d/kin/robot.hpp"

namespace nde5d::kin {

/// Options of solve_path; YAML names under `robot:` in brackets.
struct PathSolveOptions {
  /// [wrist_margin] |theta5| below this is near the wrist singularity
  /// (radians, >= 0; default 10 deg).
  double wrist_margin_rad = 0.17453292519943295;
  /// [joint_margin] closer than this to a joint limit is flagged (radians,
  /// >= 0; default 2 deg).
  double joint_margin_rad = 0.03490658503988659;
  /// [tool_z.free] the probe is symmetric about its axis, so the tool may be
  /// turned about its z axis when that helps.
  bool is_tool_z_free = true;
  /// [tool_z.range] largest turn either way (radians, in [0, pi]; default pi).
  double tool_z_range_rad = 3.141592653589793;
  /// [tool_z.step] search step (radians, > 0; default 5 deg).
  double tool_z_step_rad = 0.08726646259971647;
  /// Not in YAML (the caller sets it, e.g. to an arm-collision check): whether
  /// the joint move from `from` to `to` is clear. When set, the whole-path
  /// choice takes the fewest moves to or from a transit or home waypoint that
  /// it rejects: none while another choice exists; where every choice has one
  /// it takes the best of those, so the waypoints stay solved and the
  /// collision is left for the motion check to report. Called on the calling
  /// thread, cheapest move first, only for moves that could still be chosen.
  std::function<bool(const Joints& from, const Joints& to)> is_joint_move_clear;

  /// Throws OptionError naming "robot.wrist_margin", "robot.joint_margin",
  /// "robot.tool_z.range" or "robot.tool_z.step".
  void validate() const;
};

/// The solution at one waypoint.
struct WaypointJoints {
  Joints q{};                   ///< radians, model convention (valid when is_reachable)
  Configuration configuration;  ///< of q (the segment's, when reachable)
  bool is_reachable = false;
  ReachFailure failure = ReachFailure::workspace;
  /// The joint (0-based) out of its limits in the segment's branch, when that
  /// is why it failed (failure joint_limit, or configuration), else -1.
  int limit_joint = -1;
  double tool_z_rad = 0.0;        ///< turn about the tool z applied (0 = nominal)
  double wrist_angle_rad = 0.0;   ///< |theta5| of q
  double limit_margin_rad = 0.0;  ///< smallest joint distance to a limit
  int limit_margin_joint = -1;
  bool is_near_singular = false;  ///< wrist_angle_rad < wrist_margin_rad even after the search
  bool is_near_limit = false;     ///< limit_margin_rad < joint_margin_rad
  /// A joint had to turn back by about a full revolution from the previous
  /// waypoint of its run (it reached its limit): the controller stops to unwind.
  bool is_wrap = false;
};

/// A run of consecutive waypoints that keeps one configuration: same segment
/// id, none of them transit or home (those are joint moves, where a
/// configuration change is allowed).
struct SegmentRun {
  int first = 0, last = 0;  ///< waypoint indices, inclusive
  int segment = 0;
  int configuration_index =
      -1;  ///< configuration_index() of the run's branch; -1 if none reachable
};

struct PathSolution {
  std::vector<WaypointJoints> waypoints;  ///< one per toolpath waypoint
  std::vector<SegmentRun> runs;
  std::vector<int> unreachable;    ///< every unreachable waypoint index, in order
  int unreachable_surface = 0;     ///< how many of those are surface waypoints
  std::vector<int> near_singular;  ///< reachable but still within the wrist margin
  std::vector<int> near_limit;     ///< reachable but within the joint margin
  std::vector<int> wraps;          ///< waypoints with is_wrap
  int tool_z_turned = 0;           ///< waypoints solved with a tool-z turn
  /// Per joint, the summed |dq| between consecutive reachable waypoints
  /// (radians; an unreachable waypoint is passed over).
  std::array<double, 6> joint_travel_rad{};
  /// The summed synchronised duration (the slowest joint at full speed,
  /// max_j |dq_j| / max_velocity_j) of the moves between consecutive
  /// reachable waypoints of which one is a transit or home waypoint (seconds).
  double joint_move_time_s = 0.0;
};

/// Solves every waypoint of `path` (T_world_tool) for `robot` standing in
/// `cell`. Within a run (SegmentRun) it keeps one branch (front/up/flip): one
/// of those that reach the most waypoints as given, then meet the fewest
/// joint wraps (a joint stopped by its limit), then have the most waypoints
/// away from the singularity and limit margins. In each row (consecutive
/// waypoints of a run with one row id) where a branch is unreachable,
/// near-singular or near a limit and the tool z is free, it tries turns 0,
/// +step, -step, +2 step, ... up to the range, one turn for the whole row so
/// the wrist does not swing along it, and keeps the first that makes the row
/// good, else the best (most reached, then the largest worst margin ratio).
/// The configurations and turns of the whole path are then chosen at once, as
/// a shortest path over the waypoints: each transit and home waypoint takes
/// any of its IK solutions (every branch, every 2 pi equivalent within the
/// limits), each run any of its tied branches and the equivalents of its
/// first joints; within a run each waypoint takes the equivalents closest to
/// the previous waypoint's joints. The cost is, in this order, the moves
/// options.is_joint_move_clear rejects, the summed synchronised joint-move
/// time (max_j |dq_j| / max_velocity_j) of every consecutive pair, the summed
/// |dq|; costs equal to 1e-9 (s, rad) keep the branch listed first, the
/// equivalents nearest zero and, at a free waypoint, the solution with the
/// larger margins. Parallel over waypoints, rows and runs
/// (TBB). Throws OptionError from options.validate()/cell.validate(); never
/// throws per waypoint.
PathSolution solve_path(const RobotModel& robot, const CellFrames& cell, const Toolpath& path,
                        const PathSolveOptions& options);

}  // namespace nde5d::kin
