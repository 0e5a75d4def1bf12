#pragma once
// A virtual depth camera: renders what a D435-class stereo camera would see
// of a mesh from a pose, with its noise, for tests, benchmarks and examples.

#include <vector>

#include "nde5d/core/depth_image.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::depth {

/// Stereo noise model (docs/architecture.md, "Stereo noise model"): depth RMS = z^2 * subpixel /
/// (fx * baseline); no depth below min_range or beyond max_range, nor where
/// the surface is seen more obliquely than max_incidence; optionally flying
/// pixels at depth edges.
struct CameraModel {
  CameraIntrinsics intrinsics;
  double depth_scale = 1000.0;  ///< raw units per metre
  double baseline_m = 0.050;
  double subpixel = 0.08;  ///< RMS disparity error, pixels
  double min_range_m = 0.105;
  double max_range_m = 10.0;
  double max_incidence_rad = 1.4;  ///< ~80 deg from the surface normal
  bool is_noisy = true;
  /// Fraction of depth-edge pixels that report a depth between the foreground
  /// and the background, as stereo cameras do at silhouettes; 0: none. A pixel
  /// is on a depth edge when one of its 4 neighbours hit a surface more than
  /// max(2 cm, 3 % of its depth z) nearer or farther; a flying pixel reports
  /// z + u (z_nb - z), u uniform in (0, 1), toward the neighbour differing most.
  double flying_pixel_rate = 0.0;
};

/// D435 at 848 x 480: fx = fy = 424.2, principal point at the centre.
CameraModel d435_848x480();

/// Renders one frame from `T_world_camera` (OpenCV axes). Deterministic for
/// a seed, whatever the thread count (noise and flying pixels are drawn per
/// pixel from the seed). The mesh must be the one `scene` was built from.
/// Throws InputError for intrinsics without a positive size and focal length,
/// or a flying_pixel_rate outside [0, 1].
DepthImage render_depth(const raycast::Scene& scene, const Mesh& mesh, const CameraModel& camera,
                        const Pose& T_world_camera, unsigned seed);

/// A camera at `eye` looking along `forward` (any non-zero length): OpenCV
/// axes, z along `forward`, y as close to the world -z as it can be (the
/// world -y when looking straight up or down). Throws InputError for a zero
/// `forward`.
Pose camera_pose(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward);

/// `count` camera poses on the upper half of an ellipsoid with semi-axes
/// `radii_m` about `centre`, each looking at the centre (the thesis'
/// hemispheroid camera path), from `elevation_rad` above the equator, spread
/// evenly in azimuth. Camera y points down the world -z as far as it can.
std::vector<Pose> ellipsoid_views(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii_m,
                                  int count, double elevation_rad);

}  // namespace nde5d::depth
