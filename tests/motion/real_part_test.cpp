// A real part from the shared data set: the REACH demo's car-hood-like
// panel (ros-industrial/reach, Apache-2.0), planned from above, linked and
// certified. Skips when ../shared/data is absent.

#include <gtest/gtest.h>

#include <filesystem>

#include "nde5d/io/mesh_io.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/motion/link.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::motion {
namespace {

namespace fs = std::filesystem;

TEST(RealPart, ReachPanelLinksAndCertifiesClean) {
  const fs::path file = fs::path(NDE5D_SHARED_DATA_DIR) / "meshes/industrial/reach_demo_part.ply";
  if (!fs::exists(file)) GTEST_SKIP() << file << " absent";
  const Mesh part = io::read_mesh(file);
  const auto [lo, hi] = bounding_box(part);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  plan::Approach a;
  a.T_world_approach = plan::look_at_frame(centre + Eigen::Vector3d(0, 0, 1.0), centre,
                                           Eigen::Vector3d::UnitY(), "test");
  a.width_m = 0.6 * (hi.x() - lo.x());
  a.height_m = 0.6 * (hi.y() - lo.y());
  a.resolution = std::array{8, 30};
  plan::PlanOptions po;
  po.standoff_m = 0.005;
  po.approaches = {a};
  const raycast::Scene scene(part);
  const Toolpath planned =
      order::order_rows(plan::plan_toolpath(&part, &scene, po).path, order::RowOrder::zigzag);
  ASSERT_GT(planned.waypoints.size(), 100u);

  const Cell cell(part, {});
  LinkOptions o;
  o.safety.probe = {0.01, 0.15, 0.0};
  o.safety.clearance_m = 0.005;
  o.safety.standoff_m = 0.005;
  Pose home = Pose::Identity();
  home.linear() = planned.waypoints.front().T_world_tool.linear();
  home.translation() = centre + Eigen::Vector3d(0, 0, 0.6);
  o.T_world_home = home;
  const LinkResult linked = link_toolpath(planned, cell, o);
  const Certificate c = check_path(linked.path, cell, o.safety);
  std::string what;
  for (const Violation& v : c.violations) what += to_string(v) + "\n";
  EXPECT_TRUE(c.ok()) << what;
  EXPECT_GE(c.min_clearance.distance_m, o.safety.clearance_m);
  size_t surface = 0;
  for (const Waypoint& w : linked.path.waypoints) surface += w.kind == WaypointKind::surface;
  EXPECT_EQ(c.on_surface, surface);
  // The unlinked plan skims the panel between rows.
  EXPECT_FALSE(check_path(planned, cell, o.safety).ok());
}

}  // namespace
}  // namespace nde5d::motion
