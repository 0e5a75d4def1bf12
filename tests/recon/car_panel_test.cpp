// A curved car-body-like panel (ramps, a 19 mm honeycomb step like the
// thesis' car pieces) lying on a table beside a vice, captured from three
// views at about 0.6 m with D435 noise (~1.4 mm RMS per point there). The
// table and vice are removed automatically by subtracting an empty-scene
// capture, and the reconstruction must beat the single-point noise.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fixtures/shapes.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/depth/virtual_camera.hpp"
#include "nde5d/recon/accuracy.hpp"
#include "nde5d/recon/clean.hpp"
#include "nde5d/recon/isolate.hpp"
#include "nde5d/recon/surface.hpp"

namespace nde5d::recon {
namespace {

// The panel is the shared fixture (tests/fixtures/shapes.hpp).
constexpr double kHalfX = fixtures::CarPanel::half_x_m;
constexpr double kHalfY = fixtures::CarPanel::half_y_m;
Mesh make_panel(int nx, int ny) { return fixtures::car_panel(nx, ny); }
using fixtures::append;

double area(const Mesh& m, int f) { return 0.5 * face_normal_area(m, f).norm(); }

const Eigen::Vector3d kViceLo(0.25, -0.075, 0.0);
const Eigen::Vector3d kViceHi(0.35, 0.075, 0.10);

Mesh make_table() {
  Mesh t = fixtures::plane(1.4, 1.2, 14, 12);
  for (auto& v : t.vertices) v.x() += 0.05;
  return t;
}

std::vector<PointCloud> capture(const Mesh& scene_mesh, const std::vector<Pose>& poses,
                                unsigned seed0) {
  const raycast::Scene scene(scene_mesh);
  const depth::CameraModel camera = depth::d435_848x480();
  std::vector<PointCloud> clouds;
  for (size_t i = 0; i < poses.size(); ++i) {
    const DepthImage frame =
        depth::render_depth(scene, scene_mesh, camera, poses[i], seed0 + static_cast<unsigned>(i));
    clouds.push_back(depth::deproject(frame, camera.intrinsics, poses[i]));
  }
  return clouds;
}

TEST(ReconCarPanel, TableAndViceRemovedAndAveragingBeatsTheNoise) {
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh panel = make_panel(200, 150);
  Mesh empty = make_table();
  append(empty, fixtures::box(kViceLo, kViceHi));
  compute_vertex_normals(empty);
  Mesh full = empty;
  append(full, panel);
  compute_vertex_normals(full);

  // Three views 0.6 m from the panel centre, 1 rad above the table.
  const std::vector<Pose> poses =
      depth::ellipsoid_views(Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d(0.6, 0.6, 0.6), 3, 1.0);
  const std::vector<PointCloud> with_part = capture(full, poses, 11);
  const std::vector<PointCloud> without = capture(empty, poses, 101);

  std::vector<View> subtracted;
  for (size_t i = 0; i < poses.size(); ++i)
    subtracted.push_back({subtract_scene(with_part[i], without[i], 0.004), poses[i].translation()});
  // What the subtraction left of the vice's and the table's edges goes with
  // every cluster but the largest.
  IsolateOptions isolate;
  isolate.planes.enabled = false;
  isolate.clusters.select = ClusterSelect::largest;
  isolate.clusters.eps_m = 0.008;
  std::vector<View> views = isolate_part(subtracted, measure_scale(subtracted), isolate).views;
  for (size_t i = 0; i < views.size(); ++i) {
    views[i].cloud = remove_outliers(views[i].cloud, OutlierOptions{});
    ASSERT_GT(views[i].cloud.points.size(), 10000u) << "view " << i;
  }

  SurfaceOptions options;
  options.voxel_m = 0.002;
  options.normal_radius_m = 0.01;
  options.poisson_depth = 9;
  options.max_distance_m = 0.004;
  options.smoothing = recon::Smoothing::none;
  SurfaceReport report;
  const Mesh mesh = reconstruct_surface(views, options, &report);
  ASSERT_FALSE(mesh.empty());

  // Accuracy and the far-area fraction against the panel only.
  const Accuracy acc = compare(mesh, panel, 100000, 0.010);
  // Completeness over the truth's upward-facing surface.
  Mesh up;
  up.vertices = panel.vertices;
  for (int f = 0; f < static_cast<int>(panel.triangles.size()); ++f) {
    const Eigen::Vector3d n = face_normal_area(panel, f).normalized();
    if (n.z() > 0.5) up.triangles.push_back(panel.triangles[f]);
  }
  const DistanceStats complete = distances_to(sample_surface(up, 100000, 7), mesh);

  // Nothing of the table away from the panel, nothing on the vice.
  double total = 0, table_area = 0, vice_area = 0;
  for (int f = 0; f < static_cast<int>(mesh.triangles.size()); ++f) {
    const auto& t = mesh.triangles[f];
    const Eigen::Vector3d c =
        (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
    const double a = area(mesh, f);
    total += a;
    const bool off_panel = std::abs(c.x()) > kHalfX + 0.01 || std::abs(c.y()) > kHalfY + 0.01;
    if (off_panel && c.z() < 0.006) table_area += a;
    if ((c.array() > (kViceLo.array() - 0.005)).all() &&
        (c.array() < (kViceHi.array() + 0.005)).all())
      vice_area += a;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::printf(
      "car panel: points %zu -> %zu voxel, triangles %zu\n"
      "  accuracy mean %.3f mm p95 %.3f mm max %.2f mm\n"
      "  completeness(up) mean %.3f mm p95 %.3f mm max %.2f mm\n"
      "  far(>10mm) area %.4f %%  table area %.4f %%  vice area %.4f %%  runtime %.1f s\n",
      report.input_points, report.after_voxel, report.triangles, acc.accuracy.mean_m * 1e3,
      acc.accuracy.p95_m * 1e3, acc.accuracy.max_m * 1e3, complete.mean_m * 1e3,
      complete.p95_m * 1e3, complete.max_m * 1e3, acc.area_fraction_far * 100,
      table_area / total * 100, vice_area / total * 100, seconds);
  RecordProperty("accuracy_mean_mm", std::to_string(acc.accuracy.mean_m * 1e3));
  RecordProperty("accuracy_p95_mm", std::to_string(acc.accuracy.p95_m * 1e3));
  RecordProperty("completeness_p95_mm", std::to_string(complete.p95_m * 1e3));
  RecordProperty("far_area_fraction", std::to_string(acc.area_fraction_far));

  EXPECT_LE(acc.accuracy.mean_m, 0.0003);
  EXPECT_LE(acc.accuracy.p95_m, 0.001);
  EXPECT_LE(complete.p95_m, 0.001);
  EXPECT_LT(acc.area_fraction_far, 0.005);
  EXPECT_LT(table_area / total, 0.005);
  EXPECT_EQ(vice_area, 0.0);
}

// The same capture with no empty scene and default options only: the
// supporting plane and the vice must go by themselves.
TEST(ReconCarPanel, DefaultsIsolateThePartWithoutAnEmptyScene) {
  const Mesh panel = make_panel(200, 150);
  Mesh full = make_table();
  append(full, fixtures::box(kViceLo, kViceHi));
  append(full, panel);
  compute_vertex_normals(full);
  const std::vector<Pose> poses =
      depth::ellipsoid_views(Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d(0.6, 0.6, 0.6), 3, 1.0);
  const std::vector<PointCloud> clouds = capture(full, poses, 11);
  std::vector<View> views;
  for (size_t i = 0; i < poses.size(); ++i)
    views.push_back({clouds[i], poses[i].translation(), poses[i].linear().col(2)});
  const DataScale scale = measure_scale(views);
  const Isolation iso = isolate_part(views, scale, {});
  std::printf("scale: spacing %.2f mm coarse %.2f noise %.2f mm; grid %.2f band %.2f eps %.2f\n",
              scale.spacing_m * 1e3, scale.coarse_spacing_m * 1e3, scale.noise_m * 1e3,
              iso.grid_m * 1e3, iso.plane_band_m * 1e3, iso.cluster_eps_m * 1e3);
  for (const PlaneDecision& p : iso.planes)
    std::printf("plane %zu cells %.3f removed %d walls %zu: %s\n", p.cells, p.fraction, p.removed,
                p.wall_cells, p.reason.c_str());
  for (const ClusterDecision& c : iso.clusters)
    if (c.cells > 20)
      std::printf("cluster %zu cells at %.3f %.3f %.3f kept %d: %s\n", c.cells, c.centroid.x(),
                  c.centroid.y(), c.centroid.z(), c.kept, c.reason.c_str());
  SurfaceReport report;
  const Mesh mesh = reconstruct_surface(iso.views, {}, &report, nullptr, &scale);
  std::printf("surface: voxel %.2f mm radius %.2f depth %d trim %.2f mm, %zu triangles\n",
              report.voxel_m * 1e3, report.normal_radius_m * 1e3, report.poisson_depth,
              report.max_distance_m * 1e3, mesh.triangles.size());
  const Accuracy acc = compare(mesh, panel, 100000, 0.010);
  Mesh up;
  up.vertices = panel.vertices;
  for (int f = 0; f < static_cast<int>(panel.triangles.size()); ++f)
    if (face_normal_area(panel, f).normalized().z() > 0.5)
      up.triangles.push_back(panel.triangles[f]);
  const DistanceStats complete = distances_to(sample_surface(up, 100000, 7), mesh);
  std::printf(
      "defaults: accuracy mean %.3f p95 %.3f mm, completeness(up) p95 %.3f mm, far %.3f %%\n",
      acc.accuracy.mean_m * 1e3, acc.accuracy.p95_m * 1e3, complete.p95_m * 1e3,
      acc.area_fraction_far * 100);
  EXPECT_LE(acc.accuracy.mean_m, 0.0003);
  EXPECT_LE(acc.accuracy.p95_m, 0.001);
  EXPECT_LE(complete.p95_m, 0.001);
  EXPECT_LT(acc.area_fraction_far, 0.005);
}

}  // namespace
}  // namespace nde5d::recon
