#pragma once
// Bringing views into one frame. Known poses (the robot's flange pose times
// the hand-eye transform: the thesis' center-point transform, rotate then
// translate) only need a refinement; unknown ones need a global alignment
// first. Open3D does the work inside the .cpp.

#include <optional>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::recon {

struct IcpOptions {
  /// Correspondence distances of the multi-scale point-to-plane ICP, coarse to fine.
  std::vector<double> max_correspondence_m = {0.02, 0.01, 0.005};
  int max_iterations = 50;  ///< per scale
  double normal_radius_m = 0.02;
  /// Moves only along the motions the matches hold: those whose noise over
  /// their constraint, noise / sqrt(lambda), is at most this (lambda: mean
  /// squared residual change per unit of motion; 0: all six). For a known
  /// pose, which the data cannot improve along a slide.
  double max_motion_noise_m = 0.0;
  /// The source's depth noise for that test; 0: unknown, all six move.
  double noise_m = 0.0;
};

struct GlobalOptions {
  double voxel_m = 0.01;  ///< FPFH features are computed on this grid
  int ransac_iterations = 100000;
  double ransac_confidence = 0.999;
  unsigned seed = 1;  ///< RANSAC is random; seeded for repeatable results
};

struct RegistrationResult {
  Pose T_target_source = Pose::Identity();  ///< maps source points onto the target
  double fitness = 0.0;  ///< fraction of source points with a correspondence (finest scale)
  double inlier_rmse_m = 0.0;
  /// The same two at the initial pose, before any iteration.
  double initial_fitness = 0.0;
  double initial_rmse_m = 0.0;
};

/// Throws OptionError naming the field ("icp.max_correspondence", ...) for
/// an empty or non-positive distance list, fewer than 1 iteration, or a
/// negative noise or motion noise, or a non-positive normal radius.
void check_icp_options(const IcpOptions& options);

/// Refines `initial` by point-to-plane ICP over the scales in `options`.
/// Throws InputError for an empty cloud.
RegistrationResult refine_icp(const PointCloud& source, const PointCloud& target,
                              const Pose& initial, const IcpOptions& options);

/// Aligns clouds with no pose guess: FPFH features + RANSAC, then ICP.
/// Throws InputError for an empty cloud.
RegistrationResult register_global(const PointCloud& source, const PointCloud& target,
                                   const GlobalOptions& global, const IcpOptions& icp);

}  // namespace nde5d::recon
