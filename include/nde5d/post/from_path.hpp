#pragma once
// From a toolpath solved by kin to a post::Program: the glue the pipeline and
// the CLI share, so both write the same program for the same inputs.

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/robot.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// One target per waypoint of `path` (T_world_tool, metres) solved as
/// `solution` (kin::solve_path on the same path): the pose turned about the
/// tool z by the solution's tool_z_rad, the joints converted to the
/// controller's convention (kin::to_controller), the solution's
/// front/up/flip and the turn numbers of the controller joints. Poses stay in
/// the world (part) frame: with options from set_cell_frames() that frame is
/// the program's user frame.
/// Throws InputError when the sizes differ, or naming the first unreachable
/// waypoint (index, kind, why) and how many are unreachable.
Program program_from_solution(const Toolpath& path, const kin::PathSolution& solution,
                              const kin::RobotModel& robot);

/// Sets options.T_base_user to the part frame as the controller stores a
/// user frame (kin::controller_user_frame) and options.T_flange_tool to the
/// cell's tool. Never throws.
void set_cell_frames(PostOptions& options, const kin::RobotModel& robot,
                     const kin::CellFrames& cell);

}  // namespace nde5d::post
