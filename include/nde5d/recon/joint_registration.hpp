#pragma once
// Registering views with known poses all at once: every view's pose is
// corrected against every other view's in one least-squares problem of
// point-to-plane residuals between overlapping views. Registering one view
// at a time against the views before it fixes each view to the errors of
// those before it, and a correction it finds no gain in is refused; here
// no view is privileged, and each motion moves as far as the matches hold
// it (docs/reconstruction.md, "Registration").

#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::recon {

/// One view, thinned, with normals facing the camera that saw it, in the
/// world frame where its given pose puts it.
/// The depth noise taken for a view whose noise is unknown.
inline constexpr double kUnknownNoiseM = 0.001;

struct JointView {
  PointCloud cloud;
  double noise_m = 0.0;  ///< its depth noise (0: unknown, taken as 1 mm)
};

struct JointOptions {
  /// Correspondence distances, coarse to fine.
  std::vector<double> max_correspondence_m = {0.02, 0.01, 0.005};
  int max_iterations = 30;  ///< per distance
  /// How far the views move along a motion their matches hold weakly: a
  /// motion of hold lambda (the mean squared change of the moved views'
  /// residuals per unit of it) goes lambda / (lambda + (noise / this)^2) of
  /// the way the matches pull it, halfway where noise / sqrt(lambda) equals
  /// this. A slide along a plane (lambda 0) and all views moving together
  /// stay as given.
  double half_correction_noise_m = 0.015;
};

struct JointResult {
  /// Per view: maps its cloud (as given) onto the model.
  std::vector<Pose> corrections;
  /// Per view, at the finest distance: the fraction of its points with an
  /// agreeing point of another view within it, and their RMSE, before and
  /// after.
  std::vector<double> fitness, rmse_m, initial_fitness, initial_rmse_m;
};

/// Damped Gauss-Newton over all views' corrections (6 per view) at once, at
/// each distance in turn. A point matches, in each other view, the nearest
/// of its 16 nearest points whose normal is within 60 degrees of its own;
/// its residual is the distance along that normal, Cauchy-weighted at 3
/// times the pair's noise. The result is the same bit for bit on any thread
/// count. Throws OptionError for an empty or non-positive distance list, a
/// non-positive iteration count or half_correction_noise_m, and InputError
/// for a view without one normal per point. No views: an empty result.
JointResult register_jointly(const std::vector<JointView>& views, const JointOptions& options);

}  // namespace nde5d::recon
