// Reconstruction end to end: 15 virtual D435 frames at 848 x 480 of a curved
// panel on a table, through the filter chain, deprojection, ICP refinement,
// cleaning and Poisson depth 9. Prints each stage's time and the peak memory,
// beside bare Open3D Poisson on the same cloud in the same run.
//
//   build/bench/bench_reconstruct [frames=15]

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/utility/Logging.h>
#include <tbb/info.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "fixtures/shapes.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/depth/filters.hpp"
#include "nde5d/depth/virtual_camera.hpp"
#include "nde5d/recon/clean.hpp"
#include "nde5d/recon/registration.hpp"
#include "nde5d/recon/surface.hpp"
#include "peak_memory.hpp"

namespace {

using namespace nde5d;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A 0.6 m x 0.4 m doubly curved sheet 2 cm above a 1.5 m table.
Mesh scene() {
  Mesh m = fixtures::plane(1.5, 1.5, 10, 10);
  Mesh panel = fixtures::plane(0.6, 0.4, 240, 160);
  for (auto& v : panel.vertices) v.z() = 0.02 + 0.04 * std::cos(3 * v.x()) * std::cos(4 * v.y());
  const int offset = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), panel.vertices.begin(), panel.vertices.end());
  for (const auto& t : panel.triangles)
    m.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  compute_vertex_normals(m);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::stoi(argv[1]) : 15;
  std::printf("hardware threads %u, TBB uses %d; %d frames at 848 x 480\n",
              std::thread::hardware_concurrency(), tbb::info::default_concurrency(), frames);
  const Mesh truth = scene();
  const raycast::Scene rays(truth);
  const depth::CameraModel camera = depth::d435_848x480();
  const auto poses = depth::ellipsoid_views({0, 0, 0.03}, {0.45, 0.45, 0.5}, frames, 0.9);
  std::vector<DepthImage> images;
  for (int i = 0; i < frames; ++i)
    images.push_back(depth::render_depth(rays, truth, camera, poses[static_cast<size_t>(i)],
                                         static_cast<unsigned>(i + 1)));

  const auto t0 = Clock::now();
  std::vector<PointCloud> clouds;
  for (int i = 0; i < frames; ++i) {
    DepthImage img = depth::threshold(images[static_cast<size_t>(i)], {0.2, 1.5});
    const depth::DisparityOptions d{0.05, camera.intrinsics.fx};
    img = depth::disparity_to_depth(depth::spatial(depth::depth_to_disparity(img, d), {}), d,
                                    img.depth_scale);
    clouds.push_back(depth::deproject(img, camera.intrinsics, poses[static_cast<size_t>(i)]));
  }
  const double t_filter = since(t0);

  const auto t1 = Clock::now();
  for (auto& c : clouds) {
    c = recon::voxel_downsample(c, 0.002);
    c = recon::remove_plane(c, {});
    c = recon::remove_outliers(c, {});
  }
  const double t_clean = since(t1);

  const auto t2 = Clock::now();
  std::vector<recon::View> views;
  PointCloud merged;
  for (size_t i = 0; i < clouds.size(); ++i) {
    Pose correction = Pose::Identity();
    // Register against the merged views on a 4 mm grid: the finest ICP scale is 5 mm.
    if (!merged.points.empty())
      correction = recon::refine_icp(recon::voxel_downsample(clouds[i], 0.004),
                                     recon::voxel_downsample(merged, 0.004), Pose::Identity(), {})
                       .T_target_source;
    for (auto& p : clouds[i].points) p = correction * p;
    merged.points.insert(merged.points.end(), clouds[i].points.begin(), clouds[i].points.end());
    views.push_back({clouds[i], (correction * poses[i]).translation()});
  }
  const double t_register = since(t2);

  const auto t3 = Clock::now();
  recon::SurfaceOptions so;
  so.voxel_m = 0.002;
  so.normal_radius_m = 0.01;
  so.poisson_depth = 9;
  so.max_distance_m = 0.005;
  recon::SurfaceReport sr;
  const Mesh mesh = recon::reconstruct_surface(views, so, &sr);
  const double t_surface = since(t3);
  const double total = since(t0);
  const double peak = bench::peak_rss_gib();

  std::printf("filters + deprojection %7.2f s\n", t_filter);
  std::printf("cleaning               %7.2f s\n", t_clean);
  std::printf("registration (ICP)     %7.2f s\n", t_register);
  std::printf("surface (Poisson 9)    %7.2f s  (%zu points in, %zu triangles out)\n", t_surface,
              sr.after_outliers, mesh.triangles.size());
  std::printf("end to end             %7.2f s  (target <= 60 s)\n", total);
  std::printf("peak RSS               %7.2f GiB (target <= 4 GB)\n", peak);

  // Reference: bare Open3D Poisson at the same depth on the same merged cloud.
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  open3d::geometry::PointCloud pcd;
  pcd.points_ = merged.points;
  auto down = pcd.VoxelDownSample(0.002);
  down->EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(0.01, 30));
  down->OrientNormalsToAlignWithDirection({0, 0, 1});
  const auto t4 = Clock::now();
  auto poisson = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(*down, 9);
  std::printf(
      "reference: bare Open3D Poisson depth 9 on the same cloud %.2f s (%zu triangles); "
      "our surface stage / bare = %.2fx\n",
      since(t4), std::get<0>(poisson)->triangles_.size(), t_surface / since(t4));
  return 0;
}
