#pragma once
// Waypoints and toolpaths (docs/architecture.md, "Core types and frames").

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/enum_names.hpp"

namespace nde5d {

/// No robot cell is larger: a coordinate beyond this (m) is bad input,
/// not a place (a CSV of 1e300 would otherwise reach a ray caster).
inline constexpr double kMaxCoordinate_m = 1000.0;

/// A rigid transform named by its frames at the use site: `T_world_tool`.
using Pose = Eigen::Isometry3d;

/// What a waypoint is for. Only `surface` waypoints record NDE data.
enum class WaypointKind { surface, approach, retract, transit, home };

std::string_view to_string(WaypointKind kind);
/// Throws InputError on an unknown name.
WaypointKind waypoint_kind_from_string(std::string_view name);

/// One target of the tool frame.
///
/// The tool frame of a surface waypoint has +z INTO the surface (against the
/// outward normal) and x along the raster row line; its origin sits
/// `standoff` back from the surface point along -z.
struct Waypoint {
  Pose T_world_tool = Pose::Identity();
  WaypointKind kind = WaypointKind::surface;
  int segment = 0;  ///< which approach (or other generator) made it
  int row = 0;      ///< raster row within the segment
  int col = 0;      ///< position along the row
  double u = 0.0;   ///< m, coordinate along the generator's x (approach rectangle)
  double v = 0.0;   ///< m, coordinate along the generator's y (along the row)
  int face = -1;    ///< triangle hit, or -1
  /// Unit outward surface normal at the surface point (zero when not on a surface).
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();

  /// The tool origin (the TCP), `standoff` back from the surface point along -z;
  /// the surface point is T_world_tool * (0, 0, standoff).
  [[nodiscard]] Eigen::Vector3d position() const { return T_world_tool.translation(); }
};

/// An ordered list of waypoints; the order is the order the robot visits them.
struct Toolpath {
  std::vector<Waypoint> waypoints;
};

/// Path length split into scanning and non-scanning travel.
struct PathLength {
  double surface_m = 0.0;  ///< between consecutive surface waypoints of one row
  double transit_m = 0.0;  ///< every other step (row to row, segment to segment, linking moves)
  [[nodiscard]] double total_m() const { return surface_m + transit_m; }
};

/// Sum of straight-line distances between consecutive tool origins.
PathLength path_length(const Toolpath& path);

}  // namespace nde5d

template <>
struct nde5d::EnumNames<nde5d::WaypointKind> {
  static constexpr std::array<std::pair<nde5d::WaypointKind, std::string_view>, 5> names{
      {{nde5d::WaypointKind::surface, "surface"},
       {nde5d::WaypointKind::approach, "approach"},
       {nde5d::WaypointKind::retract, "retract"},
       {nde5d::WaypointKind::transit, "transit"},
       {nde5d::WaypointKind::home, "home"}}};
};
