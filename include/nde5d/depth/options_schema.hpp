#pragma once
// The depth filters' options as schemas (nde5d/core/schema.hpp), with the
// ranges the filters accept.

#include "nde5d/core/schema.hpp"
#include "nde5d/depth/filters.hpp"
#include "nde5d/depth/jump_edges.hpp"

namespace nde5d::depth {

/// SpatialOptions: alpha, delta, iterations, hole_fill.
const schema::Schema<SpatialOptions>& spatial_options_schema();
/// TemporalOptions: alpha, delta, persistence.
const schema::Schema<TemporalOptions>& temporal_options_schema();

/// JumpEdgeOptions: enabled, max_incidence, noise_factor (the baseline is the filters').
const schema::Schema<JumpEdgeOptions>& jump_edge_options_schema();

}  // namespace nde5d::depth
