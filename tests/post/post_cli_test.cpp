// `nde5d post`: every file of the program or, for any bad flag or input,
// exit 2 with one line naming it and no output folder.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/post/program.hpp"
#include "post/sample_program.hpp"

namespace nde5d::post {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A reachable row for the arcmate100ib with the probe 0.12 m out of the
// flange: approach, five surface points, retract, home.
class PostCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: CTest runs the tests of this suite in parallel.
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("nde5d_post_cli_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Toolpath path;
    const Eigen::Matrix3d down = testing::rot(3.14159265358979, Eigen::Vector3d::UnitX());
    const auto add = [&](WaypointKind kind, double x, double z) {
      Waypoint w;
      w.kind = kind;
      w.T_world_tool = testing::pose_mm(x, 0, z, down);
      path.waypoints.push_back(w);
    };
    add(WaypointKind::approach, 500, 150);
    for (int i = 0; i < 5; ++i) add(WaypointKind::surface, 500 + 10 * i, 100);
    add(WaypointKind::retract, 540, 150);
    add(WaypointKind::home, 450, 400);
    count_ = path.waypoints.size();
    std::ofstream(dir_ / "toolpath.csv", std::ios::binary) << io::toolpath_to_csv(path);
    std::ofstream(dir_ / "far.csv", std::ios::binary) << [&] {
      path.waypoints[3].T_world_tool.translation().x() = 4.0;
      return io::toolpath_to_csv(path);
    }();
  }

  // Exit code of `nde5d post <args>` with --out DIR/out; stderr in err_.
  int post(const std::string& args) {
    const std::string cmd = std::string(NDE5D_CLI) + " post " + args + " --out " +
                            (dir_ / "out").string() + " 2>" + (dir_ / "err").string() +
                            " >/dev/null";
    const int status = std::system(cmd.c_str());
    err_ = slurp(dir_ / "err");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::string toolpath() const { return "--toolpath " + (dir_ / "toolpath.csv").string(); }

  fs::path dir_;
  std::size_t count_ = 0;
  std::string err_;
};

TEST_F(PostCli, WritesEveryFormatThatReadsBackToTheToolpath) {
  for (Format f : all_formats()) {
    SCOPED_TRACE(std::string(to_string(f)));
    fs::remove_all(dir_ / "out");
    ASSERT_EQ(post(toolpath() + " --tool-xyz 0,0,0.12 --digital-output 2 --format " +
                   std::string(to_string(f))),
              0)
        << err_;
    ProgramFiles files;
    for (const auto& entry : fs::directory_iterator(dir_ / "out"))
      files[entry.path().filename()] = slurp(entry.path());
    const auto read = read_program(files, f, "NDE_SCAN");
    ASSERT_EQ(read.size(), count_);
    // The output is on during the moves into surface points 2..5 only.
    for (std::size_t i = 0; i < read.size(); ++i) EXPECT_EQ(read[i].is_output_on, i >= 2 && i <= 5);
    if (read[0].T_user_tool) {
      EXPECT_NEAR(read[0].T_user_tool->translation().x(), 0.5, 1e-6);
      EXPECT_NEAR(read[0].T_user_tool->translation().z(), 0.15, 1e-6);
    }
  }
}

TEST_F(PostCli, BadFlagsAndInputsExit2WithNoOutput) {
  const std::pair<std::string, std::string> cases[] = {
      {toolpath() + " --format gcode", "--format: unknown value 'gcode'"},
      {toolpath() + " --speed -1", "--speed: must be > 0"},
      {toolpath() + " --speed fast", "--speed"},
      {toolpath() + " --program 1SCAN", "--program: '1SCAN' is not a fanuc-ls name"},
      {toolpath() + " --program nde_scan", "--program"},
      {toolpath() + " --format urscript --program scan --digital-output 8", "--digital-output"},
      {toolpath() + " --user-frame 12", "--user-frame"},
      {toolpath() + " --joint-speed 0", "--joint-speed"},
      {toolpath() + " --base-xyz 1,2", "--base-xyz: expected a list of 3 numbers"},
      {toolpath() + " --tool-rpy 0,0,nan", "--tool-rpy"},
      {toolpath() + " --robot no_such_robot", "no_such_robot"},
      {"--toolpath " + (dir_ / "missing.csv").string(), "missing.csv"},
      {"--toolpath " + (dir_ / "far.csv").string() + " --tool-xyz 0,0,0.12",
       "post: waypoint 3 (surface) is unreachable"},
  };
  for (const auto& [args, message] : cases) {
    EXPECT_EQ(post(args), 2) << args << "\n" << err_;
    EXPECT_NE(err_.find(message), std::string::npos) << args << "\n" << err_;
    EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 1) << err_;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
  }
}

}  // namespace
}  // namespace nde5d::post
