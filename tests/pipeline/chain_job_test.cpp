// The job sections after plan: obstacles, motion, robot, post, read into the
// options of their modules; and `nde5d run` through all of them.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/pipeline/run_stage.hpp"

namespace nde5d::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("nde5d_chain_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A 0.4 m x 0.3 m plate 0.2 m up on a box "table", in front of an
// ARC Mate 100iB whose base sits 0.8 m away: every waypoint is reachable.
const char* kChainJob = R"(mesh: {path: plate.ply}
obstacles:
  - {path: table.ply}
plan:
  approaches:
    - {origin: [0, 0, 0.5], look_at: [0, 0, 0.2], up: [0, 1, 0], size: [0.3, 0.2], step: [50 mm, 20 mm]}
  standoff: 5 mm
motion:
  probe: {radius: 8 mm, length: 120 mm}
  clearance: 5 mm
  lead: 20 mm
  home: {xyz: [0, 0, 0.6], rotation: {rxyz: [180 deg, 0, 0]}}
  workspace: {box: {min: [-1, -1, 0.1], max: [1, 1, 1.2]}}
robot:
  model: arcmate100ib
  base: {xyz: [-0.8, 0, 0]}
  tool: {xyz: [0, 0, 0.12]}  # the probe's face, 120 mm out of the flange
  scan_speed: 40 mm/s
post:
  format: fanuc-ls
  program: PLATE_SCAN
  digital_output: 3
  speed: 40 mm/s
)";

fs::path write_chain(const fs::path& dir, const std::string& job_text = kChainJob) {
  io::write_mesh_ply(fixtures::box({-0.2, -0.15, 0.19}, {0.2, 0.15, 0.2}), dir / "plate.ply");
  io::write_mesh_ply(fixtures::box({-0.5, -0.5, 0.0}, {0.5, 0.5, 0.1}), dir / "table.ply");
  std::ofstream(dir / "job.yaml") << job_text;
  return dir / "job.yaml";
}

TEST(ChainJob, SectionsDecodeIntoTheirModulesOptions) {
  const fs::path dir = scratch("decode");
  const Job job = load_job(write_chain(dir), {});
  ASSERT_TRUE(job.plan && job.plan->motion && job.robot && job.post);
  ASSERT_EQ(job.plan->obstacles.size(), 1u);
  EXPECT_EQ(job.plan->obstacles[0].path, dir / "table.ply");
  const motion::LinkOptions& m = job.plan->motion->link;
  EXPECT_DOUBLE_EQ(m.safety.probe.radius_m, 0.008);
  EXPECT_DOUBLE_EQ(m.safety.probe.length_m, 0.12);
  EXPECT_DOUBLE_EQ(m.safety.standoff_m, 0.005);  // the plan's
  EXPECT_EQ(m.safety.workspace.shape, motion::Workspace::Shape::box);
  ASSERT_TRUE(m.T_world_home);
  EXPECT_NEAR(m.T_world_home->linear().col(2).z(), -1.0, 1e-12);  // tool z points down
  EXPECT_EQ(job.robot->robot.name.empty(), false);
  EXPECT_DOUBLE_EQ(job.robot->cell.T_world_base.translation().x(), -0.8);
  EXPECT_DOUBLE_EQ(job.robot->timing.scan_speed_mps, 0.04);
  EXPECT_EQ(job.post->format, post::Format::fanuc_ls);
  EXPECT_EQ(job.post->program_name, "PLATE_SCAN");
  EXPECT_EQ(job.post->digital_output, 3);
  EXPECT_DOUBLE_EQ(job.post->speed_mps, 0.04);
}

TEST(ChainJob, RunLinksCertifiesSolvesAndPosts) {
  const fs::path dir = scratch("run");
  const RunSummary s = run_job(load_job(write_chain(dir), {}), dir / "out");
  ASSERT_TRUE(s.plan);
  EXPECT_TRUE(s.plan->is_linked);
  EXPECT_TRUE(s.plan->is_checked);
  EXPECT_EQ(s.plan->violations, 0u) << read(dir / "out" / "certificate.json");
  EXPECT_EQ(s.unreachable, 0u);
  EXPECT_GT(s.scan_time_s, 0.0);
  for (const char* f :
       {"toolpath.csv", "certificate.json", "joints.csv", "PLATE_SCAN.LS", "report.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  // The linked path starts and ends at home and has approach/retract moves.
  const Toolpath path = io::toolpath_from_csv(read(dir / "out" / "toolpath.csv"), "toolpath.csv");
  ASSERT_GE(path.waypoints.size(), 3u);
  EXPECT_EQ(path.waypoints.front().kind, WaypointKind::home);
  EXPECT_EQ(path.waypoints.back().kind, WaypointKind::home);
  // The program switches the acquisition output on every surface row.
  const std::string ls = read(dir / "out" / "PLATE_SCAN.LS");
  EXPECT_NE(ls.find("DO[3]=ON"), std::string::npos);
  EXPECT_NE(ls.find("DO[3]=OFF"), std::string::npos);
}

TEST(ChainJob, TimeWeightOrdersWithTheRobot) {
  const fs::path dir = scratch("time");
  std::string text = kChainJob;
  text += "order: {method: greedy, weight: time}\n";
  const RunSummary s = run_job(load_job(write_chain(dir, text), {}), dir / "out");
  ASSERT_TRUE(s.plan);
  EXPECT_EQ(s.plan->violations, 0u);
  // The organizer weighed the moves in seconds of the arm's travel: rows at
  // 40 mm/s take 25 s a metre, so the cost exceeds the surface length in
  // metres that a distance weight would have reported.
  const auto report = nlohmann::json::parse(read(dir / "out" / "report.json"));
  EXPECT_EQ(report["options"]["order"]["weight"], "time");
  EXPECT_GT(report["order"]["cost"].get<double>(), 0.0);
  EXPECT_GT(report["order"]["cost"].get<double>(), s.plan->length.surface_m);
}

std::string error_of(const std::string& job_text) {
  const fs::path dir = scratch("bad");
  try {
    load_job(write_chain(dir, job_text), {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ChainJobBadInput, ErrorsNameTheField) {
  const std::string job = kChainJob;
  EXPECT_NE(error_of(replaced(job, "radius: 8 mm", "radius: -8 mm")).find("motion.probe.radius"),
            std::string::npos);
  EXPECT_NE(error_of(replaced(job, "lead: 20 mm", "lead: 20 parsecs")).find("motion.lead"),
            std::string::npos);
  EXPECT_NE(error_of(replaced(job, "clearance: 5 mm", "clearnce: 5 mm")).find("motion.clearnce"),
            std::string::npos);
  EXPECT_NE(error_of(replaced(job, "model: arcmate100ib", "model: robby")).find("robot.model"),
            std::string::npos);
  EXPECT_NE(
      error_of(replaced(job, "scan_speed: 40 mm/s", "scan_speed: 40 mm")).find("robot.scan_speed"),
      std::string::npos);
  EXPECT_NE(error_of(replaced(job, "format: fanuc-ls", "format: gcode")).find("post.format"),
            std::string::npos);
  EXPECT_NE(error_of(replaced(job, "digital_output: 3", "digital_output: 99999")).find("post."),
            std::string::npos);
  EXPECT_NE(error_of(replaced(job, "  - {path: table.ply}", "  - {file: table.ply}"))
                .find("obstacles[0]"),
            std::string::npos);
  // An allowed collision must name two of the arm's links.
  for (const char* bad : {"[[link_3, elbow]]", "[[link_3]]", "link_3"})
    EXPECT_NE(error_of(replaced(job, "  scan_speed: 40 mm/s\n",
                                "  scan_speed: 40 mm/s\n  allowed_collisions: " + std::string(bad) +
                                    "\n"))
                  .find("robot.allowed_collisions"),
              std::string::npos)
        << bad;
  // A collision model must be the robot model's arm, and name its links.
  const std::string urdf = std::string(NDE5D_SOURCE_DIR) + "/robots/fanuc_m6ib/fanuc_m6ib.urdf";
  EXPECT_NE(error_of(replaced(replaced(job, "model: arcmate100ib", "model: kr6r700sixx"),
                              "  scan_speed: 40 mm/s\n",
                              "  scan_speed: 40 mm/s\n  collision_urdf: " + urdf + "\n"))
                .find("robot.collision_urdf"),
            std::string::npos);
  EXPECT_NE(error_of(replaced(job, "  scan_speed: 40 mm/s\n",
                              "  scan_speed: 40 mm/s\n  collision_urdf: " + urdf +
                                  "\n  allowed_collisions: [[link_1, link_7]]\n"))
                .find("robot.allowed_collisions"),
            std::string::npos);  // the URDF's links are link_1 .. link_6
  // post: without robot:, and a time weight without a robot to time it.
  const std::string no_robot =
      replaced(job,
               "robot:\n  model: arcmate100ib\n  base: {xyz: [-0.8, 0, 0]}\n  tool: {xyz: [0, 0, "
               "0.12]}  # the probe's face, 120 mm out of the flange\n  scan_speed: 40 mm/s\n",
               "");
  EXPECT_NE(error_of(no_robot).find("post"), std::string::npos);
  const std::string no_post = no_robot.substr(0, no_robot.find("post:"));
  EXPECT_NE(error_of(no_post + "order: {weight: time}\n").find("order.weight"), std::string::npos);
  // A scan's fuse: that is not a table (found by fuzzing, fuzz/regressions/job_yaml: it was an
  // internal error).
  EXPECT_NE(error_of(job + "simulate: {}\nfuse: mm\n").find("fuse: expected a mapping"),
            std::string::npos)
      << error_of(job + "simulate: {}\nfuse: mm\n");
  // Face numbers name a mesh file's faces; a run planning on its reconstruction has none.
  EXPECT_NE(
      error_of(replaced(replaced(job, "mesh: {path: plate.ply}", "reconstruct: {capture: cap}"),
                        "step: [50 mm, 20 mm]}", "step: [50 mm, 20 mm], faces: [1, 2]}"))
          .find("plan.approaches[0].faces: numbers the faces of mesh.path"),
      std::string::npos);
}

// Two regions of the plate on either side of a 0.22 m wall, and a linker
// allowed only a 50 mm retract and no detours: no Cartesian transit crosses
// the wall. With a robot the linker keeps the blocked transit and the solve
// plans it in joint space; the commanded motion certifies clean. Without a
// robot the same job fails naming the wall.
const char* kWallJob = R"(mesh: {path: plate.ply}
obstacles:
  - {path: table.ply}
  - {path: wall.ply}
plan:
  approaches:
    - {origin: [0, 0.09, 0.5], look_at: [0, 0.09, 0.2], up: [1, 0, 0], size: [0.08, 0.3], step: [40 mm, 20 mm]}
    - {origin: [0, -0.09, 0.5], look_at: [0, -0.09, 0.2], up: [1, 0, 0], size: [0.08, 0.3], step: [40 mm, 20 mm]}
  standoff: 5 mm
motion:
  probe: {radius: 8 mm, length: 250 mm}
  clearance: 5 mm
  lead: 20 mm
  retract_height: 50 mm
  retract_levels: 1
  lateral_steps: 0
  home: {xyz: [0, 0.25, 0.5], rotation: {rxyz: [180 deg, 0, 0]}}
  workspace: {box: {min: [-1, -1, 0.1], max: [1, 1, 1.2]}}
robot:
  model: arcmate100ib
  base: {xyz: [0, 0.8, 0]}
  tool: {xyz: [0, 0, 0.25]}
post:
  format: fanuc-ls
  program: WALL_SCAN
)";

TEST(ChainJob, ATransitNoRetractClearsIsPlannedInJointSpace) {
  const fs::path dir = scratch("wall");
  write_chain(dir, kWallJob);
  io::write_mesh_ply(fixtures::box({-0.3, -0.01, 0.2}, {0.3, 0.01, 0.42}), dir / "wall.ply");
  const RunSummary s = run_job(load_job(dir / "job.yaml", {}), dir / "out");
  ASSERT_TRUE(s.plan);
  EXPECT_EQ(s.plan->violations, 0u) << read(dir / "out" / "certificate.json");
  EXPECT_EQ(s.unreachable, 0u);
  const auto report = nlohmann::json::parse(read(dir / "out" / "report.json"));
  EXPECT_GT(report["link"]["transits_deferred"].get<int>(), 0);
  EXPECT_GT(report["joint_transits"].get<int>(), 0);
  EXPECT_TRUE(report["certificate"]["ok"].get<bool>());
  EXPECT_TRUE(fs::exists(dir / "out" / "WALL_SCAN.LS"));

  const std::string without_robot = replaced(kWallJob, "robot:", "unused_robot:");
  std::ofstream(dir / "job.yaml") << without_robot.substr(0, without_robot.find("unused_robot:"));
  try {
    run_job(load_job(dir / "job.yaml", {}), dir / "out2");
    ADD_FAILURE() << "linked over the wall without a robot";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no clear transit"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wall.ply"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out2" / "report.json"));
}

// The noisy raw scan panel of ROS-Industrial Noether (shared data set),
// planned by slicing, linked, solved for an ARC Mate beside it, certified
// with the whole arm and posted, on the defaults but for the cell.
TEST(ChainJob, TheNoetherRawScanPanelSlicesThroughTheRobot) {
  const fs::path mesh =
      fs::path(NDE5D_SHARED_DATA_DIR) / "meshes/industrial/noether_raw_scan_panel.ply";
  if (!fs::exists(mesh)) GTEST_SKIP() << mesh << " absent";
  const fs::path dir = scratch("noether");
  std::ofstream(dir / "job.yaml") << "mesh: {path: " << mesh.string() << R"(}
plan:
  method: slice
  approaches:
    - {origin: [-0.2, 0.98, 1.5], look_at: [-0.2, 0.98, 0], up: [0, 1, 0], size: [0.6, 0.3], step: [25 mm, 10 mm]}
  standoff: 5 mm
motion:
  probe: {radius: 8 mm, length: 150 mm}
  clearance: 5 mm
  home: {xyz: [-0.2, 0.98, 1.1], rotation: {rxyz: [180 deg, 0, 0]}}
robot:
  model: arcmate100ib
  base: {xyz: [-0.2, 0.2, 0.3], rpy: [0, 0, 90 deg]}
  tool: {xyz: [0, 0, 0.15]}
post:
  format: fanuc-ls
  program: NOETHER
)";
  const RunSummary s = run_job(load_job(dir / "job.yaml", {}), dir / "out");
  ASSERT_TRUE(s.plan);
  EXPECT_EQ(s.plan->violations, 0u) << read(dir / "out" / "certificate.json");
  EXPECT_EQ(s.unreachable, 0u);
  ASSERT_TRUE(s.plan->coverage);
  EXPECT_GE(*s.plan->coverage, 0.995);
  const auto report = nlohmann::json::parse(read(dir / "out" / "report.json"));
  EXPECT_NE(report["certificate"]["motion"].get<std::string>().find("with the arm"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out" / "NOETHER.LS"));
}

TEST(ChainJobBadInput, AnUnreachablePartWritesNoProgram) {
  const fs::path dir = scratch("unreachable");
  const Job job =
      load_job(write_chain(dir, replaced(kChainJob, "xyz: [-0.8, 0, 0]", "xyz: [-5, 0, 0]")), {});
  EXPECT_THROW(run_job(job, dir / "out"), InputError);
  EXPECT_FALSE(fs::exists(dir / "out" / "report.json"));
}

}  // namespace
}  // namespace nde5d::pipeline
