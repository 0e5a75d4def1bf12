#pragma once
// What `nde5d solve` and `nde5d run` write about a robot's joint solution.

#include <string>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/robot.hpp"
#include "nde5d/kin/timing.hpp"

namespace nde5d::pipeline {

/// joints.csv: per waypoint its kind, segment, row, whether it is reachable,
/// the joints in degrees (model and controller convention), configuration,
/// turns, tool-z turn, wrist angle and joint-limit margin, or why it failed.
std::string joints_csv(const Toolpath& path, const kin::RobotModel& robot,
                       const kin::PathSolution& solution);

/// A joints.csv read back for `path`: each waypoint's joints (model
/// convention, from degrees) where it is reachable. Throws InputError
/// naming `source` and the line for a bad header, row or value, or a row
/// count other than the path's.
kin::PathSolution read_joints_csv(const std::string& text, const std::string& source,
                                  const Toolpath& path);

}  // namespace nde5d::pipeline
