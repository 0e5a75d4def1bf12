#include "nde5d/order/raster_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "nde5d/core/error.hpp"

namespace nde5d::order {
namespace {

// A rows x cols gantry-like grid with spacing 1 m, shuffled, with some holes.
Toolpath shuffled_grid(int segments, int rows, int cols, unsigned seed) {
  Toolpath p;
  for (int s = 0; s < segments; ++s)
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        if ((r * 7 + c * 3 + s) % 11 == 0) continue;  // a missed ray
        Waypoint w;
        w.segment = s;
        w.row = r;
        w.col = c;
        w.T_world_tool.translation() = Eigen::Vector3d(r, c, 10.0 * s);
        p.waypoints.push_back(w);
      }
  std::shuffle(p.waypoints.begin(), p.waypoints.end(), std::mt19937(seed));
  return p;
}

bool same_set(const Toolpath& a, const Toolpath& b) {
  auto key = [](const Waypoint& w) { return std::tuple(w.segment, w.row, w.col); };
  std::vector<std::tuple<int, int, int>> ka, kb;
  for (const auto& w : a.waypoints) ka.push_back(key(w));
  for (const auto& w : b.waypoints) kb.push_back(key(w));
  std::sort(ka.begin(), ka.end());
  std::sort(kb.begin(), kb.end());
  return ka == kb;
}

TEST(RasterOrder, IsAPermutationAndIdempotent) {
  const Toolpath in = shuffled_grid(2, 6, 9, 3);
  for (RowOrder order : {RowOrder::zigzag, RowOrder::line_by_line}) {
    const Toolpath once = order_rows(in, order);
    EXPECT_TRUE(same_set(in, once));
    const Toolpath twice = order_rows(once, order);
    ASSERT_EQ(once.waypoints.size(), twice.waypoints.size());
    for (size_t i = 0; i < once.waypoints.size(); ++i)
      EXPECT_EQ(once.waypoints[i].col, twice.waypoints[i].col) << i;
  }
}

TEST(RasterOrder, ZigzagAlternatesRowsAndIsNeverLongerThanLineByLine) {
  const Toolpath in = shuffled_grid(1, 5, 8, 1);
  const Toolpath zz = order_rows(in, RowOrder::zigzag);
  const Toolpath ll = order_rows(in, RowOrder::line_by_line);
  int prev_row = -1;
  int k = -1;
  for (size_t i = 1; i < zz.waypoints.size(); ++i) {
    const Waypoint& a = zz.waypoints[i - 1];
    const Waypoint& b = zz.waypoints[i];
    if (a.row != prev_row) {
      prev_row = a.row;
      ++k;
    }
    if (a.row == b.row) {
      EXPECT_EQ(b.col > a.col, k % 2 == 0) << i;
    }
  }
  EXPECT_LT(path_length(zz).total_m(), path_length(ll).total_m());
  EXPECT_DOUBLE_EQ(path_length(zz).surface_m, path_length(ll).surface_m);
}

TEST(RasterOrder, FullGridZigzagLengthIsRowsTimesLengthPlusWidth) {
  Toolpath p;
  for (int r = 0; r < 11; ++r)
    for (int c = 0; c < 30; ++c) {
      Waypoint w;
      w.row = r;
      w.col = c;
      w.T_world_tool.translation() = Eigen::Vector3d(0.2 * r, 2.0 * c / 29, 0);
      p.waypoints.push_back(w);
    }
  EXPECT_NEAR(path_length(order_rows(p, RowOrder::zigzag)).total_m(), 24.0, 1e-12);
  // Line by line: 11 rows plus 10 diagonal returns (thesis §4.1.2.1).
  EXPECT_NEAR(path_length(order_rows(p, RowOrder::line_by_line)).total_m(),
              22.0 + 10 * std::hypot(0.2, 2.0), 1e-12);
}

TEST(RasterOrder, RefusesNonSurfaceWaypointsAndUnknownNames) {
  Toolpath p;
  p.waypoints.resize(2);
  p.waypoints[1].kind = WaypointKind::home;
  EXPECT_THROW(order_rows(p, RowOrder::zigzag), InputError);
  EXPECT_THROW(row_order_from_string("spiral"), InputError);
  EXPECT_EQ(row_order_from_string("line_by_line"), RowOrder::line_by_line);
}

}  // namespace
}  // namespace nde5d::order
