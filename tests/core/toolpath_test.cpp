#include "nde5d/core/toolpath.hpp"

#include <gtest/gtest.h>

#include "nde5d/core/error.hpp"

namespace nde5d {
namespace {

Waypoint at(double x, double y, WaypointKind kind, int segment, int row) {
  Waypoint w;
  w.T_world_tool.translation() = Eigen::Vector3d(x, y, 0);
  w.kind = kind;
  w.segment = segment;
  w.row = row;
  return w;
}

TEST(CoreToolpath, PathLengthSplitsScanningFromTransit) {
  Toolpath p;
  p.waypoints = {at(0, 0, WaypointKind::home, 0, 0),    at(0, 1, WaypointKind::surface, 0, 0),
                 at(0, 2, WaypointKind::surface, 0, 0), at(1, 2, WaypointKind::surface, 0, 1),
                 at(1, 5, WaypointKind::surface, 0, 1), at(1, 6, WaypointKind::surface, 1, 1),
                 at(1, 6, WaypointKind::retract, 1, 1)};
  const PathLength l = path_length(p);
  EXPECT_DOUBLE_EQ(l.surface_m, 1.0 + 3.0);
  EXPECT_DOUBLE_EQ(l.transit_m, 1.0 + 1.0 + 1.0 + 0.0);
  EXPECT_DOUBLE_EQ(l.total_m(), 7.0);
  EXPECT_DOUBLE_EQ(path_length(Toolpath{}).total_m(), 0.0);
}

TEST(CoreToolpath, KindNamesRoundTrip) {
  for (WaypointKind k : {WaypointKind::surface, WaypointKind::approach, WaypointKind::retract,
                         WaypointKind::transit, WaypointKind::home})
    EXPECT_EQ(waypoint_kind_from_string(to_string(k)), k);
  EXPECT_THROW(waypoint_kind_from_string("hover"), InputError);
}

}  // namespace
}  // namespace nde5d
