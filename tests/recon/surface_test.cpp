// The thesis' reconstructed-panel experiment (§5), simulated end to end:
// capture a 2 m x 2 m panel with the virtual D435, reconstruct it, and plan
// 11 rows over 1.9 m x 1.9 m. The ideal path is 11 x 1.9 + 10 x 0.19 = 22.8 m;
// the original hand-driven pipeline reported 21.696 m (-4.9 %).

#include "nde5d/recon/surface.hpp"

#include <gtest/gtest.h>

#include <algorithm>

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

TEST(ReconSurface, RefusesTooFewPoints) {
  View v;
  v.cloud.points = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(reconstruct_surface({v}, {}), InputError);
}

}  // namespace
}  // namespace nde5d::recon
