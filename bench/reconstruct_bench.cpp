// `nde5d reconstruct` end to end with default options, through the same
// entry point as the CLI (capture folder in, mesh out): a curved panel on a
// table beside a vice (tests/fixtures/scenes.hpp) seen by 3 D435 views at
// 1280 x 720 and by 15 views at 848 x 480. Prints each stage's time and the
// peak memory, beside bare Open3D Poisson on the same cloud at the same
// depth in the same run.
//
//   build/bench/bench_reconstruct

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/PointCloudIO.h>
#include <open3d/utility/Logging.h>
#include <tbb/info.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "fixtures/scenes.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/raycast/scene.hpp"
#include "peak_memory.hpp"

namespace {

using namespace nde5d;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void run(const char* label, fixtures::Scene scene, const depth::CameraModel& camera,
         double target_s) {
  // Re-render at the camera asked for, from the same true poses.
  scene.camera = camera;
  const raycast::Scene rays(scene.all);
  for (size_t v = 0; v < scene.frames.size(); ++v)
    scene.frames[v] = depth::render_depth(rays, scene.all, camera, scene.true_poses[v],
                                          static_cast<unsigned>(v + 1));
  const fs::path dir = fs::temp_directory_path() / "nde5d_bench_reconstruct";
  fs::remove_all(dir);
  fixtures::write_capture(scene, dir / "capture");
  pipeline::ReconstructJob job;
  job.capture = dir / "capture";
  bench::reset_peak_rss();
  const auto t0 = Clock::now();
  const pipeline::ReconstructSummary s = pipeline::run_reconstruct(job, dir / "out");
  const double total = since(t0);
  const double peak = bench::peak_rss_gib();
  std::ifstream in(dir / "out" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& t = report["timings"];
  const nlohmann::json& surface = report["surface"];
  std::printf("%s: %zu views of %d x %d, %zu points kept, %zu triangles\n", label,
              scene.frames.size(), camera.intrinsics.width, camera.intrinsics.height, s.points,
              s.mesh.triangles.size());
  std::printf("  measured spacing %.2f mm, noise %.2f mm; isolation grid %.2f mm, voxel %.2f mm\n",
              1e3 * report["scale"]["spacing_m"].get<double>(),
              1e3 * report["scale"]["noise_m"].get<double>(),
              1e3 * report["isolation"]["grid_m"].get<double>(),
              1e3 * surface["voxel_m"].get<double>());
  for (const char* stage : {"load_and_filter", "isolate", "register", "surface"})
    if (t.contains(stage)) std::printf("  %-16s %7.2f s\n", stage, t[stage].get<double>());
  std::printf(
      "  end to end       %7.2f s  (target <= %.0f s), peak RSS %.2f GiB (target <= 4 GB)\n", total,
      target_s, peak);

  // Reference: bare Open3D Poisson at our depth on our cloud, voxel and normals.
  open3d::geometry::PointCloud cloud;
  open3d::io::ReadPointCloud((dir / "out" / "cloud.ply").string(), cloud);
  auto down = cloud.VoxelDownSample(surface["voxel_m"].get<double>());
  down->EstimateNormals(
      open3d::geometry::KDTreeSearchParamHybrid(surface["normal_radius_m"].get<double>(), 30));
  down->OrientNormalsToAlignWithDirection({0, 0, 1});
  const auto t1 = Clock::now();
  const auto poisson = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
      *down, static_cast<size_t>(surface["poisson_depth"].get<int>()));
  const double bare = since(t1);
  std::printf(
      "  reference: bare Open3D Poisson depth %d on the same %zu points %.2f s (%zu triangles); "
      "our surface stage / bare = %.2fx\n",
      surface["poisson_depth"].get<int>(), down->points_.size(), bare,
      std::get<0>(poisson)->triangles_.size(), t["surface"].get<double>() / bare);
  fs::remove_all(dir);
}

}  // namespace

int main() {
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  std::printf("hardware threads %u, TBB uses %d; default options\n",
              std::thread::hardware_concurrency(), tbb::info::default_concurrency());
  fixtures::SceneSpec spec;
  spec.shape = fixtures::PartShape::curved_panel;
  spec.vice = true;
  spec.distance_lo_m = 0.5;
  spec.distance_hi_m = 0.8;
  spec.seed = 11;
  spec.views = 3;
  depth::CameraModel hd = depth::d435_848x480();
  hd.intrinsics = {1280, 720, 640.0, 640.0, 639.5, 359.5};
  hd.flying_pixel_rate = 0.3;
  run("3 views at 1280 x 720", fixtures::make_scene(spec), hd, 20);
  spec.views = 15;
  const fixtures::Scene fifteen = fixtures::make_scene(spec);
  run("15 views at 848 x 480", fifteen, fifteen.camera, 60);
  return 0;
}
