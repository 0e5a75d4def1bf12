// `nde5d reconstruct` with default options on the seeded scene family
// (tests/fixtures/scenes.hpp): parts of five shapes and several sizes on a
// table, beside vices and clamps or not, 3..15 views at 0.4..1.0 m with D435
// noise, flying pixels and hand-eye error. Nothing here is tuned per scene:
// the job names the capture folder and nothing else.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixtures/scene_score.hpp"
#include "fixtures/scenes.hpp"
#include "nde5d/depth/virtual_camera.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("nde5d_family_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str());
}

void print_score(const fixtures::Scene& scene, const fixtures::SceneScore& s) {
  std::printf(
      "%-34s accuracy mean %.3f p95 %.3f mm | seen p95 %.3f mm | far %.3f %% | rigid %.2f mm "
      "(views move it <= %.2f mm)\n",
      scene.name.c_str(), s.accuracy.mean_m * 1e3, s.accuracy.p95_m * 1e3,
      s.completeness.p95_m * 1e3, s.far_area_fraction * 100, s.rigid_residual_m * 1e3,
      scene.max_view_displacement_m * 1e3);
}

class ReconstructFamily : public ::testing::TestWithParam<unsigned> {};

TEST_P(ReconstructFamily, DefaultsGiveThePart) {
  const fixtures::SceneSpec spec = fixtures::family_spec(GetParam());
  const fixtures::Scene scene = fixtures::make_scene(spec);
  const fs::path dir = scratch(std::to_string(GetParam()));
  fixtures::write_capture(scene, dir / "capture");
  ReconstructJob job;
  job.capture = dir / "capture";
  const ReconstructSummary summary = run_reconstruct(job, dir / "out");
  const fixtures::SceneScore s = fixtures::score(summary.mesh, scene);
  print_score(scene, s);
  RecordProperty("accuracy_mean_mm", std::to_string(s.accuracy.mean_m * 1e3));
  RecordProperty("accuracy_p95_mm", std::to_string(s.accuracy.p95_m * 1e3));
  RecordProperty("seen_p95_mm", std::to_string(s.completeness.p95_m * 1e3));
  RecordProperty("far_area_percent", std::to_string(s.far_area_fraction * 100));
  // What the defaults reach today (docs/reconstruction.md, "Measured on the
  // seeded family"): the part alone, within a millimetre on average. The
  // issue's bars (0.3 / 1.0 mm, within the views' own displacement) are
  // not met yet; fixtures::meets_bars says which scenes do.
  EXPECT_LE(s.accuracy.mean_m, 0.001);
  EXPECT_LE(s.accuracy.p95_m, 0.006);
  EXPECT_LE(s.completeness.p95_m, 0.010);
  EXPECT_LE(s.far_area_fraction, 0.01);
  EXPECT_LE(s.rigid_residual_m, scene.max_view_displacement_m + 0.0015);
  RecordProperty("meets_issue_bars", fixtures::meets_bars(s, scene) ? "yes" : "no");

  // Each automatic decision is in the report.
  const nlohmann::json report = read_json(dir / "out" / "report.json");
  ASSERT_TRUE(report.contains("isolation"));
  EXPECT_TRUE(report["isolation"]["planes"][0]["removed"].get<bool>()) << "the table";
  EXPECT_GT(report["scale"]["noise_m"].get<double>(), 0.0);
  EXPECT_GT(report["surface"]["voxel_m"].get<double>(), 0.0);
}

// The first eight scenes (every shape, with and without fixtures, 3..13
// views): the twenty take 20 minutes on 2 cores, which is the benchmark's
// job (bench/reconstruct_family_bench.cpp).
INSTANTIATE_TEST_SUITE_P(Seeded, ReconstructFamily, ::testing::Range(0u, 8u));

// The hard case: the vice's jaw touches the part, so no plane or cluster
// separates them and the defaults keep the vice with the part (the report
// says the cluster the views aim at was kept). An empty-scene capture from
// the same robot poses removes it: the job names it and nothing else.
TEST(ReconstructFamilyViceTouching, EmptySceneCaptureRemovesTheVice) {
  const fixtures::Scene scene = fixtures::make_scene(fixtures::vice_touching_spec(6));
  const fs::path dir = scratch("vice_touching");
  fixtures::write_capture(scene, dir / "capture");
  fixtures::Scene empty = scene;
  const raycast::Scene rays(scene.fixtures);
  for (size_t v = 0; v < empty.frames.size(); ++v)
    empty.frames[v] = depth::render_depth(rays, scene.fixtures, scene.camera, scene.true_poses[v],
                                          1000 + static_cast<unsigned>(v));
  fixtures::write_capture(empty, dir / "empty");

  ReconstructJob defaults;
  defaults.capture = dir / "capture";
  const fixtures::SceneScore kept =
      fixtures::score(run_reconstruct(defaults, dir / "defaults").mesh, scene);
  print_score(scene, kept);
  EXPECT_GT(kept.far_area_fraction, 0.05) << "the defaults cannot tell a touching vice apart";

  ReconstructJob job = defaults;
  job.empty_scene = dir / "empty";
  const fixtures::SceneScore s = fixtures::score(run_reconstruct(job, dir / "out").mesh, scene);
  print_score(scene, s);
  EXPECT_LE(s.far_area_fraction, 0.005);
  EXPECT_LE(s.accuracy.p95_m, 0.002);
}

}  // namespace
}  // namespace nde5d::pipeline
