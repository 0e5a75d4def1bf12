#include "nde5d/post/from_path.hpp"

#include <gtest/gtest.h>

#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/kin/controller.hpp"
#include "nde5d/kin/presets.hpp"
#include "post/sample_program.hpp"

namespace nde5d::post {
namespace {

// A row of a scan 0.5 m in front of the arm, probe pointing down, with its
// approach and retract, in a part frame 0.2 m to the side of the robot.
Toolpath scan_row() {
  Toolpath path;
  const Eigen::Matrix3d down = testing::rot(3.14159265358979, Eigen::Vector3d::UnitX());
  const auto add = [&](WaypointKind kind, double x, double z) {
    Waypoint w;
    w.kind = kind;
    w.row = 0;
    w.T_world_tool = testing::pose_mm(x, 0, z, down);
    path.waypoints.push_back(w);
  };
  add(WaypointKind::approach, 300, 150);
  for (int i = 0; i < 4; ++i) add(WaypointKind::surface, 300 + 20 * i, 100);
  add(WaypointKind::retract, 360, 150);
  return path;
}

kin::CellFrames cell() {
  kin::CellFrames c;
  c.T_world_base = testing::pose_mm(-200, -100, 0, Eigen::Matrix3d::Identity());
  c.T_flange_tool = testing::pose_mm(0, 0, 120, Eigen::Matrix3d::Identity());
  return c;
}

TEST(PostFromPath, TargetsPutTheToolWhereTheControllerJointsDo) {
  const kin::RobotModel robot = kin::robot_preset("arcmate100ib");
  const Toolpath path = scan_row();
  const kin::PathSolution solution = kin::solve_path(robot, cell(), path, {});
  ASSERT_TRUE(solution.unreachable.empty());
  const Program program = program_from_solution(path, solution, robot);
  PostOptions options = testing::sample_options(Format::fanuc_ls);
  set_cell_frames(options, robot, cell());
  ASSERT_EQ(program.targets.size(), path.waypoints.size());
  for (const Target& t : program.targets) {
    ASSERT_TRUE(t.joints_rad.has_value());
    // The flange at the model joints carries the tool to where the program's
    // user frame and target say it is.
    const Pose T_base_tool =
        kin::forward(robot, kin::from_controller(robot, *t.joints_rad)) * options.T_flange_tool;
    const Pose expected = robot.T_base_controller * options.T_base_user * t.T_user_tool;
    EXPECT_LT((T_base_tool.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    for (std::size_t j = 0; j < 6; ++j) {
      EXPECT_GT((*t.joints_rad)[j], -3.14159265358979 + 2 * 3.14159265358979 * t.config.turns[j]);
      EXPECT_LE((*t.joints_rad)[j], 3.14159265358979 + 2 * 3.14159265358979 * t.config.turns[j]);
    }
  }
  EXPECT_EQ(program.targets[2].kind, WaypointKind::surface);
  // And the program is writable in every format.
  for (Format f : all_formats()) {
    PostOptions o = testing::sample_options(f);
    set_cell_frames(o, robot, cell());
    EXPECT_FALSE(write_program(program, o).empty());
  }
}

TEST(PostFromPath, UnreachableWaypointsAreNamed) {
  const kin::RobotModel robot = kin::robot_preset("arcmate100ib");
  Toolpath path = scan_row();
  path.waypoints[3].T_world_tool.translation().x() = 5.0;  // far out of reach
  const kin::PathSolution solution = kin::solve_path(robot, cell(), path, {});
  try {
    program_from_solution(path, solution, robot);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("post: waypoint 3 (surface) is unreachable for", 0), 0u)
        << e.what();
  }
  kin::PathSolution short_solution = kin::solve_path(robot, cell(), scan_row(), {});
  short_solution.waypoints.pop_back();
  EXPECT_THROW(program_from_solution(scan_row(), short_solution, robot), InputError);
}

}  // namespace
}  // namespace nde5d::post
