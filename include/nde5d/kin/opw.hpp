#pragma once
// Closed-form kinematics of 6-axis arms with an ortho-parallel basis and a
// spherical wrist (OPW): Brandstötter, Angerer, Hofbaur, "An analytical
// solution of the inverse kinematics problem of industrial serial
// manipulators with an ortho-parallel basis and a spherical wrist", Austrian
// Robotics Workshop 2014. Parameter names and the joint convention follow
// that paper and its reference implementation (opw_kinematics):
//   theta[i] = q[i] * sign_corrections[i] - offsets_rad[i]
// where q is the robot model's joint vector (the URDF one) and theta the
// paper's. The base frame is the robot's base_link (axis 1 along +z, J2 at
// height c1); the end frame is the flange frame, ROS-Industrial `tool0` (z out
// of the mounting face), named "flange" in nde5d (T_base_flange).

#include <array>
#include <string>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/joints.hpp"

namespace nde5d::kin {

/// The seven OPW lengths (metres) and the joint convention of one arm.
struct OpwParameters {
  double a1_m = 0.0;                    ///< axis 1 to axis 2, along x of link 1
  double a2_m = 0.0;                    ///< axis 3 to the forearm line (negative on most arms)
  double b_m = 0.0;                     ///< lateral offset of the arm plane (0 on most arms)
  double c1_m = 0.0;                    ///< base to axis 2 height
  double c2_m = 0.0;                    ///< axis 2 to axis 3 (upper arm)
  double c3_m = 0.0;                    ///< axis 3 to wrist centre (forearm)
  double c4_m = 0.0;                    ///< wrist centre to flange
  std::array<double, 6> offsets_rad{};  ///< subtracted after the sign correction
  std::array<double, 6> sign_corrections{1, 1, 1, 1, 1, 1};  ///< each +1 or -1

  /// Throws OptionError naming `field_prefix` + ".a1" etc. when a length is not
  /// finite, c2/c3 are not positive, or a sign is not +-1.
  void validate(const std::string& field_prefix) const;
};

/// Forward kinematics: the flange pose in the base frame for joints `q`
/// (robot model convention, radians). Never throws.
Pose opw_forward(const OpwParameters& p, const Joints& q);

/// The eight closed-form branches of the inverse kinematics of
/// `T_base_flange`, robot model convention, each joint wrapped to (-pi, pi].
/// Branch b: bit 2 = the second shoulder solution (axis 1 turned by pi),
/// bit 1 = the second elbow solution, bit 0 = the second wrist solution
/// (theta4 + pi, -theta5, theta6 - pi). A branch the arm cannot reach (wrist
/// centre out of reach) has NaN joints. No joint limits are applied. Never
/// throws, never allocates.
void opw_inverse(const OpwParameters& p, const Pose& T_base_flange,
                 std::array<Joints, 8>& branches);

}  // namespace nde5d::kin
