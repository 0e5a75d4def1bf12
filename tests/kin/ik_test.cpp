// The IK contract: FK(IK(pose)) lands on the pose for every returned branch,
// and the joints the pose came from are among the branches, for every preset
// (and the other Fanuc OPW sets when the shared data is present).

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <random>

#include "nde5d/core/error.hpp"
#include "nde5d/kin/controller.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/kin/robot.hpp"
#include "nde5d/kin/robot_yaml.hpp"
#include "nde5d/kin/urdf_chain.hpp"

namespace nde5d::kin {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

Joints random_joints(const RobotModel& r, std::mt19937_64& rng) {
  Joints q{};
  for (int i = 0; i < 6; ++i)
    q[i] = std::uniform_real_distribution<double>(r.lower_rad[i], r.upper_rad[i])(rng);
  return q;
}

double rotation_error(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

double joint_error(const Joints& a, const Joints& b) {
  double e = 0.0;
  for (int i = 0; i < 6; ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

// Returns how many poses were checked.
void check_contract(const RobotModel& robot, int samples, unsigned seed) {
  std::mt19937_64 rng(seed);
  IkSolutions sol;
  double worst_m = 0.0, worst_rad = 0.0, worst_recovery = 0.0;
  for (int s = 0; s < samples; ++s) {
    const Joints q = random_joints(robot, rng);
    const Pose T = forward(robot, q);
    inverse(robot, T, sol);
    ASSERT_GE(sol.count, 1) << robot.name << " sample " << s;
    double recovery = 1e9;
    for (int k = 0; k < sol.count; ++k) {
      const Pose Tk = forward(robot, sol.q[k]);
      worst_m = std::max(worst_m, (Tk.translation() - T.translation()).norm());
      worst_rad = std::max(worst_rad, rotation_error(Tk, T));
      for (int i = 0; i < 6; ++i) {
        ASSERT_GE(sol.q[k][i], robot.lower_rad[i]) << robot.name;
        ASSERT_LE(sol.q[k][i], robot.upper_rad[i]) << robot.name;
      }
      ASSERT_EQ(sol.configuration[k], configuration_of(robot, sol.q[k])) << robot.name;
      recovery = std::min(recovery, joint_error(sol.q[k], q));
    }
    worst_recovery = std::max(worst_recovery, recovery);
  }
  EXPECT_LT(worst_m, 1e-9) << robot.name;
  EXPECT_LT(worst_rad, 1e-9) << robot.name;
  // Joints 4 and 6 lose digits as 1/|sin(theta5)| near the wrist singularity.
  EXPECT_LT(worst_recovery, 1e-7) << robot.name;
}

TEST(IkContract, EveryPresetOver100kRandomPoses) {
  for (const char* name : {"arcmate100ib", "irb2400", "kr6r700sixx"}) {
    const RobotModel robot = robot_preset(name);
    robot.validate();
    check_contract(robot, 100000, 42);
  }
}

TEST(IkContract, OtherFanucOpwSetsFromSharedData) {
  const fs::path dir = fs::path(NDE5D_SHARED_DATA_DIR) / "robots/fanuc_opw_other";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " absent";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    RobotModel robot = robot_preset("arcmate100ib");  // same joint convention and limits
    robot.name = entry.path().filename().string();
    robot.opw = read_opw_parameters_yaml(entry.path().string());
    check_contract(robot, 20000, 7);
    ++files;
  }
  EXPECT_EQ(files, 10);
}

TEST(IkContract, AliasesNameTheSameArm) {
  const Joints q{0.1, 0.2, -0.3, 0.4, 0.5, 0.6};
  EXPECT_TRUE(forward(robot_preset("m6ib"), q).isApprox(forward(robot_preset("arcmate100ib"), q)));
  EXPECT_THROW(robot_preset("nonesuch"), OptionError);
}

TEST(Configuration, EightBranchesHaveEightLabels) {
  RobotModel robot = robot_preset("arcmate100ib");
  robot.lower_rad.fill(-2 * kPi);  // no limits, so every branch survives
  robot.upper_rad.fill(2 * kPi);
  std::mt19937_64 rng(3);
  int poses = 0;
  for (int s = 0; s < 200; ++s) {
    const Joints q = random_joints(robot_preset("arcmate100ib"), rng);
    std::array<Branch, 8> b;
    inverse_branches(robot, forward(robot, q), b);
    bool all = true;
    for (const Branch& x : b) all = all && x.failure == ReachFailure::none;
    if (!all) continue;  // the back branches need the wrist centre within reach behind
    ++poses;
    std::array<int, 8> seen{};
    for (const Branch& x : b) ++seen[configuration_index(configuration_of(robot, x.q))];
    for (int k = 0; k < 8; ++k) EXPECT_EQ(seen[k], 1) << "label " << k;
  }
  EXPECT_GT(poses, 20);
}

TEST(Configuration, ReachingForwardWithTheElbowHighIsFrontUp) {
  const RobotModel robot = robot_preset("arcmate100ib");
  // Upper arm vertical, forearm horizontal forward, wrist down: the textbook pose.
  const Configuration c = configuration_of(robot, {0.0, 0.0, 0.0, 0.0, -kPi / 2, 0.0});
  EXPECT_TRUE(c.is_front);
  EXPECT_TRUE(c.is_up);
  EXPECT_TRUE(c.is_flip);
  const Configuration d = configuration_of(robot, {0.0, 0.0, 0.0, 0.0, kPi / 2, 0.0});
  EXPECT_FALSE(d.is_flip);
  const Configuration e = configuration_of(robot, {0.0, 0.0, 0.0, 0.0, 0.5, 4.0});
  EXPECT_EQ(e.turns[5], 1);
}

TEST(Controller, FanucJ3IsTheForearmAngleToTheHorizontal) {
  const RobotModel robot = robot_preset("arcmate100ib");
  // Holding the pendant's J3 while J2 moves keeps the forearm's attitude, so
  // the flange orientation (wrist joints at zero) does not change.
  const Joints qc0{0.0, 0.0, 0.3, 0.0, 0.0, 0.0};
  const Pose T0 = forward(robot, from_controller(robot, qc0));
  for (double j2 : {-0.5, 0.2, 0.8}) {
    Joints qc = qc0;
    qc[1] = j2;
    const Pose T = forward(robot, from_controller(robot, qc));
    EXPECT_LT(rotation_error(T, T0), 1e-12);
    EXPECT_GT((T.translation() - T0.translation()).norm(), 0.01);
  }
  const Joints q{0.1, 0.5, 0.2, -0.3, 0.4, 1.0};
  const Joints c = to_controller(robot, q);
  EXPECT_NEAR(c[2], 0.2 - 0.5, 1e-15);
  EXPECT_LT(joint_error(from_controller(robot, c), q), 1e-15);
  const RobotModel abb = robot_preset("irb2400");
  EXPECT_LT(joint_error(to_controller(abb, q), q), 1e-15);
}

TEST(RobotModel, ValidateNamesTheField) {
  RobotModel r = robot_preset("irb2400");
  r.upper_rad[2] = r.lower_rad[2] - 0.1;
  try {
    r.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.joint_limits.upper[2]"), std::string::npos);
  }
  r = robot_preset("irb2400");
  r.max_velocity_radps[4] = 0.0;
  EXPECT_THROW(r.validate(), OptionError);
  r = robot_preset("irb2400");
  r.opw.sign_corrections[1] = 0.5;
  EXPECT_THROW(r.validate(), OptionError);
}

}  // namespace
}  // namespace nde5d::kin

// The chain built from a preset's OPW lengths (what the certificate poses
// the arm's links with) agrees with the closed-form FK to 1e-12 m, on every
// preset over random joints, and its last link pose is the flange.
TEST(OpwChain, AgreesWithTheClosedFormOnEveryPreset) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  for (const std::string& name : nde5d::kin::robot_preset_names()) {
    const nde5d::kin::RobotModel robot = nde5d::kin::robot_preset(name);
    const nde5d::kin::UrdfChain chain = nde5d::kin::opw_chain(robot.opw);
    ASSERT_EQ(chain.actuated_count(), 6) << name;
    for (int trial = 0; trial < 1000; ++trial) {
      nde5d::kin::Joints q;
      for (double& v : q) v = angle(rng);
      const nde5d::Pose closed = nde5d::kin::forward(robot, q);
      const std::vector<nde5d::Pose> links = nde5d::kin::urdf_link_poses(chain, q);
      ASSERT_EQ(links.size(), 7u);
      ASSERT_LT((links.back().matrix() - closed.matrix()).cwiseAbs().maxCoeff(), 1e-12)
          << name << " trial " << trial;
      ASSERT_LT((nde5d::kin::urdf_forward(chain, q).matrix() - closed.matrix()).norm(), 1e-12);
    }
  }
}
