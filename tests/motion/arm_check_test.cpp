// The certificate of the commanded motion: joint moves in joint space,
// blend corners, the arm's links against the cell and each other. Each
// planted fault passes the straight-line probe check and must be found here.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/kin/urdf_chain.hpp"
#include "nde5d/motion/arm.hpp"
#include "nde5d/motion/arm_check.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/motion/joint_transit.hpp"

namespace nde5d::motion {
namespace {

constexpr double kPi = std::numbers::pi;
using V = Eigen::Vector3d;

// The probe pointing straight down with its TCP at p.
Pose down_at(const V& p) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(kPi, V::UnitX()).toRotationMatrix();  // tool z = -world z
  T.translation() = p;
  return T;
}

Waypoint waypoint(const Pose& T, WaypointKind kind) {
  Waypoint w;
  w.T_world_tool = T;
  w.kind = kind;
  return w;
}

struct ArmCell {
  kin::RobotModel robot = kin::robot_preset("arcmate100ib");
  kin::CellFrames frames;
  SafetyOptions safety;
  ArmCell() {
    frames.T_flange_tool.translation() = V(0, 0, 0.15);
    safety.probe = {0.01, 0.15, 0.0};
    safety.clearance_m = 0.005;
  }

  // IK nearest `seed`, front-up-noflip by default.
  [[nodiscard]] kin::Joints joints(const Pose& T_world_tool,
                                   const kin::Joints& seed = {0, 0, 0, 0, -1.0, 0}) const {
    kin::IkSolutions s;
    kin::inverse(robot, kin::base_flange_target(frames, T_world_tool), s);
    EXPECT_GT(s.count, 0);
    int best = 0;
    double d_best = 1e9;
    for (int k = 0; k < s.count; ++k) {
      double d = 0;
      for (int j = 0; j < 6; ++j) d += std::abs(s.q[k][j] - seed[j]);
      if (d < d_best) {
        d_best = d;
        best = k;
      }
    }
    return s.q[best];
  }

  [[nodiscard]] CommandedPath commanded(const Toolpath& path, const MotionTable& table,
                                        std::vector<kin::Joints> q) const {
    CommandedPath c;
    c.arm = arm_from_kinematics(robot, frames, safety.probe);
    c.robot = robot;
    for (const kin::Joints& j : q) c.q.emplace_back(j);
    c.moves = commanded_moves(path, table, false, ZoneRule::distance);
    return c;
  }
};

// The part under test: a plate far below everything the tests move.
Mesh floor_plate() { return fixtures::box(V(0.4, -0.6, -0.42), V(1.2, 0.6, -0.40)); }

bool has(const Certificate& c, ViolationKind kind) {
  for (const Violation& v : c.violations)
    if (v.kind == kind) return true;
  return false;
}

std::string listed(const Certificate& c) {
  std::string s;
  for (const Violation& v : c.violations) s += to_string(v) + "\n";
  return s;
}

// The case: a home and a transit on either side of the robot, a
// joint move between them. Its TCP swings out on an arc around axis 1.
struct Swing {
  Pose a = down_at(V(0.7, -0.45, 0.35));
  Pose b = down_at(V(0.7, 0.45, 0.35));
  Toolpath path;
  Swing() {
    path.waypoints = {waypoint(a, WaypointKind::home), waypoint(b, WaypointKind::transit)};
  }
};

TEST(CommandedMotion, AJointMoveThatSwingsIntoAViceIsFound) {
  const ArmCell s;
  const Swing swing;
  // The vice stands beyond the straight line (x = 0.7) but on the arc
  // (radius hypot(0.7, 0.45) = 0.83 m at y = 0).
  const Cell cell(floor_plate(), {{"vice", fixtures::box(V(0.77, -0.05, 0.2), V(0.9, 0.05, 0.5))}});
  const Certificate straight = check_path(swing.path, cell, s.safety);
  EXPECT_TRUE(straight.ok()) << listed(straight);  // today's check: passes
  const CommandedPath c =
      s.commanded(swing.path, kDefaultMotionTable, {s.joints(swing.a), s.joints(swing.b)});
  ASSERT_EQ(c.moves[1].move, MoveType::joint);
  const Certificate commanded = check_path(swing.path, cell, s.safety, &c);
  ASSERT_FALSE(commanded.ok());
  bool found = false;
  for (const Violation& v : commanded.violations)
    found |= v.is_move && v.waypoint == 0 && v.against == "vice" &&
             (v.kind == ViolationKind::body_collision || v.kind == ViolationKind::link_collision);
  EXPECT_TRUE(found) << listed(commanded);
  ASSERT_TRUE(commanded.arm);
  EXPECT_EQ(commanded.arm->joint_moves, 1u);
}

TEST(CommandedMotion, ACleanCellCertifiesCleanWithTheArm) {
  const ArmCell s;
  const Swing swing;
  const Cell cell(floor_plate(), {{"vice", fixtures::box(V(1.0, -0.05, 0.2), V(1.1, 0.05, 0.5))}});
  const CommandedPath c =
      s.commanded(swing.path, kDefaultMotionTable, {s.joints(swing.a), s.joints(swing.b)});
  const Certificate commanded = check_path(swing.path, cell, s.safety, &c);
  EXPECT_TRUE(commanded.ok()) << listed(commanded);
  ASSERT_TRUE(commanded.arm);
  EXPECT_EQ(commanded.arm->links.size(), 5u);
  EXPECT_GT(commanded.poses_sampled, 100u);  // the swing is sampled, not two ends
}

TEST(CommandedMotion, AnElbowThatHitsAPostIsFoundWhileTheProbeIsClear) {
  const ArmCell s;
  const Pose T = down_at(V(0.9, 0.0, 0.3));
  const kin::Joints q = s.joints(T);
  const ArmModel arm = arm_from_kinematics(s.robot, s.frames, s.safety.probe);
  // The post stands beside the elbow (axis 3), 30 mm from its axis.
  const V elbow = world_link_poses(arm, q)[2].translation();
  const Mesh post = fixtures::box(elbow + V(-0.05, 0.03, -0.6), elbow + V(0.05, 0.13, 0.3));
  Toolpath path;
  path.waypoints = {waypoint(T, WaypointKind::home),
                    waypoint(down_at(V(0.9, 0.0, 0.31)), WaypointKind::home)};
  const Cell cell(floor_plate(), {{"post", post}});
  const Certificate straight = check_path(path, cell, s.safety);
  EXPECT_TRUE(straight.ok()) << listed(straight);
  const CommandedPath c =
      s.commanded(path, kDefaultMotionTable, {q, s.joints(path.waypoints[1].T_world_tool, q)});
  const Certificate commanded = check_path(path, cell, s.safety, &c);
  bool found = false;
  for (const Violation& v : commanded.violations)
    found |= v.kind == ViolationKind::link_collision && v.against == "post" &&
             (v.link == "link_2" || v.link == "link_3");
  EXPECT_TRUE(found) << listed(commanded);
}

TEST(CommandedMotion, AWristFoldedIntoTheForearmIsASelfCollision) {
  const ArmCell s;
  // J5 at 139 degrees (the ARC Mate's limit is 140): the flange comes 67 mm
  // from the forearm's axis, inside its 62 mm capsule plus the probe's 10 mm.
  const kin::Joints folded = {0.0, 0.3, 0.0, 0.0, 2.42, 0.0};
  const kin::Joints straight_wrist = {0.0, 0.3, 0.0, 0.0, 0.6, 0.0};
  const ArmModel arm = arm_from_kinematics(s.robot, s.frames, s.safety.probe);
  for (const auto& [q, expect] : {std::pair(folded, true), std::pair(straight_wrist, false)}) {
    const Pose T = world_tool_pose(arm, q);
    Toolpath path;
    path.waypoints = {waypoint(T, WaypointKind::home)};
    const Cell cell(floor_plate(), {});
    const CommandedPath c = s.commanded(path, kDefaultMotionTable, {q});
    const Certificate cert = check_path(path, cell, s.safety, &c);
    EXPECT_EQ(has(cert, ViolationKind::self_collision), expect) << listed(cert);
  }
}

TEST(CommandedMotion, AnAllowedPairIsNotChecked) {
  const ArmCell s;
  const kin::Joints folded = {0.0, 0.3, 0.0, 0.0, 2.42, 0.0};
  const ArmModel arm =
      arm_from_kinematics(s.robot, s.frames, s.safety.probe, {{"probe", "link_3"}});
  for (const auto& [a, b] : arm.self_pairs)
    EXPECT_FALSE(arm.links[a].name == "link_3" && arm.links[b].name == "probe");
  std::vector<LinkApproach> cell_a, self_a;
  size_t queries = 0;
  const Cell cell(floor_plate(), {});
  ArmChecker(arm, cell, s.safety, 0.005).check(folded, cell_a, self_a, queries);
  EXPECT_GT(self_a[static_cast<size_t>(arm.probe())].clearance_m, 0.0);
  EXPECT_THROW(arm_from_kinematics(s.robot, s.frames, s.safety.probe, {{"probe", "elbow"}}),
               OptionError);
}

TEST(CommandedMotion, ABlendZoneLargerThanTheGapToAnEdgeIsFound) {
  ArmCell s;
  s.safety.probe = {0.003, 0.15, 0.0};
  s.safety.clearance_m = 0.001;
  // An L-shaped corner: along +x into w, then along +y. A post's vertical
  // edge stands 6 mm from w inside the corner; the straight moves pass
  // 4.24 mm from it (clearance 1.24 mm), a 10 mm blend cuts 3.5 mm toward it.
  const V w(0.8, 0.0, 0.3);
  const V edge = w + 0.006 * V(-1, 1, 0).normalized();
  const Mesh post = fixtures::box(V(edge.x() - 0.05, edge.y(), 0.0),
                                  V(edge.x(), edge.y() + 0.05, 0.38));  // the wrist passes over it
  Toolpath path;
  path.waypoints = {waypoint(down_at(w - V(0.1, 0, 0)), WaypointKind::approach),
                    waypoint(down_at(w), WaypointKind::approach),
                    waypoint(down_at(w + V(0, 0.1, 0)), WaypointKind::approach)};
  const Cell cell(floor_plate(), {{"post", post}});
  std::vector<kin::Joints> q = {s.joints(path.waypoints[0].T_world_tool)};
  for (size_t k = 1; k < 3; ++k) q.push_back(s.joints(path.waypoints[k].T_world_tool, q.back()));
  MotionTable exact = kDefaultMotionTable, blended = kDefaultMotionTable;
  exact[static_cast<size_t>(WaypointKind::approach)] = {MoveType::linear, 0.0, -1};
  blended[static_cast<size_t>(WaypointKind::approach)] = {MoveType::linear, 0.010, 100};
  const CommandedPath stop = s.commanded(path, exact, q), round = s.commanded(path, blended, q);
  EXPECT_TRUE(check_path(path, cell, s.safety, &stop).ok())
      << listed(check_path(path, cell, s.safety, &stop));
  ASSERT_NEAR(round.moves[1].zone_m, 0.010, 1e-12);
  const Certificate cert = check_path(path, cell, s.safety, &round);
  EXPECT_TRUE(has(cert, ViolationKind::body_collision) || has(cert, ViolationKind::clearance))
      << listed(cert);
}

// What sampling can miss is bounded: a brute force at 10x the samples of a
// joint move never finds a link nearer than the reported clearance minus
// the sampling bound.
TEST(CommandedMotion, TheSamplingBoundIsHonoured) {
  const ArmCell s;
  const Swing swing;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> at(-0.2, 0.2);
  for (int trial = 0; trial < 2; ++trial) {
    const V centre(0.9 + at(rng) * 0.3, at(rng), 0.35 + at(rng));
    const Cell cell(
        floor_plate(),
        {{"block", fixtures::box(centre - V(0.05, 0.05, 0.05), centre + V(0.05, 0.05, 0.05))}});
    CommandedPath c =
        s.commanded(swing.path, kDefaultMotionTable, {s.joints(swing.a), s.joints(swing.b)});
    SafetyOptions far = s.safety;
    far.report_distance_m = 1.0;  // every distance measured exactly
    const Certificate cert = check_path(swing.path, cell, far, &c);
    ASSERT_TRUE(cert.arm);
    const ArmChecker checker(c.arm, cell, far, c.arm_spacing_m / 2);
    const SampledMove m = sample_commanded_move(c, 0, far.sample_spacing_m(), far.probe);
    ASSERT_TRUE(m.failure.empty()) << m.failure;
    const size_t n = m.samples.q.size() * 10;
    for (size_t l = 0; l + 1 < c.arm.links.size(); ++l) {
      double brute = std::numeric_limits<double>::infinity();
      for (size_t k = 0; k <= n; ++k) {
        kin::Joints q;
        const double t = static_cast<double>(k) / n;
        for (int j = 0; j < 6; ++j) q[j] = (1 - t) * (*c.q[0])[j] + t * (*c.q[1])[j];
        std::vector<LinkApproach> cell_a, self_a;
        size_t queries = 0;
        checker.check(q, cell_a, self_a, queries);
        brute = std::min(brute, cell_a[l].clearance_m);
      }
      const double reported = cert.arm->links[l].min.distance_m;
      if (std::isinf(brute)) continue;
      EXPECT_GE(brute, reported - c.arm_spacing_m - 1e-9)
          << c.arm.links[l].name << " trial " << trial;
    }
  }
}

}  // namespace
}  // namespace nde5d::motion

namespace nde5d::motion {
namespace {

// The shipped M-6iB (= ARC Mate 100iB) URDF with its collision meshes:
// posed along its own chain, its links are checked with FCL.
ArmModel m6ib_arm(const kin::CellFrames& frames, const ProbeModel& probe) {
  const std::string urdf = std::string(NDE5D_SOURCE_DIR) + "/robots/fanuc_m6ib/fanuc_m6ib.urdf";
  const kin::UrdfChain chain = kin::read_urdf_chain(urdf, "base_link", "tool0");
  std::vector<Mesh> meshes;
  for (const kin::UrdfJoint& j : chain.joints) {
    if (j.is_fixed) continue;
    EXPECT_EQ(j.child_meshes.size(), 1u) << j.child_link;
    meshes.push_back(io::read_mesh(j.child_meshes.at(0).path));
  }
  return arm_from_meshes(chain, meshes, frames, probe);
}

TEST(CommandedMotionMeshes, TheUrdfChainIsTheArcMatesAndItsLinksAreFound) {
  const ArmCell s;
  const ArmModel arm = m6ib_arm(s.frames, s.safety.probe);
  ASSERT_EQ(arm.links.size(), 7u);  // link_1 .. link_6 and the probe
  EXPECT_EQ(arm.links.front().name, "link_1");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int k = 0; k < 50; ++k) {
    kin::Joints q;
    for (double& v : q) v = angle(rng);
    EXPECT_LT((world_tool_pose(arm, q).translation() -
               kin::world_tool_pose(s.robot, s.frames, q).translation())
                  .norm(),
              1e-9);
  }
  // The elbow's post: found on the meshes too, and a clean swing is clean.
  const Pose T = down_at(V(0.9, 0.0, 0.3));
  const kin::Joints q = s.joints(T);
  const V elbow = world_link_poses(arm, q)[2].translation();
  Toolpath still;
  still.waypoints = {waypoint(T, WaypointKind::home),
                     waypoint(down_at(V(0.9, 0.0, 0.31)), WaypointKind::home)};
  CommandedPath c =
      s.commanded(still, kDefaultMotionTable, {q, s.joints(still.waypoints[1].T_world_tool, q)});
  c.arm = arm;
  const Cell post(
      floor_plate(),
      {{"post", fixtures::box(elbow + V(-0.05, 0.03, -0.6), elbow + V(0.05, 0.13, 0.3))}});
  const Certificate hit = check_path(still, post, s.safety, &c);
  bool found = false;
  for (const Violation& v : hit.violations)
    found |= v.kind == ViolationKind::link_collision && v.against == "post";
  EXPECT_TRUE(found) << listed(hit);

  const Swing swing;
  CommandedPath clean =
      s.commanded(swing.path, kDefaultMotionTable, {s.joints(swing.a), s.joints(swing.b)});
  clean.arm = arm;
  const Cell far(floor_plate(), {{"vice", fixtures::box(V(1.0, -0.05, 0.2), V(1.1, 0.05, 0.5))}});
  const Certificate ok = check_path(swing.path, far, s.safety, &clean);
  EXPECT_TRUE(ok.ok()) << listed(ok);
  // The swing into the vice is found on the meshes as on the capsules.
  const Cell vice(floor_plate(), {{"vice", fixtures::box(V(0.77, -0.05, 0.2), V(0.9, 0.05, 0.5))}});
  EXPECT_FALSE(check_path(swing.path, vice, s.safety, &clean).ok());
}

}  // namespace
}  // namespace nde5d::motion

namespace nde5d::motion {
namespace {

// Defaults on cells nobody tuned for: every preset, standing at a seeded
// place, scanning a plate in front of it with the probe pointing down
// (home, approach, a zigzag of rows, retract, home), certifies clean with
// its capsules (nothing near the arm but the plate it scans).
TEST(CommandedMotionFamily, EveryPresetScansAPlateInFrontOfItClean) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const std::string& name : kin::robot_preset_names()) {
    const kin::RobotModel robot = kin::robot_preset(name);
    const double reach = robot.opw.c2_m + robot.opw.c3_m + robot.opw.a1_m;
    for (int trial = 0; trial < 3; ++trial) {
      kin::CellFrames frames;
      const double yaw = (unit(rng) - 0.5) * 1.0;
      frames.T_world_base.linear() = Eigen::AngleAxisd(yaw, V::UnitZ()).toRotationMatrix();
      frames.T_world_base.translation() =
          -(0.55 + 0.1 * unit(rng)) * reach * V(std::cos(yaw), std::sin(yaw), 0.0) +
          V(0, 0, -0.1 - 0.2 * unit(rng));
      const double tool = 0.08 + 0.07 * unit(rng);
      frames.T_flange_tool.translation() = V(0, 0, tool);
      SafetyOptions safety;
      safety.probe = {0.005 + 0.005 * unit(rng), tool, 0.0};
      safety.clearance_m = 0.005;
      safety.standoff_m = 0.005;
      const double half = 0.1 * reach;
      const Mesh plate = fixtures::box(V(-half, -half, -0.02), V(half, half, 0.0));
      Toolpath path;
      path.waypoints.push_back(waypoint(down_at(V(0, 0, 0.25)), WaypointKind::home));
      path.waypoints.push_back(
          waypoint(down_at(V(-0.8 * half, -0.6 * half, 0.05)), WaypointKind::approach));
      for (int row = 0; row < 4; ++row)
        for (int col = 0; col <= 10; ++col) {
          const double x = -0.8 * half + 1.6 * half * (row % 2 ? 10 - col : col) / 10.0;
          Waypoint w =
              waypoint(down_at(V(x, -0.6 * half + 0.4 * half * row, 0.005)), WaypointKind::surface);
          w.row = row;
          w.col = col;
          path.waypoints.push_back(w);
        }
      // The last row (row 3) ends at x = -0.8 half.
      path.waypoints.push_back(
          waypoint(down_at(V(-0.8 * half, 0.6 * half, 0.05)), WaypointKind::retract));
      path.waypoints.push_back(waypoint(down_at(V(0, 0, 0.25)), WaypointKind::home));
      const kin::PathSolution solution = kin::solve_path(robot, frames, path, {});
      ASSERT_TRUE(solution.unreachable.empty()) << name << " trial " << trial;
      CommandedPath c;
      c.arm = arm_from_kinematics(robot, frames, safety.probe);
      c.robot = robot;
      for (const kin::WaypointJoints& w : solution.waypoints) c.q.emplace_back(w.q);
      c.moves = commanded_moves(path, kDefaultMotionTable, true, ZoneRule::distance);
      const Cell cell(plate, {});
      const Certificate cert = check_path(path, cell, safety, &c);
      EXPECT_TRUE(cert.ok()) << name << " trial " << trial << "\n" << listed(cert);
    }
  }
}

}  // namespace
}  // namespace nde5d::motion

namespace nde5d::motion {
namespace {

// The whole-path branch choice with the arm's check as its feasibility:
// the time-optimal same-side swing would carry the probe into the vice;
// given is_joint_move_clear, the solve takes a clear joint move instead,
// and the certificate of what it chose is clean.
TEST(CommandedMotion, TheSolveKeepsAJointMoveThatWouldHitTheViceOutOfItsChoice) {
  const ArmCell s;
  const Swing swing;
  const Cell cell(floor_plate(), {{"vice", fixtures::box(V(0.77, -0.05, 0.2), V(0.9, 0.05, 0.5))}});
  const ArmModel arm = arm_from_kinematics(s.robot, s.frames, s.safety.probe);
  auto certify = [&](const kin::PathSolveOptions& options) {
    const kin::PathSolution solution = kin::solve_path(s.robot, s.frames, swing.path, options);
    std::vector<kin::Joints> q;
    for (const kin::WaypointJoints& w : solution.waypoints) q.push_back(w.q);
    const CommandedPath c = s.commanded(swing.path, kDefaultMotionTable, q);
    return check_path(swing.path, cell, s.safety, &c);
  };
  EXPECT_FALSE(certify({}).ok());  // the fastest swing hits the vice
  kin::PathSolveOptions options;
  options.is_joint_move_clear = [&](const kin::Joints& a, const kin::Joints& b) {
    return is_joint_move_clear(arm, cell, s.safety, a, b, 0.005);
  };
  const Certificate clear = certify(options);
  EXPECT_TRUE(clear.ok()) << listed(clear);
}

}  // namespace
}  // namespace nde5d::motion

namespace nde5d::motion {
namespace {

// Where no straight joint move is clear, RRT-Connect finds one through
// via-points: a wall between the home and the transit that the arm must
// lift the probe over. Each leg is clear, and the commanded path through
// the via-points certifies clean.
TEST(JointTransit, AWallBetweenTwoPosesIsPassedOver) {
  const ArmCell s;
  const Swing swing;
  const Cell cell(floor_plate(), {{"wall", fixtures::box(V(0.3, -0.03, -0.4), V(1.2, 0.03, 0.5))}});
  const ArmModel arm = arm_from_kinematics(s.robot, s.frames, s.safety.probe);
  const kin::Joints a = s.joints(swing.a), b = s.joints(swing.b);
  EXPECT_FALSE(is_joint_move_clear(arm, cell, s.safety, a, b, 0.005));
  const auto via = plan_joint_transit(arm, s.robot, cell, s.safety, a, b, 0.005);
  ASSERT_TRUE(via.has_value());
  ASSERT_FALSE(via->empty());
  std::vector<kin::Joints> q = {a};
  q.insert(q.end(), via->begin(), via->end());
  q.push_back(b);
  Toolpath path;
  for (size_t k = 0; k < q.size(); ++k) {
    EXPECT_TRUE(k == 0 || is_joint_move_clear(arm, cell, s.safety, q[k - 1], q[k], 0.005)) << k;
    path.waypoints.push_back(
        waypoint(world_tool_pose(arm, q[k]), k == 0 ? WaypointKind::home : WaypointKind::transit));
  }
  MotionTable exact = kDefaultMotionTable;  // through the via-points, exactly
  exact[static_cast<size_t>(WaypointKind::transit)].blend_m = 0.0;
  const CommandedPath c = s.commanded(path, exact, q);
  const Certificate cert = check_path(path, cell, s.safety, &c);
  EXPECT_TRUE(cert.ok()) << listed(cert);
}

}  // namespace
}  // namespace nde5d::motion
