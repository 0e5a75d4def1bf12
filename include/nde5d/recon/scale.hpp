#pragma once
// How fine and how noisy the views are, measured from the points themselves,
// so that every length the reconstruction needs (its grids, radii, bands and
// trimming distances) follows from the data instead of from constants tuned
// on one scene.

#include <cstddef>
#include <vector>

#include "nde5d/recon/view.hpp"

namespace nde5d::recon {

/// One view's measured scale. Zero when the view has too few points to tell.
struct ViewScale {
  double spacing_m = 0.0;  ///< median distance from a point to its nearest neighbour
  /// Median RMS of the points about the local plane through their 24 nearest
  /// neighbours: the depth noise along the surface normal.
  double noise_m = 0.0;
  /// The same noise divided by each sample's depth squared: stereo noise
  /// grows as z^2, so a point at depth z has noise about this times z^2.
  double noise_per_depth2 = 0.0;
  size_t samples = 0;  ///< points the medians were taken over

  /// The noise expected at depth `z` (noise_m when the view has no depths).
  [[nodiscard]] double noise_at(double z) const {
    return noise_per_depth2 > 0 ? noise_per_depth2 * z * z : noise_m;
  }
};

/// All views together: each view's scale and the pooled medians.
struct DataScale {
  std::vector<ViewScale> views;
  double spacing_m = 0.0;  ///< median over every sample of every view
  double noise_m = 0.0;
  /// Spacing that 80 % of the samples are finer than: the coarsest common
  /// grid on which every well-sampled region is still contiguous.
  double coarse_spacing_m = 0.0;
};

/// Measures each view on up to `samples_per_view` evenly spread points
/// (deterministic). Views with fewer than 30 points get a zero scale and
/// are left out of the pooled medians.
DataScale measure_scale(const std::vector<View>& views, size_t samples_per_view = 2000);

}  // namespace nde5d::recon
