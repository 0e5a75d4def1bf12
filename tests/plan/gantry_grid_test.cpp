#include <gtest/gtest.h>

#include "nde5d/core/angles.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::plan {
namespace {

Approach gantry(double w, double h, int rows, int cols) {
  Approach a;
  a.mode = ApproachMode::gantry;
  a.T_world_approach.translation() = Eigen::Vector3d(w / 2, h / 2, 0.0);  // corner at the origin
  a.width_m = w;
  a.height_m = h;
  a.resolution = std::array{rows, cols};
  return a;
}

// Algorithms 4.1 and 4.2: delta_zz = rx * ly + lx, delta_ll = rx * ly + (rx - 1) * hypot(sx, ly).
TEST(GantryGrid, ZigzagAndLineByLineLengthsMatchTheThesisFormulas) {
  PlanOptions options;
  options.standoff_m = 0.003;
  options.approaches = {gantry(0.3, 0.5, 7, 12)};
  const PlanResult result = plan_toolpath(nullptr, nullptr, options);
  ASSERT_EQ(result.path.waypoints.size(), 84u);
  const double zz = path_length(order::order_rows(result.path, order::RowOrder::zigzag)).total_m();
  const double ll =
      path_length(order::order_rows(result.path, order::RowOrder::line_by_line)).total_m();
  EXPECT_NEAR(zz, 7 * 0.5 + 0.3, 1e-12);
  EXPECT_NEAR(ll, 7 * 0.5 + 6 * std::hypot(0.05, 0.5), 1e-12);
}

TEST(GantryGrid, ProbePointsDownAtConstantLiftOff) {
  PlanOptions options;
  options.standoff_m = 0.003;
  options.approaches = {gantry(0.3, 0.5, 2, 3)};
  for (const Waypoint& w : plan_toolpath(nullptr, nullptr, options).path.waypoints) {
    EXPECT_NEAR(w.position().z(), 0.003, 1e-15);
    // The thesis' flat-panel pose: R_xyz = (0, 180°, 0) up to the heading about z.
    const Eigen::Vector3d tool_z = w.T_world_tool.linear().col(2);
    EXPECT_LT((tool_z - angles::from_thesis_rxyz({0, M_PI, 0}).col(2)).norm(), 1e-12);
    EXPECT_GE(w.position().x(), -1e-15);
    EXPECT_LE(w.position().x(), 0.3 + 1e-15);
  }
}

}  // namespace
}  // namespace nde5d::plan
