// Controller joint conventions. Fanuc's J2/J3 coupling follows the
// ROS-Industrial fanuc_driver: its state relay maps controller -> URDF with
// J3_urdf = J3_ctrl + J23_factor * J2_ctrl (fanuc::utils::linkage_transform)
// and commands with the factor negated, so J3_ctrl = J3_urdf - J2_urdf for
// J23_factor = 1. Physically: the URDF J3 is the forearm's angle to the upper
// arm; the pendant's is its angle to the horizontal.

#include "nde5d/kin/controller.hpp"

namespace nde5d::kin {

Joints to_controller(const RobotModel& robot, const Joints& q) {
  const ControllerConvention& c = robot.controller;
  Joints coupled = q;
  coupled[2] = q[2] - c.j23_factor * q[1];
  Joints out{};
  for (int i = 0; i < 6; ++i) out[i] = c.signs[i] * coupled[i] + c.offsets_rad[i];
  return out;
}

Joints from_controller(const RobotModel& robot, const Joints& q_controller) {
  const ControllerConvention& c = robot.controller;
  Joints coupled{};
  for (int i = 0; i < 6; ++i) coupled[i] = (q_controller[i] - c.offsets_rad[i]) * c.signs[i];
  Joints q = coupled;
  q[2] = coupled[2] + c.j23_factor * coupled[1];
  return q;
}

}  // namespace nde5d::kin
