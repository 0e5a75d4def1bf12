#pragma once
// What "safe" means for a probe on a robot: the probe body, the clearance it
// keeps, the workspace it stays in, and how densely motion is sampled. The
// linker (link.hpp) and the certificate (check.hpp) read the same options but
// compute their distances independently.
//
// The probe body is a capsule around the tool's -z axis. Axis coordinate `a`
// runs from the TCP (tool origin, a = 0) back toward the flange; the probe
// face is at a = tcp_offset and the body's axis spans
// a in [tcp_offset, tcp_offset + length]. A capsule of radius r around that
// axis contains the probe's cylinder, so keeping the capsule clear keeps the
// cylinder clear (conservative by at most r at the two ends).
//
// The face of a scanning probe sits at `standoff` from the part by design, so
// on surface rows (their row changes, and the lead moves into and out of them) the part is
// allowed near the "nose": the axis from the face to `radius + clearance`
// behind it. The nose must stay outside the part; the rest of the body (the
// shaft) keeps `clearance` from the part; obstacles keep `clearance` from the
// whole body everywhere. On every other move the whole body keeps
// `clearance` from everything. A probe too long for a pocket fails the shaft
// rule; a correct scan passes.
//
// Sampling: poses along a move are taken so that no point of the body's axis
// moves more than h = sample_fraction * radius between two of them, and each
// axis is sampled at spacing <= h. Every point of the swept axis is then
// within h of a sample, and the signed distance is 1-Lipschitz, so the true
// clearance is at least (sampled clearance - h): that is what sampling can
// miss (`sampling_bound_m`).

#include <string>

#include "nde5d/core/toolpath.hpp"

namespace nde5d::motion {

/// The probe body (job file: `motion.probe.*`).
struct ProbeModel {
  double radius_m = 0.01;     ///< capsule radius, > 0 (motion.probe.radius)
  double length_m = 0.1;      ///< face to flange along tool -z, > 0 (motion.probe.length)
  double tcp_offset_m = 0.0;  ///< TCP to face along tool -z, >= 0 (motion.probe.tcp_offset)
};

/// Where the TCP may go: nothing, an axis-aligned box (the thesis'
/// E_min/E_max) or a sphere (the arm's reach). Job file: `motion.workspace`.
struct Workspace {
  enum class Shape { none, box, sphere } shape = Shape::none;
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();  ///< box corner (world, m)
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();  ///< box corner (world, m)
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;

  /// How far `p` lies outside (m); <= 0 inside (or no workspace).
  [[nodiscard]] double outside_by(const Eigen::Vector3d& p) const;
  /// The longest straight move inside it (m): the box's diagonal, the
  /// sphere's diameter, +inf with no workspace.
  [[nodiscard]] double diagonal_m() const;
};

/// The rules both the linker and the checker enforce.
struct SafetyOptions {
  ProbeModel probe;
  /// Minimum distance between the probe body and anything (m), >= 0 (motion.clearance).
  double clearance_m = 0.005;
  /// Sampling spacing as a fraction of the probe radius, in (0, 1] (motion.sample_fraction).
  double sample_fraction = 0.5;
  /// Design standoff of surface waypoints (m), >= 0 (motion.standoff).
  double standoff_m = 0.0;
  /// A waypoint is on-surface when the part lies within standoff ± this
  /// along the tool axis (m), > 0 (motion.standoff_tolerance).
  double standoff_tolerance_m = 0.5e-3;
  /// Distances are measured exactly up to clearance + this; farther ones are
  /// only known to be farther (m), > 0 (motion.report_distance).
  double report_distance_m = 0.02;
  Workspace workspace;

  /// h: axis sampling spacing and the bound on what sampling can miss (m).
  [[nodiscard]] double sample_spacing_m() const { return sample_fraction * probe.radius_m; }
  /// The nose length behind the face that may approach the part on scan moves (m).
  [[nodiscard]] double nose_m() const { return probe.radius_m + clearance_m; }
};

/// Throws OptionError naming the field under `prefix` (`motion.probe.radius`,
/// `motion.clearance`, `motion.workspace.box`, ...) for a non-finite value, a
/// non-positive radius or length, a negative offset, clearance or standoff, a
/// sample fraction outside (0, 1], a non-positive tolerance or report
/// distance, a box with min > max on some axis or a non-positive sphere radius.
void validate(const SafetyOptions& options, const std::string& prefix = "motion");

/// Point at axis coordinate `a_m` (m back from the TCP along tool -z), world frame.
Eigen::Vector3d axis_point(const Pose& T_world_tool, double a_m);

/// Pose at fraction t in [0, 1] of the straight move a -> b: position
/// linear, rotation slerped (what a robot's linear move does).
Pose interpolate(const Pose& a, const Pose& b, double t);

/// Number of equal steps of the move a -> b such that no point of the probe
/// axis (a in [0, tcp_offset + length]) moves more than `spacing_m` per step;
/// >= 1.
int move_steps(const Pose& a, const Pose& b, const ProbeModel& probe, double spacing_m);

/// Whether a -> b is a scan move: two surface waypoints of the same segment
/// and row whose columns differ by at most 1. A move across a gap of columns
/// (rays that missed the part, or waypoints the planner dropped) leaves the
/// row and re-enters it: it is not a scan move, and the linker gives it a
/// lead-out, a transit and a lead-in.
bool is_scan_move(const Waypoint& a, const Waypoint& b);

/// Whether a -> b steps from one surface row to the next at standoff (two
/// surface waypoints of one segment in adjacent rows): an unlinked raster's
/// row change, which stays on the surface like a scan move.
bool is_row_change(const Waypoint& a, const Waypoint& b);
/// Whether the probe may touch the part near its nose on the move from a to b
/// (a scan move, a row change, or a lead move into or out of a row). The
/// TCP line of a scan move or a row change must keep the standoff.
bool is_contact_move(const Waypoint& a, const Waypoint& b);

}  // namespace nde5d::motion
