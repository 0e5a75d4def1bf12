#pragma once
// The `motion:` options as schemas (nde5d/core/schema.hpp).

#include "nde5d/core/schema.hpp"
#include "nde5d/motion/link.hpp"
#include "nde5d/motion/safety.hpp"

namespace nde5d::motion {

/// SafetyOptions without the standoff (the plan's): probe, clearance,
/// sample_fraction, standoff_tolerance, report_distance, workspace.
const schema::Schema<SafetyOptions>& safety_options_schema();

/// LinkOptions: the safety keys, then home, lead, blend_radius,
/// retract_height, retract_levels, lateral_step, lateral_steps, safe_plane,
/// safe_sphere, row_fix, max_subdivisions. Checked by validate().
const schema::Schema<LinkOptions>& link_options_schema();

}  // namespace nde5d::motion
