#pragma once
// Private to nde: the offset between the readings' clock and the poses'
// (docs/nde.md, "Clock offset"), estimated from the trigger column's edges
// or, without one, from rows scanned in opposite directions.

#include "nde5d/nde/fuse.hpp"

namespace nde5d::nde {

/// The search range of the bidirectional estimate: offsets within +-this.
inline constexpr double kMaxEstimatedOffsetS = 0.5;

/// With a trigger column: the median of (edge time - the pose log's time at
/// the row's first or last waypoint) over every row. Without: the offset in
/// +-kMaxEstimatedOffsetS that best aligns the images of neighbouring rows
/// scanned in opposite directions, each reading where the probe's axis met
/// the part (`scene`; without it, `standoff_m` along the axis). Throws
/// InputError naming what is missing (no toolpath, edges and rows that do
/// not pair up, no rows scanned both ways, or nothing in the image to align).
ClockOffset estimate_clock_offset(const PoseLog& poses, const Readings& readings,
                                  const Toolpath* toolpath, size_t value_channel,
                                  const raycast::Scene* scene, double standoff_m);

}  // namespace nde5d::nde
