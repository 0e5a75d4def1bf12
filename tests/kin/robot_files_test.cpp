// Presets against their published URDF chains and FK reference tables, and
// robot files (YAML, URDF) that are wrong in every way we could think of.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "nde5d/core/error.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/kin/robot_yaml.hpp"
#include "nde5d/kin/urdf_chain.hpp"

namespace nde5d::kin {
namespace {

namespace fs = std::filesystem;

std::string robots_dir() { return std::string(NDE5D_TEST_DATA_DIR) + "/robots/"; }

struct Case {
  const char* preset;
  const char* urdf;
  const char* reference;
};
const Case kCases[] = {
    {"arcmate100ib", "fanuc_m6ib.urdf", "fanuc_m6ib_fk_reference_tool0.csv"},
    {"irb2400", "irb2400.urdf", "abb_irb2400_fk_reference_tool0.csv"},
    {"kr6r700sixx", "kr6r700sixx.urdf", "kuka_kr6r700sixx_fk_reference_tool0.csv"},
};

TEST(PresetVsUrdf, ForwardKinematicsAgreeAtRandomJoints) {
  for (const Case& c : kCases) {
    const RobotModel robot = robot_preset(c.preset);
    const UrdfChain chain = read_urdf_chain(robots_dir() + c.urdf, "base_link", "tool0");
    ASSERT_EQ(chain.actuated_count(), 6) << c.urdf;
    // The URDF's limits are the preset's (to the URDF's 4-5 digits).
    int a = 0;
    for (const UrdfJoint& j : chain.joints) {
      if (j.is_fixed) continue;
      EXPECT_NEAR(j.lower_rad, robot.lower_rad[a], 1e-4) << c.urdf << " joint " << a;
      EXPECT_NEAR(j.upper_rad, robot.upper_rad[a], 1e-4) << c.urdf << " joint " << a;
      ++a;
    }
    std::mt19937_64 rng(11);
    double worst_m = 0.0, worst_r = 0.0;
    for (int s = 0; s < 2000; ++s) {
      Joints q{};
      for (int i = 0; i < 6; ++i)
        q[i] = std::uniform_real_distribution<double>(robot.lower_rad[i], robot.upper_rad[i])(rng);
      const Pose A = forward(robot, q), B = urdf_forward(chain, q);
      worst_m = std::max(worst_m, (A.translation() - B.translation()).norm());
      worst_r = std::max(worst_r, (A.linear() - B.linear()).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_m, 1e-9) << c.preset;
    EXPECT_LT(worst_r, 1e-9) << c.preset;
  }
}

TEST(PresetVsUrdf, ForwardKinematicsMatchTheReferenceTables) {
  for (const Case& c : kCases) {
    const RobotModel robot = robot_preset(c.preset);
    std::ifstream in(robots_dir() + c.reference);
    ASSERT_TRUE(in) << c.reference;
    std::string line;
    int rows = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line[0] == 'q') continue;
      std::stringstream ss(line);
      std::vector<double> v;
      for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
      ASSERT_EQ(v.size(), 18u) << c.reference;
      const Joints q{v[0], v[1], v[2], v[3], v[4], v[5]};
      const Pose T = forward(robot, q);
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(T.linear()(r, k), v[6 + 4 * r + k], 1e-9);
        EXPECT_NEAR(T.translation()[r], v[6 + 4 * r + 3], 1e-9) << c.reference << " row " << rows;
      }
      ++rows;
    }
    EXPECT_EQ(rows, 25) << c.reference;
  }
}

class RobotFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("nde5d_kin_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // The message of the error `f` throws, which must be a FileError.
  template <typename F>
  std::string error_of(F f) {
    try {
      f();
    } catch (const FileError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no FileError";
    return "";
  }
  fs::path dir_;
};

const char* kGoodYaml = R"(name: m6ib_in_yaml
opw: {a1: 150 mm, a2: -100 mm, b: 0, c1: 0.45, c2: 0.6, c3: 0.615, c4: 0.1}
offsets: [0, 0, -90 deg, 0, 0, 180 deg]
sign_corrections: [1, 1, -1, -1, -1, -1]
joint_limits:
  lower: [-2.9670, -1.5707, -2.9670, -3.3161, -2.4434, -6.2831]
  upper: [2.9670, 2.7925, 2.9670, 3.3161, 2.4434, 6.2831]
  velocity: [150 deg/s, 160 deg/s, 170 deg/s, 400 deg/s, 400 deg/s, 520 deg/s]
  acceleration: [500 deg/s^2, 500 deg/s^2, 500 deg/s^2, 1000 deg/s^2, 1000 deg/s^2, 1500 deg/s^2]
controller: {j23_factor: 1, base_to_world_xyz: [0, 0, 450 mm]}
)";

TEST_F(RobotFiles, YamlRobotEqualsThePreset) {
  const RobotModel y = load_robot(write("m6ib.yaml", kGoodYaml));
  const RobotModel p = robot_preset("arcmate100ib");
  EXPECT_EQ(y.name, "m6ib_in_yaml");
  const Joints q{0.3, -0.2, 0.5, 1.0, -0.7, 2.0};
  EXPECT_LT((forward(y, q).matrix() - forward(p, q).matrix()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(y.max_velocity_radps[0], 150.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(y.max_acceleration_radps2[5], 1500.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(y.controller.j23_factor, 1.0);
  EXPECT_NEAR(y.T_base_controller.translation().z(), 0.45, 1e-15);
}

// The controller frame takes the one pose grammar; the old translation key still reads.
TEST_F(RobotFiles, ControllerFrameTakesThePoseGrammar) {
  std::string text = kGoodYaml;
  const std::string old_key = "base_to_world_xyz: [0, 0, 450 mm]";
  text.replace(text.find(old_key), old_key.size(),
               "base_to_world: {xyz: [0, 0, 450 mm], rpy: [0, 0, 90 deg]}");
  const RobotModel y = load_robot(write("posed.yaml", text));
  EXPECT_NEAR(y.T_base_controller.translation().z(), 0.45, 1e-15);
  EXPECT_NEAR(y.T_base_controller.linear()(1, 0), 1.0, 1e-15);  // x turned onto y
}

TEST_F(RobotFiles, EachBadYamlNamesFileAndField) {
  const std::string good = kGoodYaml;
  auto variant = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  const std::pair<std::string, std::string> cases[] = {
      {variant("c2: 0.6, ", ""), "opw.c2: missing"},
      {variant("c2: 0.6", "c2: banana"), "opw.c2"},
      {variant("c2: 0.6", "c2: -0.6"), "opw.c2"},
      {variant("[1, 1, -1, -1, -1, -1]", "[1, 1, -1, -1, -1]"), "sign_corrections"},
      {variant("[1, 1, -1, -1, -1, -1]", "[1, 1, -1, -1, -1, 2]"), "sign_corrections[5]"},
      {variant("lower: [-2.9670,", "lower: [3.5,"), "joint_limits.upper[0]"},
      {variant("150 deg/s", "-150 deg/s"), "joint_limits.velocity[0]"},
      {variant("150 deg/s", "150 furlongs"), "joint_limits.velocity[0]"},
      {variant("j23_factor: 1", "j23_factor: 3"), "controller.j23_factor"},
      {variant("j23_factor: 1", "j23_factor: 1abc"), "controller.j23_factor"},
      {variant("[1, 1, -1, -1, -1, -1]", "[1, 1, -1, -1, -1, 1x]"), "sign_corrections[5]"},
      {variant("base_to_world_xyz: [0, 0, 450 mm]", "base_to_world: {xyz: [0, 0], rpy: [0, 0, 0]}"),
       "controller.base_to_world.xyz"},
      {variant("joint_limits:", "limits:"), "joint_limits: missing"},
      {"opw: [1, 2", "not valid YAML"},
      {"- just\n- a list\n", "top level"},
  };
  int k = 0;
  for (const auto& [text, field] : cases) {
    const std::string path = write("bad" + std::to_string(k++) + ".yaml", text);
    const std::string what = error_of([&] { read_robot_yaml(path); });
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(field), std::string::npos) << "want '" << field << "' in: " << what;
  }
  EXPECT_NE(error_of([&] { read_robot_yaml((dir_ / "absent.yaml").string()); }).find("cannot open"),
            std::string::npos);
  // A path that is not there is a missing file, named; a bare name not a
  // preset is an unknown robot, with the presets listed.
  EXPECT_NE(error_of([&] {
              load_robot((dir_ / "absent.yaml").string());
            }).find((dir_ / "absent.yaml").string() + ": no such robot file"),
            std::string::npos);
  EXPECT_THROW(load_robot((dir_ / "absent.yaml").string()), FileError);
  try {
    load_robot("robby");
    ADD_FAILURE() << "robby loaded";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("use one of arcmate100ib"), std::string::npos) << e.what();
  }
}

TEST_F(RobotFiles, EachBadUrdfIsAClearError) {
  const std::string good = robots_dir() + "irb2400.urdf";
  EXPECT_NE(error_of([&] { read_urdf_chain((dir_ / "none.urdf").string()); }).find("cannot open"),
            std::string::npos);
  const std::string garbage = write("garbage.urdf", "<robot name=\"x\"><link name=");
  EXPECT_NE(error_of([&] { read_urdf_chain(garbage); }).find("not a valid URDF"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_urdf_chain(good, "base_link", "hand"); }).find("'hand'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_urdf_chain(good, "tool0", "base_link"); }).find("not below"),
            std::string::npos);
  // Found by fuzzing (fuzz/regressions/urdf): joints in a loop, and a byte
  // that is not UTF-8 (TinyXML read past the end of such text).
  const std::string fuzzed = std::string(NDE5D_SOURCE_DIR) + "/fuzz/regressions/urdf/";
  EXPECT_NE(
      error_of([&] { read_urdf_chain(fuzzed + "timeout-joint-loop.urdf"); }).find("form a loop"),
      std::string::npos);
  EXPECT_NE(error_of([&] {
              read_urdf_chain(fuzzed + "crash-2de1fc456b6fa75b6d64e6a96c3b4a4311eacd29");
            }).find("not UTF-8"),
            std::string::npos);
  const std::string prismatic = write("prismatic.urdf", R"(<robot name="p">
  <link name="base_link"/><link name="tool0"/>
  <joint name="slide" type="prismatic"><parent link="base_link"/><child link="tool0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="0" velocity="1"/></joint>
</robot>)");
  EXPECT_NE(error_of([&] { read_urdf_chain(prismatic); }).find("neither revolute nor fixed"),
            std::string::npos);
  const UrdfChain short_chain = read_urdf_chain(good, "base_link", "link_3");
  EXPECT_EQ(short_chain.actuated_count(), 3);
  EXPECT_THROW(urdf_forward(short_chain, Joints{}), InputError);
}

TEST_F(RobotFiles, RosIndustrialOpwFileWithRosparamDegrees) {
  const std::string path = write("opw.yaml", R"(opw_kinematics_geometric_parameters:
  a1: 0.15
  a2: -0.10
  b: 0.0
  c1: 0.45
  c2: 0.60
  c3: 0.615
  c4: 0.10
opw_kinematics_joint_offsets: [0.0, 0.0, deg(-90.0), 0.0, 0.0, deg(180.0)]
opw_kinematics_joint_sign_corrections: [1, 1, -1, -1, -1, -1]
)");
  const OpwParameters p = read_opw_parameters_yaml(path);
  EXPECT_NEAR(p.offsets_rad[2], -M_PI / 2, 1e-15);
  EXPECT_NEAR(p.offsets_rad[5], M_PI, 1e-15);
  EXPECT_EQ(p.sign_corrections[3], -1.0);
  const std::string bad = write("opw_bad.yaml", "opw_kinematics_geometric_parameters: {a1: 0}\n");
  EXPECT_NE(error_of([&] { read_opw_parameters_yaml(bad); }).find("a2: missing"),
            std::string::npos);
}

}  // namespace
}  // namespace nde5d::kin
