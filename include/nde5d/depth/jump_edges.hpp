#pragma once
// Flying pixels: at a silhouette a stereo camera reports depths between the
// object and what lies behind it, a veil of points in empty space along the
// line of sight. Two neighbouring pixels whose depths differ by more than a
// surface the camera can see would explain (one at `max_incidence`, plus
// the stereo noise) are a jump; the farther of the two is dropped. That
// removes the veil and the ring of background just behind the object, and
// keeps the object's own edge.

#include "nde5d/core/depth_image.hpp"

namespace nde5d::depth {

struct JumpEdgeOptions {
  bool enabled = true;
  /// The steepest surface the camera gives depth on (radians from its
  /// normal): stereo matching fails beyond about 80 degrees.
  double max_incidence_rad = 1.3963;  // 80 degrees
  /// Allowance for the noise of the two depths, in standard deviations of
  /// their difference; the noise is z^2 subpixel / (fx baseline).
  double noise_factor = 3.0;
  double baseline_m = 0.050;  ///< of the camera, for the noise
  double subpixel = 0.08;     ///< RMS disparity error in pixels, for the noise
};

/// Returns `in` with the farther pixel of every jump set to 0 (no data).
/// Throws InputError when the intrinsics do not match the image.
DepthImage remove_jump_edges(const DepthImage& in, const CameraIntrinsics& K,
                             const JumpEdgeOptions& options);

}  // namespace nde5d::depth
