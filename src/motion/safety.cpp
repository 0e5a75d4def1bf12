#include "nde5d/motion/safety.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "nde5d/core/error.hpp"

namespace nde5d::motion {

namespace {

void require(bool ok, const std::string& field, const std::string& what, double value) {
  if (!ok) throw OptionError(field, fmt::format("{}, got {}", what, value));
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

double Workspace::diagonal_m() const {
  switch (shape) {
    case Shape::box:
      return (max_m - min_m).norm();
    case Shape::sphere:
      return 2.0 * radius_m;
    case Shape::none:
      break;
  }
  return std::numeric_limits<double>::infinity();
}

double Workspace::outside_by(const Eigen::Vector3d& p) const {
  switch (shape) {
    case Shape::none:
      return -std::numeric_limits<double>::infinity();
    case Shape::box: {
      const Eigen::Vector3d below = (min_m - p).cwiseMax(0.0);
      const Eigen::Vector3d above = (p - max_m).cwiseMax(0.0);
      const double out = (below + above).norm();
      if (out > 0.0) return out;
      // Inside: negative distance to the nearest wall.
      return -std::min((p - min_m).minCoeff(), (max_m - p).minCoeff());
    }
    case Shape::sphere:
      return (p - centre_m).norm() - radius_m;
  }
  return 0.0;
}

void validate(const SafetyOptions& o, const std::string& prefix) {
  const std::string p = prefix + ".";
  require(std::isfinite(o.probe.radius_m) && o.probe.radius_m > 0.0, p + "probe.radius",
          "must be a positive length", o.probe.radius_m);
  require(std::isfinite(o.probe.length_m) && o.probe.length_m > 0.0, p + "probe.length",
          "must be a positive length", o.probe.length_m);
  require(std::isfinite(o.probe.tcp_offset_m) && o.probe.tcp_offset_m >= 0.0,
          p + "probe.tcp_offset", "must be a length >= 0", o.probe.tcp_offset_m);
  require(std::isfinite(o.clearance_m) && o.clearance_m >= 0.0, p + "clearance",
          "must be a length >= 0", o.clearance_m);
  require(std::isfinite(o.sample_fraction) && o.sample_fraction > 0.0 && o.sample_fraction <= 1.0,
          p + "sample_fraction", "must be in (0, 1]", o.sample_fraction);
  require(std::isfinite(o.standoff_m) && o.standoff_m >= 0.0, p + "standoff",
          "must be a length >= 0", o.standoff_m);
  require(std::isfinite(o.standoff_tolerance_m) && o.standoff_tolerance_m > 0.0,
          p + "standoff_tolerance", "must be a positive length", o.standoff_tolerance_m);
  require(std::isfinite(o.report_distance_m) && o.report_distance_m > 0.0, p + "report_distance",
          "must be a positive length", o.report_distance_m);
  const Workspace& w = o.workspace;
  if (w.shape == Workspace::Shape::box) {
    if (!finite(w.min_m) || !finite(w.max_m))
      throw OptionError(p + "workspace.box", "corners must be finite");
    for (int k = 0; k < 3; ++k)
      if (w.min_m[k] >= w.max_m[k])
        throw OptionError(p + "workspace.box",
                          fmt::format("min must be below max on every axis (axis {}: {} >= {})",
                                      "xyz"[k], w.min_m[k], w.max_m[k]));
  } else if (w.shape == Workspace::Shape::sphere) {
    if (!finite(w.centre_m)) throw OptionError(p + "workspace.sphere", "centre must be finite");
    require(std::isfinite(w.radius_m) && w.radius_m > 0.0, p + "workspace.sphere",
            "radius must be a positive length", w.radius_m);
  }
}

Eigen::Vector3d axis_point(const Pose& T_world_tool, double a_m) {
  return T_world_tool.translation() - a_m * T_world_tool.linear().col(2);
}

Pose interpolate(const Pose& a, const Pose& b, double t) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Pose out = Pose::Identity();
  out.linear() = qa.slerp(t, qb).normalized().toRotationMatrix();
  out.translation() = (1.0 - t) * a.translation() + t * b.translation();
  return out;
}

int move_steps(const Pose& a, const Pose& b, const ProbeModel& probe, double spacing_m) {
  const double lever_m = probe.tcp_offset_m + probe.length_m;
  const double angle_rad =
      Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();  // in [0, pi]
  // A point at distance lever from the TCP moves at most |dp| + angle * lever.
  const double travel_m = (b.translation() - a.translation()).norm() + angle_rad * lever_m;
  const double steps = std::ceil(travel_m / spacing_m);
  if (!std::isfinite(steps)) return 1;
  return static_cast<int>(std::clamp(steps, 1.0, 1e7));
}

bool is_scan_move(const Waypoint& a, const Waypoint& b) {
  return a.kind == WaypointKind::surface && b.kind == WaypointKind::surface &&
         a.segment == b.segment && a.row == b.row && std::abs(a.col - b.col) <= 1;
}

bool is_row_change(const Waypoint& a, const Waypoint& b) {
  return a.kind == WaypointKind::surface && b.kind == WaypointKind::surface &&
         a.segment == b.segment && std::abs(a.row - b.row) == 1;
}

bool is_contact_move(const Waypoint& a, const Waypoint& b) {
  using K = WaypointKind;
  if (a.kind == K::surface && b.kind == K::surface)
    return is_scan_move(a, b) || is_row_change(a, b);
  return (a.kind == K::surface && b.kind == K::retract) ||
         (a.kind == K::approach && b.kind == K::surface);
}

}  // namespace nde5d::motion
