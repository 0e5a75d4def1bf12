#pragma once
// A transit in joint space where no straight joint move is clear: OMPL's
// RRT-Connect over the arm's joint limits, against the same collision world
// the certificate checks (arm_check.hpp: the links and the probe against the
// part and the obstacles, the links against each other), then shortcut.
// Seeded and bounded by iterations, so the same cell gives the same path.

#include <optional>
#include <vector>

#include "nde5d/kin/robot.hpp"
#include "nde5d/motion/arm.hpp"
#include "nde5d/motion/cell.hpp"

namespace nde5d::motion {

struct JointTransitOptions {
  unsigned seed = 1;
  int max_iterations = 20000;  ///< of RRT-Connect; then no path is reported
};

/// Via-points (a and b excluded) of a joint path from `a` to `b` whose every
/// joint-linear leg is clear (is_joint_move_clear at `spacing_m`), or
/// nullopt when none is found. An empty list: the straight move is clear.
std::optional<std::vector<kin::Joints>> plan_joint_transit(
    const ArmModel& arm, const kin::RobotModel& robot, const Cell& cell,
    const SafetyOptions& safety, const kin::Joints& a, const kin::Joints& b, double spacing_m,
    const JointTransitOptions& options = {});

}  // namespace nde5d::motion
