// Real depth frames from the shared data set (skipped when ../shared is
// absent) go through `nde5d reconstruct`'s chain without error, and the
// report says what each step kept.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nde5d/pipeline/reconstruct_stage.hpp"

namespace nde5d::pipeline {
namespace {

namespace fs = std::filesystem;

const fs::path kDepth = fs::path(NDE5D_SHARED_DATA_DIR) / "depth";

nlohmann::json reconstruct(const std::string& name, const std::string& capture_yaml) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("nde5d_real_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir / "capture");
  std::ofstream(dir / "capture" / "capture.yaml") << capture_yaml;
  ReconstructJob job;
  job.capture = dir / "capture";
  job.threshold = depth::ThresholdOptions{0.2, 4.0};
  job.spatial = depth::SpatialOptions{};
  job.outliers = recon::OutlierOptions{};
  job.surface.voxel_m = 0.01;
  job.surface.normal_radius_m = 0.04;
  job.surface.poisson_depth = 8;
  job.surface.max_distance_m = 0.03;
  const ReconstructSummary s = run_reconstruct(job, dir / "out");
  EXPECT_GT(s.mesh.triangles.size(), 1000u) << name;
  std::ifstream in(dir / "out" / "report.json");
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str());
}

// cloud.ply carries a colour per point.
void expect_colored_cloud(const std::string& name) {
  const fs::path ply =
      fs::path(::testing::TempDir()) / ("nde5d_real_" + name) / "out" / "cloud.ply";
  std::ifstream in(ply, std::ios::binary);
  std::string line, header;
  while (std::getline(in, line) && line != "end_header") header += line + "\n";
  EXPECT_NE(header.find("property uchar red"), std::string::npos) << header;
  EXPECT_NE(header.find("property uchar blue"), std::string::npos) << header;
}

TEST(ReconstructRealData, RealSenseD435Frame) {
  const fs::path d = kDepth / "realsense_d435_graspnet";
  if (!fs::exists(d / "depth.png")) GTEST_SKIP() << d << " absent";
  const auto report = reconstruct(
      "d435", "intrinsics: " + (d / "intrinsics.json").string() +
                  "\ndepth_scale: 1000\nframes:\n  - depth: " + (d / "depth.png").string() +
                  "\n    color: " + (d / "color.png").string() + "\n");
  EXPECT_EQ(report["views_used"], 1);
  EXPECT_EQ(report["colors"], "from the colour frames");
  expect_colored_cloud("d435");
  EXPECT_GT(report["cleaning"][0]["deprojected"].get<int>(), 500000);  // of 921,600 pixels
  EXPECT_GT(report["surface"]["triangles"].get<int>(), 1000);
}

// The same frame with nothing but the capture, as a new user runs it: every
// plane and cluster decision has its reason, and the voxel grows to keep
// Poisson's input within max_points. (The table is not removed yet: a real
// D435's depth bows by millimetres across it, more than the noise band, and
// the plane search splits it into strips each "with something beneath";
// docs/reconstruction.md.)
TEST(ReconstructRealData, RealSenseD435FrameWithTheDefaults) {
  const fs::path d = kDepth / "realsense_d435_graspnet";
  if (!fs::exists(d / "depth.png")) GTEST_SKIP() << d << " absent";
  const fs::path dir = fs::path(::testing::TempDir()) / "nde5d_real_d435_defaults";
  fs::remove_all(dir);
  fs::create_directories(dir / "capture");
  std::ofstream(dir / "capture" / "capture.yaml")
      << "intrinsics: " << (d / "intrinsics.json").string()
      << "\ndepth_scale: 1000\nframes:\n  - depth: " << (d / "depth.png").string() << "\n";
  ReconstructJob job;
  job.capture = dir / "capture";
  const ReconstructSummary s = run_reconstruct(job, dir / "out");
  std::ifstream in(dir / "out" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& planes = report["isolation"]["planes"];
  ASSERT_FALSE(planes.empty());
  EXPECT_GT(planes[0]["fraction"].get<double>(), 0.2);  // the table fills the lower image
  for (const auto& p : planes) EXPECT_FALSE(p["reason"].get<std::string>().empty());
  const nlohmann::json& clusters = report["isolation"]["clusters"];
  ASSERT_FALSE(clusters.empty());
  EXPECT_TRUE(clusters[0]["kept"].get<bool>()) << clusters[0]["reason"];
  for (const auto& c : clusters) EXPECT_FALSE(c["reason"].get<std::string>().empty());
  EXPECT_GT(s.points, report["isolation"]["points"]["in"].get<size_t>() / 2);
  EXPECT_TRUE(report["surface"]["voxel_grown_to_max_points"].get<bool>());
  EXPECT_GT(s.mesh.triangles.size(), 10000u);
  EXPECT_LE(report["surface"]["after_voxel"].get<size_t>(), 2 * recon::SurfaceOptions{}.max_points);
}

// Two of the Redwood frames with their poses from trajectory.log (camera to
// world), registered by ICP on top.
TEST(ReconstructRealData, RedwoodFramesWithTrajectory) {
  const fs::path d = kDepth / "redwood_livingroom1_synthetic";
  if (!fs::exists(d / "trajectory.log")) GTEST_SKIP() << d << " absent";
  std::ifstream log(d / "trajectory.log");
  std::string yaml =
      "intrinsics: " + (d / "intrinsics.json").string() + "\ndepth_scale: 1000\nframes:\n";
  for (int frame = 0; frame < 2; ++frame) {
    int a = 0, b = 0, c = 0;
    log >> a >> b >> c;
    std::ostringstream m;
    m.precision(17);  // the pose check wants a rotation orthonormal to 1e-6
    for (int k = 0; k < 16; ++k) {
      double x = 0;
      log >> x;
      m << (k ? ", " : "") << x;
    }
    const std::string id = "0000" + std::to_string(frame);
    yaml += "  - depth: " + (d / "depth" / (id + ".png")).string() +
            "\n    color: " + (d / "color" / (id + ".jpg")).string() + "\n    T_world_camera: [" +
            m.str() + "]\n";
  }
  const auto report = reconstruct("redwood", yaml);
  EXPECT_EQ(report["views_used"], 2);
  // The larger view is the model's first; the other is registered onto it.
  double fitness = 0;
  for (const auto& r : report["registration"])
    if (r.contains("fitness")) fitness = r["fitness"].get<double>();
  EXPECT_GT(fitness, 0.5);
  EXPECT_EQ(report["colors"], "from the colour frames");
  expect_colored_cloud("redwood");
}

}  // namespace
}  // namespace nde5d::pipeline
