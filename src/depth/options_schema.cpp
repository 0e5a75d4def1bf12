#include "nde5d/depth/options_schema.hpp"

namespace nde5d::depth {

using schema::Range;
using schema::Schema;

const Schema<SpatialOptions>& spatial_options_schema() {
  static const Schema<SpatialOptions> s = [] {
    Schema<SpatialOptions> t;
    t.number("alpha", &SpatialOptions::alpha, Range::closed(0.25, 1),
             "Weight of the current pixel");
    t.number("delta", &SpatialOptions::delta, Range::closed(1, 50),
             "Edge threshold, in disparity units");
    t.integer("iterations", &SpatialOptions::iterations, 1, 5, "Passes");
    t.integer("hole_fill", &SpatialOptions::hole_fill, 0, 5,
              "0 off; 1..4 radius 2^mode; 5 unlimited");
    return t;
  }();
  return s;
}

const Schema<TemporalOptions>& temporal_options_schema() {
  static const Schema<TemporalOptions> s = [] {
    Schema<TemporalOptions> t;
    t.number("alpha", &TemporalOptions::alpha, Range::closed(0, 1), "Weight of the current frame");
    t.number("delta", &TemporalOptions::delta, Range::closed(1, 100), "Edge threshold");
    t.integer("persistence", &TemporalOptions::persistence, 0, 8,
              "Persistence mode (3: valid in 2 of the last 4)");
    return t;
  }();
  return s;
}

const Schema<JumpEdgeOptions>& jump_edge_options_schema() {
  static const Schema<JumpEdgeOptions> s = [] {
    Schema<JumpEdgeOptions> t;
    t.boolean("enabled", &JumpEdgeOptions::enabled, "Drop flying pixels at silhouettes");
    t.angle("max_incidence", &JumpEdgeOptions::max_incidence_rad,
            Range::above_to(0, 1.5707963267948966),
            "Steepest surface seen: a larger depth step is a jump");
    t.number("noise_factor", &JumpEdgeOptions::noise_factor, Range::at_least(0),
             "Noise allowance, in sigmas of a depth difference");
    return t;
  }();
  return s;
}

}  // namespace nde5d::depth
