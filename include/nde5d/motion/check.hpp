#pragma once
// The path certificate: an independent check of a toolpath against the cell.
// It re-derives every distance from the meshes with its own queries (it never
// reads the linker's numbers) and returns what it found as a value.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/motion/arm.hpp"
#include "nde5d/motion/cell.hpp"
#include "nde5d/motion/safety.hpp"

namespace nde5d::motion {

enum class ViolationKind {
  waypoint_inside_part,  ///< the TCP or the probe face is inside the part
  body_collision,        ///< the probe body penetrates the part or an obstacle
  clearance,             ///< the body comes closer than `clearance` (but does not touch)
  segment_cuts_part,     ///< a scan move's straight line passes through or into the part
  off_surface,           ///< a surface waypoint whose part is not at standoff ± tolerance
  outside_workspace,     ///< the TCP leaves the workspace box or sphere
  link_collision,        ///< a link of the arm penetrates the part or an obstacle
  link_clearance,        ///< a link comes closer than `clearance` (but does not touch)
  self_collision,        ///< two links (or a link and the probe) touch
  unreachable_motion,    ///< the arm cannot make the commanded move (no IK, a joint jump)
};
inline constexpr int kViolationKinds = 10;

std::string_view to_string(ViolationKind kind);

/// One fault. A fault on the move from waypoint i to i + 1 has
/// `waypoint = i`, `is_move = true`; the worst sample of that move is kept.
struct Violation {
  size_t waypoint = 0;
  int segment = 0;
  int row = 0;
  ViolationKind kind = ViolationKind::clearance;
  bool is_move = false;
  /// Kind-specific, in metres: body clearance (negative = penetration) for
  /// body_collision / clearance; how deep for waypoint_inside_part; the
  /// part's distance from the TCP line (negative = cut) for
  /// segment_cuts_part; measured gap minus standoff (+inf: no part on the
  /// axis) for off_surface; how far outside for outside_workspace.
  double distance_m = 0.0;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();  ///< world point of the worst sample
  std::string against;  ///< "part", the obstacle's name, or the other link (self_collision)
  std::string link;     ///< the arm's link for link_* and self_collision, else empty (the probe)
};

/// One line: "move after waypoint 12 (segment 0 row 3): body_collision -0.0025 m against vice".
std::string to_string(const Violation& violation);

/// The nearest approach of the probe body to anything, over the whole path.
struct MinClearance {
  double distance_m = raycast::kInfinity;  ///< +inf: nothing within clearance + report_distance
  size_t waypoint = 0;
  bool is_move = false;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  std::string against;
};

/// A link's nearest approach to the part or an obstacle over the whole
/// commanded motion.
struct LinkMinClearance {
  std::string link;
  MinClearance min;
};

/// What a certificate of the commanded motion adds.
struct ArmReport {
  std::string geometry;           ///< how the links were made
  double sampling_bound_m = 0.0;  ///< no link point moves more between samples
  size_t joint_moves = 0, linear_moves = 0, blended = 0;
  std::vector<CommandedMove> moves;     ///< as assumed, one per waypoint (the move into it)
  std::vector<LinkMinClearance> links;  ///< per link, the probe last (self-collision only)
};

struct Certificate {
  size_t waypoints_checked = 0;
  size_t segments_checked = 0;  ///< moves between consecutive waypoints
  size_t poses_sampled = 0;     ///< waypoints plus interpolated poses along moves
  size_t distance_queries = 0;
  size_t on_surface = 0;  ///< waypoints within standoff ± tolerance of the part (data points)
  size_t in_air = 0;
  double sampling_bound_m = 0.0;  ///< true clearance >= reported minus this
  MinClearance min_clearance;
  /// Per waypoint: 1 if on-surface (a data point), else 0.
  std::vector<unsigned char> is_on_surface;
  /// Sorted by (waypoint, is_move, kind).
  std::vector<Violation> violations;

  /// With a commanded path: the motion as assumed and the arm's clearances.
  std::optional<ArmReport> arm;
  [[nodiscard]] bool ok() const { return violations.empty(); }
  [[nodiscard]] std::array<size_t, kViolationKinds> counts() const;
};

/// Checks every waypoint and every move of `path` against `cell`:
/// - each waypoint: TCP inside the workspace; TCP and face outside the part;
///   on-surface or in-air (surface waypoints must be on-surface);
/// - each pose (waypoints and poses sampled along moves, spacing h =
///   options.sample_spacing_m()): the body rules of safety.hpp;
/// - each scan move within a row: the TCP line stays outside the part and no
///   nearer to it than standoff - tolerance.
/// Runs in parallel over waypoints (TBB). Validates `options` (throws
/// OptionError); never throws on a violation: violations are the value.
///
/// With `commanded` (a solved path and its program's motion table), moves
/// are sampled as the program commands them (arm.hpp: joint moves in joint
/// space, linear ones by inverse kinematics, blends through their corner)
/// and the arm's links are checked at every sample against the cell and
/// each other; without it, moves are straight lines and only the probe is
/// checked.
Certificate check_path(const Toolpath& path, const Cell& cell, const SafetyOptions& options,
                       const CommandedPath* commanded = nullptr);

}  // namespace nde5d::motion
