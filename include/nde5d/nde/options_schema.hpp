#pragma once
// The `fuse:` and `simulate:` sections' options as schemas (nde5d/core/schema.hpp).

#include "nde5d/core/schema.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/fuse.hpp"
#include "nde5d/nde/image.hpp"
#include "nde5d/nde/simulate.hpp"

namespace nde5d::nde {

/// FuseOptions: value, clock_offset (a time or `estimate`), standoff,
/// standoff_tolerance, max_pose_gap, pose_noise, timing_jitter.
const schema::Schema<FuseOptions>& fuse_options_schema();
/// Normalization: limits, low_percentile, high_percentile, low, high, colormap, no_data.
const schema::Schema<Normalization>& normalization_schema();
/// AScanSetup: sample_rate, delay, velocity, reference and the `gates:` list.
const schema::Schema<AScanSetup>& ascan_setup_schema();
/// SimulateOptions, with its `defects:` list and `ascans:` section.
const schema::Schema<SimulateOptions>& simulate_options_schema();

}  // namespace nde5d::nde
