// Solving toolpaths: one configuration per segment, small joint steps between
// neighbours, tool-z turns where they help, and every failure reported.

#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <limits>
#include <numbers>
#include <random>

#include "nde5d/core/error.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/kin/timing.hpp"

namespace nde5d::kin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Tool z down (into a horizontal panel), x along +y (the row direction).
Pose downward(const Eigen::Vector3d& p) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitY();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  R.col(1) = R.col(2).cross(R.col(0));
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

// Two segments of zig-zag rows over a horizontal panel in front of the arm,
// with a transit between them.
Toolpath panel_path() {
  Toolpath path;
  for (int seg = 0; seg < 2; ++seg) {
    const double y0 = seg == 0 ? -0.35 : 0.05;
    for (int row = 0; row < 12; ++row) {
      for (int col = 0; col < 30; ++col) {
        const int c = row % 2 == 0 ? col : 29 - col;
        Waypoint w;
        w.T_world_tool = downward({0.55 + 0.02 * row, y0 + 0.01 * c, 0.25});
        w.segment = seg;
        w.row = row;
        w.col = c;
        path.waypoints.push_back(w);
      }
    }
    if (seg == 0) {
      Waypoint t;
      t.kind = WaypointKind::transit;
      t.T_world_tool = downward({0.6, 0.0, 0.45});
      t.segment = 0;
      path.waypoints.push_back(t);
    }
  }
  return path;
}

CellFrames probe_cell() {
  CellFrames cell;
  cell.T_flange_tool = Pose(Eigen::Translation3d(0.0, 0.0, 0.15));
  return cell;
}

TEST(SolvePath, OneConfigurationPerSegmentAndSmallSteps) {
  const RobotModel robot = robot_preset("arcmate100ib");
  const Toolpath path = panel_path();
  const PathSolution s = solve_path(robot, probe_cell(), path, PathSolveOptions{});
  ASSERT_EQ(s.waypoints.size(), path.waypoints.size());
  EXPECT_TRUE(s.unreachable.empty());
  EXPECT_EQ(s.runs.size(), 2u);
  for (const SegmentRun& run : s.runs) {
    ASSERT_GE(run.configuration_index, 0);
    for (int i = run.first; i <= run.last; ++i)
      EXPECT_EQ(configuration_index(s.waypoints[i].configuration), run.configuration_index) << i;
  }
  for (std::size_t i = 0; i < path.waypoints.size(); ++i) {
    const WaypointJoints& w = s.waypoints[i];
    ASSERT_TRUE(w.is_reachable);
    const Pose T = world_tool_pose(robot, probe_cell(), w.q);
    EXPECT_LT((T.translation() - path.waypoints[i].position()).norm(), 1e-9);
    // The tool axis is kept exactly, whatever turn about it was taken.
    EXPECT_LT((T.linear().col(2) - path.waypoints[i].T_world_tool.linear().col(2)).norm(), 1e-9);
    if (i > 0 && path.waypoints[i].row == path.waypoints[i - 1].row &&
        path.waypoints[i].kind == WaypointKind::surface &&
        path.waypoints[i - 1].kind == WaypointKind::surface) {
      for (int j = 0; j < 6; ++j)
        EXPECT_LT(std::abs(w.q[j] - s.waypoints[i - 1].q[j]), 0.2)
            << "waypoint " << i << " joint " << j;
    }
  }
}

TEST(SolvePath, JointSixNeverSpinsAFullTurnBetweenNeighbours) {
  // A row that turns the tool about its axis by 3 degrees a step, through
  // +-180: joint 6 must continue (+-2 pi equivalents), not jump back.
  const RobotModel robot = robot_preset("arcmate100ib");
  Toolpath path;
  for (int k = 0; k < 100; ++k) {
    Waypoint w;
    w.T_world_tool = downward({0.7, 0.0, 0.25}) *
                     Eigen::AngleAxisd(k * 3.0 * kPi / 180.0, Eigen::Vector3d::UnitZ());
    w.col = k;
    path.waypoints.push_back(w);
  }
  PathSolveOptions o;
  o.is_tool_z_free = false;  // the turn is the point of the test
  const PathSolution s = solve_path(robot, probe_cell(), path, o);
  ASSERT_TRUE(s.unreachable.empty());
  for (int k = 1; k < 100; ++k)
    EXPECT_LT(std::abs(s.waypoints[k].q[5] - s.waypoints[k - 1].q[5]), 0.1) << k;
  EXPECT_GT(std::abs(s.waypoints[99].q[5] - s.waypoints[0].q[5]), 4.0);  // 297 degrees of travel
}

TEST(SolvePath, PlantedNearSingularWaypointIsTurnedAwayWithATiltedProbe) {
  const RobotModel robot = robot_preset("arcmate100ib");
  CellFrames cell;
  // A probe holder tilted 30 degrees: turning about the probe axis moves the
  // flange axis, so it changes theta5.
  cell.T_flange_tool = Pose(Eigen::Translation3d(0.0, 0.05, 0.12)) *
                       Eigen::AngleAxisd(30.0 * kPi / 180.0, Eigen::Vector3d::UnitX());
  const Joints singular{0.2, 0.3, -0.2, 0.4, 0.02, 0.1};  // theta5 = 1.1 degrees
  Toolpath path;
  Waypoint w;
  w.T_world_tool = world_tool_pose(robot, cell, singular);
  path.waypoints.push_back(w);
  PathSolveOptions o;
  const PathSolution s = solve_path(robot, cell, path, o);
  ASSERT_TRUE(s.waypoints[0].is_reachable);
  EXPECT_NE(s.waypoints[0].tool_z_rad, 0.0);
  EXPECT_GE(s.waypoints[0].wrist_angle_rad, o.wrist_margin_rad);
  EXPECT_TRUE(s.near_singular.empty());
  EXPECT_EQ(s.tool_z_turned, 1);
  const Pose T = world_tool_pose(robot, cell, s.waypoints[0].q);
  EXPECT_LT((T.translation() - w.position()).norm(), 1e-9);
  EXPECT_LT((T.linear().col(2) - w.T_world_tool.linear().col(2)).norm(), 1e-9);

  // With the probe on the flange axis no turn helps: it is reported.
  CellFrames straight;
  straight.T_flange_tool = Pose(Eigen::Translation3d(0.0, 0.0, 0.12));
  path.waypoints[0].T_world_tool = world_tool_pose(robot, straight, singular);
  const PathSolution r = solve_path(robot, straight, path, o);
  ASSERT_TRUE(r.waypoints[0].is_reachable);
  EXPECT_TRUE(r.waypoints[0].is_near_singular);
  ASSERT_EQ(r.near_singular.size(), 1u);
}

TEST(SolvePath, UnreachableSurfaceWaypointsAreListedNotDropped) {
  const RobotModel robot = robot_preset("arcmate100ib");
  Toolpath path = panel_path();
  path.waypoints[5].T_world_tool.translation() = Eigen::Vector3d(3.0, 0.0, 0.25);  // out of reach
  const PathSolution s = solve_path(robot, probe_cell(), path, PathSolveOptions{});
  ASSERT_EQ(s.unreachable.size(), 1u);
  EXPECT_EQ(s.unreachable[0], 5);
  EXPECT_EQ(s.unreachable_surface, 1);
  EXPECT_FALSE(s.waypoints[5].is_reachable);
  EXPECT_EQ(s.waypoints[5].failure, ReachFailure::workspace);
  EXPECT_TRUE(s.waypoints[4].is_reachable && s.waypoints[6].is_reachable);
}

TEST(SolvePath, JointLimitFailureNamesTheJoint) {
  RobotModel robot = robot_preset("arcmate100ib");
  robot.lower_rad[0] = -0.1;  // J1 cannot turn to the left side
  robot.upper_rad[0] = 0.1;
  Toolpath path;
  Waypoint w;
  w.T_world_tool = downward({0.0, 0.7, 0.25});  // 90 degrees to the left
  path.waypoints.push_back(w);
  PathSolveOptions o;
  o.is_tool_z_free = false;
  const PathSolution s = solve_path(robot, probe_cell(), path, o);
  ASSERT_FALSE(s.waypoints[0].is_reachable);
  EXPECT_EQ(s.waypoints[0].failure, ReachFailure::joint_limit);
  EXPECT_EQ(s.waypoints[0].limit_joint, 0);
}

TEST(SolvePath, AcrossACurvedPartTheConfigurationHolds) {
  // Rows around a horizontal cylinder (radius 0.2 m, axis along y) in front
  // of the arm: the probe axis sweeps 120 degrees across the rows.
  const RobotModel robot = robot_preset("arcmate100ib");
  const Eigen::Vector3d centre(0.75, 0.0, 0.1);
  Toolpath path;
  for (int row = 0; row < 25; ++row) {
    const double a = (-60.0 + 5.0 * row) * kPi / 180.0;  // from the vertical, about y
    const Eigen::Vector3d normal(std::sin(a), 0.0, std::cos(a));
    for (int col = 0; col < 40; ++col) {
      const int c = row % 2 ? 39 - col : col;
      Eigen::Matrix3d R;
      R.col(2) = -normal;
      R.col(0) = Eigen::Vector3d::UnitY();
      R.col(1) = R.col(2).cross(R.col(0));
      Waypoint w;
      w.T_world_tool.linear() = R;
      w.T_world_tool.translation() =
          centre + (0.2 + 0.01) * normal + Eigen::Vector3d(0, -0.2 + 0.01 * c, 0);
      w.row = row;
      w.col = c;
      path.waypoints.push_back(w);
    }
  }
  const PathSolution s = solve_path(robot, probe_cell(), path, PathSolveOptions{});
  ASSERT_TRUE(s.unreachable.empty());
  ASSERT_EQ(s.runs.size(), 1u);
  // The middle rows pass the wrist singularity (probe axis along the forearm),
  // where no turn about a probe on the flange axis helps: J4 swings there.
  // Every large joint step must be reported (near-singular or a wrap), and the
  // rows away from it must be smooth.
  auto is_reported = [&](int i) {
    const auto has = [](const std::vector<int>& v, int k) {
      return std::find(v.begin(), v.end(), k) != v.end();
    };
    return has(s.near_singular, i) || has(s.near_singular, i - 1) || has(s.wraps, i);
  };
  int smooth_rows_checked = 0;
  for (std::size_t i = 0; i < path.waypoints.size(); ++i) {
    EXPECT_EQ(configuration_index(s.waypoints[i].configuration), s.runs[0].configuration_index);
    if (i == 0) continue;
    double step = 0.0;
    for (int j = 0; j < 6; ++j)
      step = std::max(step, std::abs(s.waypoints[i].q[j] - s.waypoints[i - 1].q[j]));
    // One row change is 5 degrees of probe tilt, one column 10 mm.
    if (step > 0.35) {
      EXPECT_TRUE(is_reported(static_cast<int>(i))) << i << " step " << step;
    }
    if (path.waypoints[i].row < 4) {
      EXPECT_LT(step, 0.35) << i;
      ++smooth_rows_checked;
    }
  }
  EXPECT_GT(smooth_rows_checked, 150);
  EXPECT_FALSE(s.near_singular.empty());  // the planted singular band is found
  // Parallel solving is deterministic.
  const PathSolution again = solve_path(robot, probe_cell(), path, PathSolveOptions{});
  for (std::size_t i = 0; i < path.waypoints.size(); ++i)
    EXPECT_EQ(again.waypoints[i].q, s.waypoints[i].q);
}

// A waypoint of `kind` at p, tool z straight down.
Waypoint free_waypoint(WaypointKind kind, const Eigen::Vector3d& p) {
  Waypoint w;
  w.kind = kind;
  w.T_world_tool = downward(p);
  return w;
}

// The synchronised joint-move time from a to b: the slowest joint at full speed.
double move_s(const RobotModel& robot, const Joints& a, const Joints& b) {
  double t = 0.0;
  for (int j = 0; j < 6; ++j) t = std::max(t, std::abs(a[j] - b[j]) / robot.max_velocity_radps[j]);
  return t;
}

double path_time_s(const RobotModel& robot, const std::vector<Joints>& q) {
  double t = 0.0;
  for (std::size_t i = 1; i < q.size(); ++i) t += move_s(robot, q[i - 1], q[i]);
  return t;
}

std::vector<Joints> joints_of(const PathSolution& s) {
  std::vector<Joints> q;
  for (const WaypointJoints& w : s.waypoints) q.push_back(w.q);
  return q;
}

TEST(SolvePath, AHomeAndATransitKeepOneSideOfTheArm) {
  // The issue: solved one by one, the home went back-up-noflip (J1 147 deg)
  // and the transit front-up-flip, and the joint move between them lifted the
  // TCP over the arm's head, 1.9 m above the base.
  const RobotModel robot = robot_preset("arcmate100ib");
  Toolpath path;
  path.waypoints = {free_waypoint(WaypointKind::home, {0.7, -0.45, 0.35}),
                    free_waypoint(WaypointKind::transit, {0.7, 0.45, 0.35})};
  const PathSolution s = solve_path(robot, CellFrames{}, path, PathSolveOptions{});
  ASSERT_TRUE(s.unreachable.empty());
  const Joints& a = s.waypoints[0].q;
  const Joints& b = s.waypoints[1].q;
  EXPECT_EQ(s.waypoints[0].configuration.is_front, s.waypoints[1].configuration.is_front);
  EXPECT_LT(std::abs(b[0] - a[0]), kPi / 2.0);
  double peak = -kInf;
  for (int k = 0; k <= 200; ++k) {
    Joints q;
    for (int j = 0; j < 6; ++j) q[j] = a[j] + (b[j] - a[j]) * k / 200.0;
    peak = std::max(peak, forward(robot, q).translation().z());
  }
  EXPECT_LT(peak, 1.0);
  // The report: per joint travel and the joint move's time.
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(s.joint_travel_rad[j], std::abs(b[j] - a[j]), 1e-12);
  EXPECT_NEAR(s.joint_move_time_s, move_s(robot, a, b), 1e-12);
}

TEST(SolvePath, FreeWaypointsTakeTheLeastJointTimeOverAllSolutions) {
  // Pairs and triples of transit/home waypoints around the arm: the choice is
  // the brute-force optimum over every combination of IK solutions, never
  // slower than solving one waypoint after another (the former greedy: the
  // solution with the largest margins first, then each nearest its
  // predecessor).
  const RobotModel robot = robot_preset("arcmate100ib");
  const PathSolveOptions o;
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> angle(-160.0 * kPi / 180.0, 160.0 * kPi / 180.0);
  std::uniform_real_distribution<double> radius(0.45, 0.95), height(0.0, 0.6), unit(0.0, 1.0);
  int faster_than_greedy = 0;
  for (int c = 0; c < 20; ++c) {
    Toolpath path;
    std::vector<IkSolutions> all(2 + c % 2);
    for (IkSolutions& sols : all) {
      Waypoint w;
      do {
        const double a = angle(rng), r = radius(rng);
        w = free_waypoint(unit(rng) < 0.5 ? WaypointKind::transit : WaypointKind::home,
                          {r * std::cos(a), r * std::sin(a), height(rng)});
        w.T_world_tool.rotate(Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()));
        inverse(robot, base_flange_target(CellFrames{}, w.T_world_tool), sols);
      } while (sols.count == 0);
      path.waypoints.push_back(w);
    }
    const PathSolution s = solve_path(robot, CellFrames{}, path, o);
    ASSERT_TRUE(s.unreachable.empty()) << c;
    const double chosen = path_time_s(robot, joints_of(s));
    EXPECT_NEAR(s.joint_move_time_s, chosen, 1e-12) << c;

    double best = kInf;
    std::vector<int> pick(all.size(), 0);
    while (true) {
      std::vector<Joints> q;
      for (std::size_t i = 0; i < all.size(); ++i) q.push_back(all[i].q[pick[i]]);
      best = std::min(best, path_time_s(robot, q));
      std::size_t i = 0;
      while (i < all.size() && ++pick[i] == all[i].count) pick[i++] = 0;
      if (i == all.size()) break;
    }
    EXPECT_NEAR(chosen, best, 1e-8) << c;

    auto margin = [&](const Joints& q) {
      return std::min(wrist_angle_rad(robot, q) / o.wrist_margin_rad,
                      limit_margin(robot, q).margin_rad / o.joint_margin_rad);
    };
    std::vector<Joints> greedy;
    for (const IkSolutions& sols : all) {
      int k = 0;
      for (int m = 1; m < sols.count; ++m)
        if (greedy.empty()
                ? margin(sols.q[m]) > margin(sols.q[k])
                : move_s(robot, greedy.back(), sols.q[m]) < move_s(robot, greedy.back(), sols.q[k]))
          k = m;
      greedy.push_back(sols.q[k]);
    }
    const double greedy_s = path_time_s(robot, greedy);
    EXPECT_LE(chosen, greedy_s + 1e-8) << c;
    faster_than_greedy += chosen < greedy_s - 1e-6;
  }
  EXPECT_GT(faster_than_greedy, 0);
}

TEST(SolvePath, ARunKeepsTheBranchThatReachesMostEvenWhenAnotherTravelsLess) {
  // A row between a home and a transit. With J5 stopped at +60 deg, the
  // no-flip branch misses the row's middle waypoint (J5 80 deg there) and
  // would skip its wrist excursion; the flipped one (J5 -80 deg) reaches it.
  RobotModel robot = robot_preset("arcmate100ib");
  robot.upper_rad[4] = 60.0 * kPi / 180.0;
  const CellFrames cell;
  auto at = [&](double j1, double j5) {
    return world_tool_pose(robot, cell, Joints{j1, 0.3, -0.3, 0.2, j5, 0.1});
  };
  Toolpath path;
  std::vector<Joints> noflip;  // the no-flip branch's joints, the middle skipped
  Waypoint home;
  home.kind = WaypointKind::home;
  home.T_world_tool = at(-0.6, 0.5);
  path.waypoints.push_back(home);
  noflip.push_back({-0.6, 0.3, -0.3, 0.2, 0.5, 0.1});
  for (int k = 0; k <= 10; ++k) {
    const double j1 = -0.3 + 0.06 * k, j5 = k == 5 ? 80.0 * kPi / 180.0 : 0.5;
    Waypoint w;
    w.T_world_tool = at(j1, j5);
    w.col = k;
    path.waypoints.push_back(w);
    if (k != 5) noflip.push_back({j1, 0.3, -0.3, 0.2, j5, 0.1});
  }
  Waypoint transit = home;
  transit.kind = WaypointKind::transit;
  transit.T_world_tool = at(0.6, 0.5);
  path.waypoints.push_back(transit);
  noflip.push_back({0.6, 0.3, -0.3, 0.2, 0.5, 0.1});

  const PathSolution s = solve_path(robot, cell, path, PathSolveOptions{});
  EXPECT_TRUE(s.unreachable.empty());
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_NE(s.runs[0].configuration_index, configuration_index(configuration_of(robot, noflip[1])));
  EXPECT_LT(path_time_s(robot, noflip), path_time_s(robot, joints_of(s)));
}

TEST(SolvePath, AJointMoveTheCallerRejectsIsAvoidedWhenItCanBe) {
  // 100 deg apart about axis 1: on one side J1 turns 100 deg (the fastest
  // move); from the front to the back it turns 80 deg, with the arm folding
  // over.
  const RobotModel robot = robot_preset("arcmate100ib");
  const double a = 50.0 * kPi / 180.0;
  Toolpath path;
  path.waypoints = {
      free_waypoint(WaypointKind::home, {0.83 * std::cos(a), -0.83 * std::sin(a), 0.35}),
      free_waypoint(WaypointKind::transit, {0.83 * std::cos(a), 0.83 * std::sin(a), 0.35})};
  const PathSolution unchecked = solve_path(robot, CellFrames{}, path, PathSolveOptions{});
  ASSERT_TRUE(unchecked.unreachable.empty());
  EXPECT_GT(std::abs(unchecked.waypoints[1].q[0] - unchecked.waypoints[0].q[0]), kPi / 2.0);

  PathSolveOptions o;
  const double widest = kPi / 2.0;
  int asked = 0;
  o.is_joint_move_clear = [&](const Joints& from, const Joints& to) {
    ++asked;
    return std::abs(to[0] - from[0]) <= widest;
  };
  const PathSolution s = solve_path(robot, CellFrames{}, path, o);
  ASSERT_TRUE(s.unreachable.empty());
  EXPECT_GT(asked, 0);
  EXPECT_LE(std::abs(s.waypoints[1].q[0] - s.waypoints[0].q[0]), widest);
  EXPECT_GT(s.joint_move_time_s, unchecked.joint_move_time_s);  // it costs time

  // Nothing clear: the waypoints stay solved, as without the check.
  o.is_joint_move_clear = [](const Joints&, const Joints&) { return false; };
  const PathSolution blocked = solve_path(robot, CellFrames{}, path, o);
  ASSERT_TRUE(blocked.unreachable.empty());
  for (int i = 0; i < 2; ++i) EXPECT_EQ(blocked.waypoints[i].q, unchecked.waypoints[i].q);
}

TEST(SolvePath, ANonFinitePoseIsUnreachableNotACrash) {
  const RobotModel robot = robot_preset("arcmate100ib");
  Toolpath path = panel_path();
  path.waypoints[10].T_world_tool.translation().x() = std::nan("");
  const PathSolution s = solve_path(robot, probe_cell(), path, PathSolveOptions{});
  ASSERT_EQ(s.unreachable.size(), 1u);
  EXPECT_EQ(s.unreachable[0], 10);
  EXPECT_EQ(s.waypoints[10].failure, ReachFailure::workspace);
}

TEST(SolvePath, BadOptionsNameTheYamlField) {
  const RobotModel robot = robot_preset("arcmate100ib");
  PathSolveOptions o;
  o.tool_z_step_rad = 0.0;
  try {
    solve_path(robot, probe_cell(), Toolpath{}, o);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.tool_z.step"), std::string::npos);
  }
  o = PathSolveOptions{};
  o.wrist_margin_rad = -1.0;
  EXPECT_THROW(solve_path(robot, probe_cell(), Toolpath{}, o), OptionError);
  CellFrames cell = probe_cell();
  cell.T_flange_tool.linear()(0, 0) = 2.0;
  try {
    solve_path(robot, cell, Toolpath{}, PathSolveOptions{});
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.tool.rpy"), std::string::npos);
  }
}

TEST(Frames, UserFrameMakesWaypointsControllerTargets) {
  const RobotModel robot = robot_preset("arcmate100ib");
  CellFrames cell;
  cell.T_world_base = Pose(Eigen::Translation3d(-0.6, 0.2, -0.4)) *
                      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  cell.T_flange_tool = Pose(Eigen::Translation3d(0.01, 0.0, 0.15));
  const Joints q{0.3, 0.4, -0.2, 0.5, -0.9, 1.2};
  const Pose T_world_tool = world_tool_pose(robot, cell, q);
  // In the controller's world frame (450 mm above base_link on a Fanuc), the
  // tool pose is the user frame applied to the waypoint.
  const Pose T_controller_tool =
      robot.T_base_controller.inverse() * forward(robot, q) * cell.T_flange_tool;
  const Pose via_user = controller_user_frame(robot, cell) * T_world_tool;
  EXPECT_LT((via_user.matrix() - T_controller_tool.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(robot.T_base_controller.translation().z(), 0.45, 1e-15);
  // And the flange target inverts the cell frames.
  EXPECT_LT((base_flange_target(cell, T_world_tool).matrix() - forward(robot, q).matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(Timing, TrapezoidMatchesTheClosedForm) {
  // v^2/a = 1: at d = 1 the profile is just triangular; above, a cruise phase.
  EXPECT_NEAR(trapezoid_time_s(1.0, 2.0, 4.0), 1.0, 1e-15);
  EXPECT_NEAR(trapezoid_time_s(3.0, 2.0, 4.0), 3.0 / 2.0 + 2.0 / 4.0, 1e-15);
  EXPECT_NEAR(trapezoid_time_s(0.25, 2.0, 4.0), 2.0 * std::sqrt(0.25 / 4.0), 1e-15);
  EXPECT_NEAR(trapezoid_time_s(1.0 - 1e-12, 2.0, 4.0), 1.0, 1e-9);  // continuous at the switch
  EXPECT_EQ(trapezoid_time_s(0.0, 2.0, 4.0), 0.0);
}

TEST(Timing, AMoveIsTimedByItsSlowestJoint) {
  const RobotModel robot = robot_preset("arcmate100ib");
  const Joints a{};
  Joints b{0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
  b[0] = 2.0;  // J1 is slow and moves far
  const double t = joint_move_time_s(robot, a, b);
  EXPECT_NEAR(t,
              trapezoid_time_s(2.0, robot.max_velocity_radps[0], robot.max_acceleration_radps2[0]),
              1e-15);
  Joints c = b;
  c[5] = 8.0;  // now J6 is slower than J1
  EXPECT_NEAR(joint_move_time_s(robot, a, c),
              trapezoid_time_s(8.0, robot.max_velocity_radps[5], robot.max_acceleration_radps2[5]),
              1e-15);
  EXPECT_NEAR(joint_move_time_s(robot, a, b, 0.5),
              trapezoid_time_s(2.0, 0.5 * robot.max_velocity_radps[0],
                               0.5 * robot.max_acceleration_radps2[0]),
              1e-15);
}

TEST(Timing, ScanRowsAtScanSpeedAndSegmentsAddUp) {
  const RobotModel robot = robot_preset("arcmate100ib");
  const Toolpath path = panel_path();
  const PathSolution s = solve_path(robot, probe_cell(), path, PathSolveOptions{});
  TimingOptions o;
  o.scan_speed_mps = 0.05;
  const ScanTime t = estimate_time(robot, path, s, o);
  // Each segment: 12 rows of 29 steps of 10 mm at 50 mm/s, unless a joint is slower.
  EXPECT_GE(t.scan_s, 2 * 12 * 29 * 0.01 / 0.05 - 1e-9);
  EXPECT_LT(t.scan_s, 2 * 12 * 29 * 0.01 / 0.05 * 1.01);
  EXPECT_GT(t.move_s, 0.0);
  double sum = 0.0;
  for (const SegmentTime& g : t.segments) sum += g.scan_s + g.move_s;
  EXPECT_NEAR(sum, t.total_s(), 1e-9);
  EXPECT_EQ(t.moves_estimated, 0);

  // The time weight agrees with the estimate on consecutive waypoints.
  const auto w = time_weight(robot, probe_cell(), path, PathSolveOptions{}, o);
  double along = 0.0;
  for (int i = 0; i + 1 < static_cast<int>(path.waypoints.size()); ++i) along += w(i, i + 1);
  EXPECT_NEAR(along, t.total_s(), 1e-9);
  // A jump across the panel costs a joint move, more than one scan step.
  EXPECT_GT(w(0, 700), w(0, 1));
  // Move by move (the simulator's timeline), the same total.
  const std::vector<double> moves = move_times_s(robot, path, s, o);
  ASSERT_EQ(moves.size(), path.waypoints.size());
  EXPECT_EQ(moves[0], 0.0);
  double total = 0.0;
  for (size_t i = 1; i < moves.size(); ++i) {
    EXPECT_NEAR(moves[i], w(static_cast<int>(i) - 1, static_cast<int>(i)), 1e-12) << i;
    total += moves[i];
  }
  EXPECT_NEAR(total, t.total_s(), 1e-9);
  // An unreachable end is NaN there, not a guess.
  PathSolution cut = s;
  cut.waypoints[5].is_reachable = false;
  const std::vector<double> holed = move_times_s(robot, path, cut, o);
  EXPECT_TRUE(std::isnan(holed[5]) && std::isnan(holed[6]));
  EXPECT_EQ(holed[4], moves[4]);

  o.scan_speed_mps = 0.0;
  EXPECT_THROW(estimate_time(robot, path, s, o), OptionError);
  Toolpath shorter = path;
  shorter.waypoints.pop_back();
  EXPECT_THROW(estimate_time(robot, shorter, s, TimingOptions{}), InputError);
}

}  // namespace
}  // namespace nde5d::kin
