#pragma once
// Joint vectors and arm configurations of a 6-axis arm: the words `kin` and
// `post` share (a robot program stores a Cartesian target with the branch of
// the inverse kinematics it was taught in).

#include <array>

namespace nde5d::kin {

/// Joint angles, radians, joint 1 first, in the robot model's convention
/// (the URDF/OPW one; kin::to_controller gives a controller's where they differ).
using Joints = std::array<double, 6>;

/// The branch of a spherical-wrist arm's inverse kinematics, as controllers
/// name it: shoulder (wrist centre in front of / behind axis 1), elbow (up /
/// down) and wrist (flipped when joint 5 is negative), plus each joint's turn
/// number: k such that the angle lies in (-180° + 360° k, 180° + 360° k].
struct Configuration {
  bool is_front = true;        ///< wrist centre in front of axis 1 (Fanuc T, ABB cfx bit 2 clear)
  bool is_up = true;           ///< elbow up (Fanuc U)
  bool is_flip = false;        ///< joint 5 < 0 (Fanuc F)
  std::array<int, 6> turns{};  ///< turn number of each joint, joint 1 first
  friend bool operator==(const Configuration&, const Configuration&) = default;
};

}  // namespace nde5d::kin
