#pragma once
// The frames of a robot cell: the part's (world) frame, the robot's base in
// it, and the probe's tool centre point on the flange.

#include <string>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/joints.hpp"
#include "nde5d/kin/robot.hpp"

namespace nde5d::kin {

/// Where the robot stands and what it holds. Metres, radians.
struct CellFrames {
  Pose T_world_base = Pose::Identity();   ///< robot base_link in the part's frame
  Pose T_flange_tool = Pose::Identity();  ///< probe TCP on the flange (tool0), z along the probe

  /// Throws OptionError "robot.base.xyz" / "robot.base.rpy" / "robot.tool.xyz" /
  /// "robot.tool.rpy" when a translation is not finite or a rotation is not
  /// orthonormal with determinant 1 (to 1e-6).
  void validate() const;
};

/// The flange target in the base frame for a tool target in the world:
/// T_base_flange = T_world_base^-1 * T_world_tool * T_flange_tool^-1.
Pose base_flange_target(const CellFrames& cell, const Pose& T_world_tool);

/// The tool pose in the world for joints `q`.
Pose world_tool_pose(const RobotModel& robot, const CellFrames& cell, const Joints& q);

/// The user frame that makes the part's frame the program's frame, as a
/// controller stores it: the world (part) frame expressed in the controller's
/// world frame, T_controller_world = T_base_controller^-1 * T_world_base^-1.
/// A waypoint's T_world_tool is then directly its position in that user frame.
Pose controller_user_frame(const RobotModel& robot, const CellFrames& cell);

/// Rotation by `angle_rad` about the tool's own z axis (the probe axis):
/// T_world_tool * Rz(angle). The TCP does not move.
Pose rotate_about_tool_z(const Pose& T_world_tool, double angle_rad);

}  // namespace nde5d::kin
