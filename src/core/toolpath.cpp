#include "nde5d/core/toolpath.hpp"

#include <array>

#include "nde5d/core/error.hpp"

namespace nde5d {

namespace {}  // namespace

std::string_view to_string(WaypointKind kind) { return enum_name(kind); }

WaypointKind waypoint_kind_from_string(std::string_view name) {
  if (const auto kind = enum_from_name<WaypointKind>(name)) return *kind;
  throw InputError("unknown waypoint kind '" + std::string(name) +
                   "' (expected surface, approach, retract, transit or home)");
}

PathLength path_length(const Toolpath& path) {
  PathLength length;
  const auto& w = path.waypoints;
  for (size_t i = 1; i < w.size(); ++i) {
    const double d = (w[i].position() - w[i - 1].position()).norm();
    const bool is_scan_step = w[i].kind == WaypointKind::surface &&
                              w[i - 1].kind == WaypointKind::surface &&
                              w[i].segment == w[i - 1].segment && w[i].row == w[i - 1].row;
    (is_scan_step ? length.surface_m : length.transit_m) += d;
  }
  return length;
}

}  // namespace nde5d
