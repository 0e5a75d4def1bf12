#pragma once
// The depth filters' options as schemas (nde5d/core/schema.hpp), with the
// ranges the filters accept.

#include "nde5d/core/schema.hpp"
#include "nde5d/depth/filters.hpp"

namespace nde5d::depth {

/// SpatialOptions: alpha, delta, iterations, hole_fill.
const schema::Schema<SpatialOptions>& spatial_options_schema();
/// TemporalOptions: alpha, delta, persistence.
const schema::Schema<TemporalOptions>& temporal_options_schema();

}  // namespace nde5d::depth
