#pragma once
// The `plan:` options as a schema (nde5d/core/schema.hpp): job keys, units,
// ranges, defaults and help of PlanOptions and of one approach.

#include "nde5d/core/schema.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::plan {

/// One entry of `plan.approaches`: origin with look_at (+ up) or rotation,
/// size, resolution or step, max_distance, mode.
const schema::Schema<Approach>& approach_schema();

/// PlanOptions: approaches, orientation, fixed_rotation, standoff,
/// crease_angle, back_faces. Its check is validate(options, true): whether
/// a mesh exists is the job's business.
const schema::Schema<PlanOptions>& plan_options_schema();

}  // namespace nde5d::plan
