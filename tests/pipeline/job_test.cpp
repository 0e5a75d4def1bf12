#include "nde5d/pipeline/job.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "nde5d/core/angles.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path write_job(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(::testing::TempDir()) / "nde5d_job_test";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// The job shape the issue promises, verbatim.
const char* kIssueJob = R"(mesh: {path: panel.ply, units: m}
plan:
  approaches:
    - origin: [1.0, 1.0, 1.0]     # m, centre of the approach rectangle
      look_at: [1.0, 1.0, 0.0]    # rays travel from origin toward look_at
      up: [0, 1, 0]               # approach y axis; x = y × (ray direction reversed)
      size: [2.0, 2.0]            # m, along approach x and y
      resolution: [11, 30]        # rows along x, points per row along y (edges included)
      max_distance: 5.0           # m
  orientation: interpolated       # interpolated | face | ray | fixed
  standoff: 0.005                 # m
  order: zigzag                   # zigzag | line_by_line
)";

std::string error_of(const std::optional<fs::path>& job, const std::vector<Override>& o = {}) {
  try {
    load_plan_job(job, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Job, ReadsTheDocumentedShape) {
  const fs::path path = write_job("issue.yaml", kIssueJob);
  const PlanJob job = load_plan_job(path, {});
  ASSERT_TRUE(job.mesh);
  EXPECT_EQ(job.mesh->path, path.parent_path() / "panel.ply");  // relative to the job file
  ASSERT_EQ(job.plan.approaches.size(), 1u);
  const plan::Approach& a = job.plan.approaches[0];
  EXPECT_EQ(a.T_world_approach.translation(), Eigen::Vector3d(1, 1, 1));
  // Rays travel along -z of the frame, toward look_at; y is up; x = y × z.
  EXPECT_LT((a.T_world_approach.linear().col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((a.T_world_approach.linear().col(1) - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((a.T_world_approach.linear().col(0) - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_EQ((*a.resolution)[0], 11);
  EXPECT_EQ((*a.resolution)[1], 30);
  EXPECT_DOUBLE_EQ(a.max_distance_m, 5.0);
  EXPECT_DOUBLE_EQ(job.plan.standoff_m, 0.005);
  EXPECT_EQ(job.order, order::RowOrder::zigzag);
}

TEST(Job, UnitsRotationsAndOverrides) {
  const fs::path path = write_job("units.yaml", R"(plan:
  approaches:
    - origin: [100 mm, 0, 1 m]
      rotation: {rxyz: [0, 180 deg, 0]}
      size: [20 cm, 0.1]
      step: [1 cm, 5 mm]
      mode: gantry
  standoff: 3 mm
  crease_angle: 45 deg
  orientation: fixed
  fixed_rotation: {wpr: [0, 0, 90 deg]}
)");
  PlanJob job = load_plan_job(path, {});
  EXPECT_FALSE(job.mesh);
  const plan::Approach& a = job.plan.approaches[0];
  EXPECT_DOUBLE_EQ(a.T_world_approach.translation().x(), 0.1);
  EXPECT_LT(
      (a.T_world_approach.linear() - angles::from_thesis_rxyz({0, std::numbers::pi, 0})).norm(),
      1e-15);
  EXPECT_DOUBLE_EQ((*a.step_m)[1], 0.005);
  EXPECT_EQ(a.mode, plan::ApproachMode::gantry);
  EXPECT_DOUBLE_EQ(job.plan.standoff_m, 0.003);
  EXPECT_DOUBLE_EQ(job.plan.crease_angle_rad, std::numbers::pi / 4);
  EXPECT_LT((job.plan.fixed_R_world_tool.col(0) - Eigen::Vector3d::UnitY()).norm(), 1e-15);

  // Overrides: a resolution replaces the step; a new approach can be appended.
  job = load_plan_job(path, {{"plan.approaches[0].resolution", "[3, 4]"},
                             {"plan.approaches[1]",
                              "{origin: [0, 0, 1], look_at: [0, 0, 0], "
                              "size: [1, 1], resolution: [2, 2], mode: gantry}"},
                             {"plan.standoff", "0.01"}});
  EXPECT_FALSE(job.plan.approaches[0].step_m);
  EXPECT_EQ((*job.plan.approaches[0].resolution)[1], 4);
  EXPECT_EQ(job.plan.approaches.size(), 2u);
  EXPECT_DOUBLE_EQ(job.plan.standoff_m, 0.01);
}

TEST(Job, FlagsAloneMakeAJob) {
  const PlanJob job = load_plan_job(std::nullopt, {{"mesh.path", "/tmp/x.ply"},
                                                   {"plan.approaches[0].origin", "[0, 0, 1]"},
                                                   {"plan.approaches[0].look_at", "[0, 0, 0]"},
                                                   {"plan.approaches[0].size", "[1, 1]"},
                                                   {"plan.approaches[0].resolution", "[2, 3]"}});
  EXPECT_EQ(job.mesh->path, fs::path("/tmp/x.ply"));
  // Looking straight down, "up" defaults to world y.
  EXPECT_LT(
      (job.plan.approaches[0].T_world_approach.linear().col(1) - Eigen::Vector3d::UnitY()).norm(),
      1e-15);
}

TEST(JobBadInput, ErrorsNameTheFileAndField) {
  const fs::path good = write_job("good.yaml", kIssueJob);
  EXPECT_EQ(error_of(good), "no error");
  const auto with = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string text = kIssueJob;
    text.replace(text.find(from), from.size(), to);
    return error_of(write_job(name, text));
  };
  std::string e = with("typo.yaml", "standoff:", "standof:");
  EXPECT_NE(e.find("typo.yaml: plan.standof: unknown option"), std::string::npos) << e;
  e = with("neg.yaml", "standoff: 0.005", "standoff: -1 mm");
  EXPECT_NE(e.find("plan.standoff"), std::string::npos) << e;
  e = with("res.yaml", "[11, 30]", "[11.5, 30]");
  EXPECT_NE(e.find("plan.approaches[0].resolution[0]: expected a whole number"), std::string::npos)
      << e;
  e = with("size.yaml", "size: [2.0, 2.0]", "size: 2.0");
  EXPECT_NE(e.find("plan.approaches[0].size: expected a list of 2 values"), std::string::npos) << e;
  e = with("both.yaml", "look_at: [1.0, 1.0, 0.0]",
           "look_at: [1.0, 1.0, 0.0]\n      rotation: {rxyz: [0, 0, 0]}");
  EXPECT_NE(e.find("exactly one of look_at and rotation"), std::string::npos) << e;
  e = with("units.yaml", "units: m", "units: furlong");
  EXPECT_NE(e.find("mesh.units"), std::string::npos) << e;
  e = with("orient.yaml", "orientation: interpolated", "orientation: sideways");
  EXPECT_NE(e.find("plan.orientation: unknown value 'sideways'"), std::string::npos) << e;
  e = with("quat.yaml", "orientation: interpolated",
           "orientation: fixed\n  fixed_rotation: {quaternion: [1, 1, 0, 0]}");
  EXPECT_NE(e.find("unit quaternion"), std::string::npos) << e;

  e = error_of(write_job("syntax.yaml", "plan:\n  approaches: [\n  - {origin: [0\n"));
  EXPECT_NE(e.find("syntax.yaml: line "), std::string::npos) << e;
  e = error_of(write_job("list.yaml", "- 1\n- 2\n"));
  EXPECT_NE(e.find("mapping"), std::string::npos) << e;
  e = error_of(write_job("empty.yaml", ""));
  EXPECT_NE(e.find("plan: is required"), std::string::npos) << e;
  e = error_of(fs::path("/nonexistent/job.yaml"));
  EXPECT_NE(e.find("/nonexistent/job.yaml: no such job file"), std::string::npos) << e;
  e = error_of(good, {{"plan.approaches[3].size", "[1, 1]"}});
  EXPECT_NE(e.find("past the end"), std::string::npos) << e;
  e = error_of(good, {{"plan.approaches[0].size", "[1, "}});
  EXPECT_NE(e.find("cannot parse value"), std::string::npos) << e;
}

}  // namespace
}  // namespace nde5d::pipeline
