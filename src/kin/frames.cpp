// Cell frames: the only place the base and tool offsets are composed.

#include "nde5d/kin/frames.hpp"

#include <cmath>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

namespace {

void check_pose(const Pose& T, const std::string& field) {
  if (!T.translation().allFinite()) throw OptionError(field + ".xyz", "must be finite");
  const Eigen::Matrix3d R = T.linear();
  if (!R.allFinite() || !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      std::abs(R.determinant() - 1.0) > 1e-6)
    throw OptionError(field + ".rpy", "is not a rotation");
}

}  // namespace

void CellFrames::validate() const {
  check_pose(T_world_base, "robot.base");
  check_pose(T_flange_tool, "robot.tool");
}

Pose base_flange_target(const CellFrames& cell, const Pose& T_world_tool) {
  return cell.T_world_base.inverse(Eigen::Isometry) * T_world_tool *
         cell.T_flange_tool.inverse(Eigen::Isometry);
}

Pose world_tool_pose(const RobotModel& robot, const CellFrames& cell, const Joints& q) {
  return cell.T_world_base * forward(robot, q) * cell.T_flange_tool;
}

Pose controller_user_frame(const RobotModel& robot, const CellFrames& cell) {
  return robot.T_base_controller.inverse(Eigen::Isometry) *
         cell.T_world_base.inverse(Eigen::Isometry);
}

Pose rotate_about_tool_z(const Pose& T_world_tool, double angle_rad) {
  return T_world_tool * Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ());
}

}  // namespace nde5d::kin
