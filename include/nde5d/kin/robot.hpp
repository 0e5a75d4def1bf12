#pragma once
// A 6-axis arm with a spherical wrist: its OPW geometry, joint limits, speed
// limits and controller convention, with forward and inverse kinematics that
// apply the limits. The model is the state `kin` reuses across millions of
// IK calls; it is a plain value (copyable, no hidden engine).
//
// Frames: `base` is the robot's base_link (axis 1 along +z through the
// origin, the floor mounting plate on most arms); `flange` is ROS-Industrial
// `tool0` (origin on the mounting face, z out of it), which is also the
// controller's "tool 0" frame. Joint values are in the robot model's (URDF)
// convention; controller.hpp converts to what a teach pendant shows.

#include <array>
#include <string>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/joints.hpp"
#include "nde5d/kin/opw.hpp"

namespace nde5d::kin {

/// How a controller's joint angles differ from the model's:
///   q_coupled[2] = q[2] - j23_factor * q[1]   (the other joints unchanged)
///   q_controller[i] = signs[i] * q_coupled[i] + offsets_rad[i]
/// Fanuc arms use j23_factor = 1: the pendant's J3 is the forearm's angle to
/// the horizontal, the URDF's J3 the angle to the upper arm (the ROS-Industrial
/// Fanuc driver's J23_factor, which maps controller to URDF as
/// J3_urdf = J3_controller + J23_factor * J2_controller).
struct ControllerConvention {
  std::array<double, 6> signs{1, 1, 1, 1, 1, 1};  ///< each +1 or -1
  std::array<double, 6> offsets_rad{};
  double j23_factor = 0.0;  ///< -1, 0 or 1
};

/// One arm. Fill it from a preset (presets.hpp), a YAML file
/// (robot_yaml.hpp), or by hand and call validate().
struct RobotModel {
  std::string name;
  OpwParameters opw;
  std::array<double, 6> lower_rad{};  ///< joint limits, model convention
  std::array<double, 6> upper_rad{};
  std::array<double, 6> max_velocity_radps{};       ///< > 0
  std::array<double, 6> max_acceleration_radps2{};  ///< > 0
  ControllerConvention controller;
  /// The controller's world frame (where its Cartesian positions and user
  /// frames are expressed) in base_link: on Fanuc arms it sits at the J2
  /// height (c1 above base_link); identity on ABB and KUKA.
  Pose T_base_controller = Pose::Identity();

  /// Throws OptionError naming the field under `field_prefix` (e.g.
  /// "robot.joint_limits.upper[2]") when a value is not finite, a lower limit
  /// is not below its upper limit, a limit lies beyond +-3 pi, a speed or
  /// acceleration is not positive, or j23_factor is not -1, 0 or 1.
  void validate(const std::string& field_prefix = "robot") const;
};

/// Flange pose in the base frame (T_base_flange) for joints `q` (radians).
/// No limits are checked. Never throws.
Pose forward(const RobotModel& robot, const Joints& q);

/// Why a branch or a waypoint has no usable solution.
enum class ReachFailure {
  none,           ///< reachable
  workspace,      ///< wrist centre out of reach: no real solution
  joint_limit,    ///< solutions exist, but a joint is outside its limits
  configuration,  ///< reachable only in another configuration than its segment's
};
std::string_view to_string(ReachFailure failure);

/// One inverse-kinematics branch after the joint limits: `q` is the
/// equivalent (by multiples of 2 pi per joint) closest to zero that lies
/// within the limits, or the principal value when none does.
struct Branch {
  Joints q{};
  ReachFailure failure = ReachFailure::workspace;
  int limit_joint = -1;  ///< first joint outside its limits (0-based), or -1
};

/// The eight closed-form branches of T_base_flange, indexed as in
/// opw_inverse (bit 2 shoulder, bit 1 elbow, bit 0 wrist), each checked against
/// the limits. Never throws, never allocates.
void inverse_branches(const RobotModel& robot, const Pose& T_base_flange,
                      std::array<Branch, 8>& branches);

/// Every solution within the joint limits, including each joint's +-2 pi
/// equivalents that fit its range (a Fanuc J6 of +-360 degrees gives two), each
/// labelled with its configuration. At most kMaxIkSolutions (the rest are
/// dropped; with limits within +-3 pi that needs more than 3 equivalents of
/// five joints, which no real arm has).
inline constexpr int kMaxIkSolutions = 128;
struct IkSolutions {
  std::array<Joints, kMaxIkSolutions> q{};
  std::array<Configuration, kMaxIkSolutions> configuration{};
  int count = 0;
};
/// Fills `out`; never throws, never allocates.
void inverse(const RobotModel& robot, const Pose& T_base_flange, IkSolutions& out);

/// The configuration of joints `q` (model convention) on an OPW arm, with
/// theta = q * sign_corrections - offsets (the paper's angles):
///  - is_front: the wrist centre lies on the +x side of link 1, i.e.
///    c2 sin(theta2) + k sin(theta2 + theta3 + psi3) + a1 >= 0 with
///    k = hypot(a2, c3), psi3 = atan2(a2, c3). (Axis 1 points the arm at it.)
///  - is_up: the elbow (axis 3) lies above the line from axis 2 to the wrist
///    centre: sin(theta3 + psi3) > 0 for a front configuration, < 0 for a back
///    one (the back arm is the front one mirrored through axis 1).
///  - is_flip: joint 5 < 0 in the model convention (joints.hpp).
///  - turns[i]: k with q[i] in (-pi + 2 pi k, pi + 2 pi k].
/// The eight branches of inverse_branches() have eight distinct
/// (is_front, is_up, is_flip) labels away from singularities.
Configuration configuration_of(const RobotModel& robot, const Joints& q);

/// Index 0..7 of the (is_front, is_up, is_flip) label, turns ignored:
/// 4 * !is_front + 2 * !is_up + is_flip.
int configuration_index(const Configuration& c);

/// The wrist-singularity measure |theta5| (radians, 0 = singular) of `q`.
double wrist_angle_rad(const RobotModel& robot, const Joints& q);

/// Smallest distance (radians) of any joint to its nearest limit, and which
/// joint that is (0-based). Negative when outside.
struct LimitMargin {
  double margin_rad = 0.0;
  int joint = -1;
};
LimitMargin limit_margin(const RobotModel& robot, const Joints& q);

}  // namespace nde5d::kin
