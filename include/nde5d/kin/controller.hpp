#pragma once
// Joint angles as a robot's controller (teach pendant, program file) shows
// them, from the model's (URDF) convention and back. See
// ControllerConvention in robot.hpp for the formula; docs/robots.md for each
// preset.

#include "nde5d/kin/joints.hpp"
#include "nde5d/kin/robot.hpp"

namespace nde5d::kin {

/// Model joints (radians) -> controller joints (radians). For the Fanuc
/// presets (j23_factor 1): J3_controller = J3_urdf - J2_urdf, the others
/// unchanged. Never throws.
Joints to_controller(const RobotModel& robot, const Joints& q);

/// The inverse of to_controller: from_controller(r, to_controller(r, q)) == q.
Joints from_controller(const RobotModel& robot, const Joints& q_controller);

}  // namespace nde5d::kin
