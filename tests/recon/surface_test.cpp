// The thesis' reconstructed-panel experiment (§5), simulated end to end:
// capture a 2 m x 2 m panel with the virtual D435, reconstruct it, and plan
// 11 rows over 1.9 m x 1.9 m. The ideal path is 11 x 1.9 + 10 x 0.19 = 22.8 m;
// the original hand-driven pipeline reported 21.696 m (-4.9 %).

#include "nde5d/recon/surface.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/depth/virtual_camera.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::recon {
namespace {

std::vector<View> capture(const Mesh& truth, const std::vector<Pose>& poses) {
  const raycast::Scene scene(truth);
  const depth::CameraModel camera = depth::d435_848x480();
  std::vector<View> views;
  for (size_t i = 0; i < poses.size(); ++i) {
    const DepthImage frame =
        depth::render_depth(scene, truth, camera, poses[i], static_cast<unsigned>(i + 1));
    views.push_back({depth::deproject(frame, camera.intrinsics, poses[i]), poses[i].translation()});
  }
  return views;
}

TEST(ReconSurface, ReconstructedFlatPanelPlansThe22Point8MetrePath) {
  const Mesh truth = fixtures::plane(2.0, 2.0, 20, 20);
  // Three views 1.3 m above the panel along its length, looking down.
  std::vector<Pose> poses;
  for (const double x : {-0.6, 0.0, 0.6}) {
    Pose T = Pose::Identity();
    T.linear().col(0) = Eigen::Vector3d::UnitY();
    T.linear().col(1) = Eigen::Vector3d::UnitX();
    T.linear().col(2) = -Eigen::Vector3d::UnitZ();
    T.translation() = Eigen::Vector3d(x, 0, 1.3);
    poses.push_back(T);
  }
  SurfaceOptions options;
  options.voxel_m = 0.01;
  options.normal_radius_m = 0.04;
  options.poisson_depth = 8;
  options.max_distance_m = 0.03;
  SurfaceReport report;
  const Mesh mesh = reconstruct_surface(capture(truth, poses), options, &report);
  EXPECT_GT(report.input_points, 500000u);
  EXPECT_GT(report.triangles, 1000u);
  // The reconstruction sits on the panel: at 1.3 m one depth reading is off
  // by ~6.4 mm RMS; the surface, which averages many, is far closer. The
  // border, where Poisson has data on one side only, strays most.
  std::vector<double> err;
  for (const auto& v : mesh.vertices) err.push_back(std::abs(v.z()));
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.001);         // measured 0.5 mm
  EXPECT_LT(err[err.size() * 95 / 100], 0.005);  // measured 3.5 mm
  EXPECT_LT(err.back(), 0.03);

  const raycast::Scene scene(mesh);
  plan::PlanOptions plan;
  plan::Approach a;
  a.T_world_approach = plan::look_at_frame({0, 0, 1}, {0, 0, 0}, {0, 1, 0}, "test");
  a.width_m = a.height_m = 1.9;
  a.resolution = std::array{11, 30};
  plan.approaches = {a};
  const plan::PlanResult result = plan::plan_toolpath(&mesh, &scene, plan);
  EXPECT_EQ(result.approaches[0].hits, 330);
  const double length =
      path_length(order::order_rows(result.path, order::RowOrder::zigzag)).total_m();
  EXPECT_NEAR(length, 22.8, 0.005 * 22.8) << "path " << length << " m";
  RecordProperty("path_m", std::to_string(length));
}

// A noisy ball of radius 0.1 m seen from six sides, plus a small blob
// 0.3 m away: the clean-up steps after Poisson, each checked by what it must do.
std::vector<View> ball_with_island(int ball_points = 60000) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto sample = [&](double radius, const Eigen::Vector3d& centre, int n) {
    std::vector<Eigen::Vector3d> points;
    while (static_cast<int>(points.size()) < n) {
      const Eigen::Vector3d d(u(rng), u(rng), u(rng));
      if (d.norm() < 0.1 || d.norm() > 1) continue;
      points.push_back(centre + d.normalized() * (radius + noise(rng)));
    }
    return points;
  };
  const std::vector<Eigen::Vector3d> ball = sample(0.1, Eigen::Vector3d::Zero(), ball_points);
  std::vector<View> views;
  for (int axis = 0; axis < 3; ++axis)
    for (const double sign : {-1.0, 1.0}) {
      const Eigen::Vector3d dir = sign * Eigen::Vector3d::Unit(axis);
      View v;
      v.camera_position = 0.5 * dir;
      for (const auto& p : ball)
        if (p.normalized().dot(dir) > 0.4) v.cloud.points.push_back(p);
      views.push_back(v);
    }
  View island;
  island.camera_position = {0.8, 0, 0};
  island.cloud.points = sample(0.006, {0.3, 0, 0}, 400);
  views.push_back(island);
  return views;
}

SurfaceOptions ball_options() {
  SurfaceOptions o;
  o.voxel_m = 0.003;
  o.normal_radius_m = 0.012;
  o.poisson_depth = 7;
  o.max_distance_m = 0.006;
  o.density_quantile = 0.0;
  o.min_component_fraction = 0.0;
  return o;
}

double radius_rms(const Mesh& mesh) {
  double sum = 0;
  for (const auto& v : mesh.vertices) sum += (v.norm() - 0.1) * (v.norm() - 0.1);
  return std::sqrt(sum / static_cast<double>(mesh.vertices.size()));
}

TEST(ReconSurface, SmallComponentsAreRemoved) {
  const std::vector<View> views = ball_with_island();
  SurfaceReport kept, removed;
  SurfaceOptions o = ball_options();
  const Mesh with_island = reconstruct_surface(views, o, &kept);
  o.min_component_fraction = 0.05;
  const Mesh without = reconstruct_surface(views, o, &removed);
  const auto far = [](const Mesh& m) {
    return std::count_if(m.vertices.begin(), m.vertices.end(),
                         [](const Eigen::Vector3d& v) { return v.norm() > 0.2; });
  };
  EXPECT_GT(far(with_island), 0);
  EXPECT_EQ(far(without), 0);
  EXPECT_GE(removed.components_removed, 1u);
  EXPECT_EQ(kept.components_removed, 0u);
  EXPECT_EQ(removed.triangles + removed.component_triangles_removed, kept.triangles);
}

// Mean distance of a vertex from the centroid of its neighbours: the
// high-frequency roughness smoothing must remove.
double roughness(const Mesh& mesh) {
  std::vector<Eigen::Vector3d> sum(mesh.vertices.size(), Eigen::Vector3d::Zero());
  std::vector<int> count(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      sum[t[k]] += mesh.vertices[t[(k + 1) % 3]] + mesh.vertices[t[(k + 2) % 3]];
      count[t[k]] += 2;
    }
  double total = 0;
  for (size_t i = 0; i < sum.size(); ++i)
    total += (mesh.vertices[i] - sum[i] / std::max(count[i], 1)).norm();
  return total / static_cast<double>(sum.size());
}

double mean_radius(const Mesh& mesh) {
  double sum = 0;
  for (const auto& v : mesh.vertices) sum += v.norm();
  return sum / static_cast<double>(mesh.vertices.size());
}

TEST(ReconSurface, SmoothingRemovesRoughnessTaubinKeepsTheSize) {
  std::vector<View> views = ball_with_island(20000);
  views.pop_back();  // no island: a tight octree, fine enough to follow the noise
  SurfaceOptions o = ball_options();
  o.voxel_m = 0.0;
  o.poisson_depth = 8;
  const Mesh raw = reconstruct_surface(views, o);
  o.smoothing_iterations = 10;
  o.smoothing = Smoothing::taubin;
  const Mesh taubin = reconstruct_surface(views, o);
  o.smoothing = Smoothing::laplacian;
  const Mesh laplacian = reconstruct_surface(views, o);
  // Measured: Taubin 0.81x, Laplacian 0.44x the raw roughness (0.52 mm).
  EXPECT_LT(roughness(taubin), 0.9 * roughness(raw));
  EXPECT_LT(roughness(laplacian), 0.6 * roughness(raw));
  // Taubin's negative step undoes the shrinking; Laplacian's does not.
  EXPECT_NEAR(mean_radius(taubin), mean_radius(raw), 1e-4);
  EXPECT_LT(mean_radius(laplacian), mean_radius(taubin));
  EXPECT_LT(radius_rms(taubin), 0.001);
}

TEST(ReconSurface, SubdivisionAndDecimationMeetTheirCounts) {
  const std::vector<View> views = ball_with_island();
  SurfaceOptions o = ball_options();
  o.min_component_fraction = 0.05;
  SurfaceReport base, fine, budget;
  reconstruct_surface(views, o, &base);
  o.subdivide_iterations = 1;
  const Mesh subdivided = reconstruct_surface(views, o, &fine);
  EXPECT_EQ(fine.triangles, 4 * base.triangles);
  EXPECT_LT(radius_rms(subdivided), 0.002);
  o.subdivide_iterations = 0;
  o.max_triangles = base.triangles / 4;
  const Mesh decimated = reconstruct_surface(views, o, &budget);
  EXPECT_LE(budget.triangles, o.max_triangles);
  EXPECT_GT(budget.triangles, o.max_triangles * 9 / 10);
  EXPECT_EQ(budget.triangles_before_decimation, base.triangles);
  // Quadric decimation keeps the shape: every vertex still on the ball.
  for (const auto& v : decimated.vertices) ASSERT_NEAR(v.norm(), 0.1, 0.004);
}

TEST(ReconSurface, RefusesTooFewPoints) {
  View v;
  v.cloud.points = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(reconstruct_surface({v}, {}), InputError);
}

// A noisy plane, dense on one half and seen at a grazing angle on the other
// (rows 5x apart), beside a silhouette's flying pixels: one per image row
// (1.5 mm apart along the edge), each somewhere between the edge and a
// background 5 cm below. The plane stays whole, the flying pixels go.
TEST(ReconSurfaceOutliers, SparseSurfaceStaysFlyingPixelsGo) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.0005);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> points, normals;
  for (int j = 0; j < 100; ++j)  // the dense half first
    for (int i = 0; i < 100; ++i) {
      const double y = j < 50 ? j * 0.001 : 0.05 + (j - 50) * 0.005;
      points.emplace_back(i * 0.001, y, noise(rng));
      normals.emplace_back(Eigen::Vector3d(noise(rng), noise(rng), 1.0));
    }
  const size_t surface = points.size();
  for (int i = 0; i < 2000; ++i) {  // facing the plane's way: the worst case
    points.emplace_back(i * 0.0015, 0.3, 0.005 + 0.045 * unit(rng));
    normals.emplace_back(Eigen::Vector3d::UnitZ());
  }
  const std::vector<bool> keep = supported_points(points, normals, 20, 5, 0.002);
  const auto kept = [&](size_t from, size_t to) {
    return static_cast<double>(std::count(keep.begin() + static_cast<long>(from),
                                          keep.begin() + static_cast<long>(to), true)) /
           static_cast<double>(to - from);
  };
  EXPECT_GT(kept(0, surface / 2), 0.99);
  EXPECT_GT(kept(surface / 2, surface), 0.99);
  EXPECT_LT(kept(surface, points.size()), 0.2);
  EXPECT_EQ(supported_points(points, normals, 0, 5, 0.002), std::vector<bool>(points.size(), true));
  normals.pop_back();
  EXPECT_THROW((void)supported_points(points, normals, 20, 5, 0.002), InputError);
}

}  // namespace
}  // namespace nde5d::recon
