#include "nde5d/post/from_path.hpp"

#include <cmath>
#include <numbers>

#include "nde5d/core/error.hpp"
#include "nde5d/kin/controller.hpp"

namespace nde5d::post {

Program program_from_solution(const Toolpath& path, const kin::PathSolution& solution,
                              const kin::RobotModel& robot) {
  if (solution.waypoints.size() != path.waypoints.size())
    throw InputError("post: the joint solution has " + std::to_string(solution.waypoints.size()) +
                     " waypoints, the toolpath " + std::to_string(path.waypoints.size()));
  if (!solution.unreachable.empty()) {
    const int i = solution.unreachable.front();
    const kin::WaypointJoints& w = solution.waypoints[static_cast<std::size_t>(i)];
    std::string why(kin::to_string(w.failure));
    if (w.failure == kin::ReachFailure::joint_limit && w.limit_joint >= 0)
      why += " (joint " + std::to_string(w.limit_joint + 1) + ")";
    throw InputError("post: waypoint " + std::to_string(i) + " (" +
                     std::string(to_string(path.waypoints[static_cast<std::size_t>(i)].kind)) +
                     ") is unreachable for " + robot.name + ": " + why + "; " +
                     std::to_string(solution.unreachable.size()) + " waypoints are unreachable");
  }
  Program program;
  program.targets.reserve(path.waypoints.size());
  for (std::size_t i = 0; i < path.waypoints.size(); ++i) {
    const Waypoint& w = path.waypoints[i];
    const kin::WaypointJoints& s = solution.waypoints[i];
    Target t;
    t.T_user_tool = kin::rotate_about_tool_z(w.T_world_tool, s.tool_z_rad);
    t.kind = w.kind;
    t.segment = w.segment;
    t.row = w.row;
    t.joints_rad = kin::to_controller(robot, s.q);
    t.config = s.configuration;
    // Turn numbers as the controller counts them: of its own joint values.
    for (std::size_t j = 0; j < 6; ++j)
      t.config.turns[j] = static_cast<int>(
          std::ceil(((*t.joints_rad)[j] - std::numbers::pi) / (2.0 * std::numbers::pi)));
    program.targets.push_back(t);
  }
  return program;
}

void set_cell_frames(PostOptions& options, const kin::RobotModel& robot,
                     const kin::CellFrames& cell) {
  options.T_base_user = kin::controller_user_frame(robot, cell);
  options.T_flange_tool = cell.T_flange_tool;
}

}  // namespace nde5d::post
