// `nde5d solve`: exit 0 with joints.csv and solve.json, or exit 2 naming the
// flag or file and writing nothing.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixtures/cli.hpp"
#include "nde5d/io/toolpath_io.hpp"

namespace {

namespace fs = std::filesystem;

using Result = nde5d::fixtures::CliResult;

class SolveCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("nde5d_solve_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // Two rows over a horizontal panel in front of the arm, tool z down, and
    // one waypoint far out of reach.
    nde5d::Toolpath path;
    Eigen::Matrix3d R;
    R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    for (int row = 0; row < 2; ++row)
      for (int col = 0; col < 10; ++col) {
        nde5d::Waypoint w;
        w.T_world_tool.linear() = R;
        w.T_world_tool.translation() = Eigen::Vector3d(0.6 + 0.02 * row, -0.1 + 0.02 * col, 0.3);
        w.row = row;
        w.col = col;
        path.waypoints.push_back(w);
      }
    path.waypoints[13].T_world_tool.translation().x() = 4.0;
    std::ofstream(dir_ / "toolpath.csv") << nde5d::io::toolpath_to_csv(path);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) { return nde5d::fixtures::run_cli("solve " + args, dir_); }
  std::string good(const std::string& extra = "") {
    return "--toolpath " + (dir_ / "toolpath.csv").string() + " --out " + (dir_ / "out").string() +
           " --tool-xyz 0,0,0.15 " + extra;
  }
  fs::path dir_;
};

TEST_F(SolveCli, WritesJointsAndReportListingTheUnreachable) {
  const Result r = run(good("--robot m6ib"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream csv(dir_ / "out/joints.csv");
  std::string line;
  int lines = 0, reachable = 0;
  while (std::getline(csv, line)) {
    if (lines++ == 0) {
      EXPECT_EQ(line.rfind("index,kind,segment,row,reachable,j1,", 0), 0u);
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    for (int k = 0; k < 5; ++k) std::getline(ss, cell, ',');
    reachable += cell == "1";
  }
  EXPECT_EQ(lines, 21);
  EXPECT_EQ(reachable, 19);
  std::ifstream js(dir_ / "out/solve.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["robot"], "arcmate100ib");
  EXPECT_EQ(j["waypoints"], 20);
  EXPECT_EQ(j["reachable"], 19);
  ASSERT_EQ(j["unreachable"].size(), 1u);
  EXPECT_EQ(j["unreachable"][0]["index"], 13);
  EXPECT_EQ(j["unreachable"][0]["failure"], "workspace");
  EXPECT_GT(j["time"]["total_s"].get<double>(), j["time"]["scan_s"].get<double>() - 1e-12);
}

TEST_F(SolveCli, BadInputExitsTwoWithNoOutput) {
  std::ofstream(dir_ / "bad_robot.yaml") << "opw: {a1: 0.1}\n";
  std::ofstream(dir_ / "bad.csv") << "index,kind\n1,surface\n";
  const std::pair<std::string, std::string> cases[] = {
      {good("--robot nonesuch"), "robot"},
      {good("--robot " + (dir_ / "bad_robot.yaml").string()), "bad_robot.yaml"},
      {good("--scan-speed -1"), "--scan-speed"},
      {good("--base-xyz 1,2"), "--base-xyz"},
      {good("--tool-rpy 0,0,banana"), "--tool-rpy"},
      {good("--tool-z-step 0"), "--tool-z-step"},
      {good("--joint-speed-scale 2"), "--joint-speed-scale"},
      {"--toolpath " + (dir_ / "bad.csv").string() + " --out " + (dir_ / "out").string(),
       "bad.csv"},
      {"--toolpath " + (dir_ / "absent.csv").string() + " --out " + (dir_ / "out").string(),
       "absent.csv"},
  };
  for (const auto& [args, names] : cases) {
    const Result r = run(args);
    nde5d::fixtures::record_bad_input(r);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << "want '" << names << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
  }
}

}  // namespace
