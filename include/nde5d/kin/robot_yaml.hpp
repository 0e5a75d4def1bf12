#pragma once
// Robot models from YAML files (format in docs/robots.md). Numbers may carry
// units: lengths "150 mm" (bare = m), angles "-90 deg" (bare = rad), speeds
// "150 deg/s" (bare = rad/s), accelerations "500 deg/s^2" (bare = rad/s^2).

#include <string>

#include "nde5d/kin/opw.hpp"
#include "nde5d/kin/robot.hpp"

namespace nde5d::kin {

/// Reads an nde5d robot file: name, opw {a1 a2 b c1 c2 c3 c4}, offsets,
/// sign_corrections, joint_limits {lower upper velocity [acceleration]},
/// optional controller {j23_factor signs offsets, base_to_world (a pose,
/// schema::parse_pose's grammar) or base_to_world_xyz (a translation)}.
/// Throws FileError "<path>: <field>: ..." (with the YAML line where known)
/// when the file is missing, not YAML, or a field is missing, malformed or out
/// of range (RobotModel::validate's checks, fields named as in the file).
RobotModel read_robot_yaml(const std::string& path);

/// Reads a ROS-Industrial opw_kinematics parameter file
/// (opw_kinematics_geometric_parameters, opw_kinematics_joint_offsets with
/// rosparam `deg(x)` or plain radians, opw_kinematics_joint_sign_corrections).
/// Throws FileError naming the path and the field.
OpwParameters read_opw_parameters_yaml(const std::string& path);

}  // namespace nde5d::kin
