#pragma once
// Merging depth views into one model. When every view has a pose, all are
// registered at once (recon::register_jointly); otherwise one at a time,
// each against the views accepted before it (ICP from its known pose,
// global registration when its pose is unknown). A view that fits the
// others too poorly is refused. What happened to each view comes back as a
// value, for the caller's report.

#include <cstddef>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/progress.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/recon/registration.hpp"
#include "nde5d/recon/surface.hpp"

namespace nde5d::recon {

/// One view as the camera delivered it.
struct CapturedView {
  /// In the world frame when `has_pose`; in the camera's own frame otherwise.
  PointCloud cloud;
  Pose T_world_camera = Pose::Identity();  ///< where the camera was (identity when unknown)
  bool has_pose = true;
  /// The depth noise of the view's points (recon::ViewScale::noise_m); 0:
  /// unknown, and ICP corrects all six motions.
  double noise_m = 0.0;
};

/// The default of RegisterViewsOptions::max_motion_noise_m.
inline constexpr double kKnownPoseMaxMotionNoiseM = 0.005;

struct RegisterViewsOptions {
  bool refine = true;        ///< correct known poses against the other views
  double min_fitness = 0.3;  ///< a registered view fitting worse is refused, in [0, 1]
  /// Also sets the grid both clouds are thinned to before registering: the
  /// finest correspondence distance.
  IcpOptions icp;
  /// Known poses registered one at a time (some view has no pose): ICP
  /// moves a view only along the motions its matches hold
  /// (IcpOptions::max_motion_noise_m), and leaves the pose as given along a
  /// slide the surface does not hold.
  double max_motion_noise_m = kKnownPoseMaxMotionNoiseM;
  /// Every view has a pose: how far weakly held motions move
  /// (JointOptions::half_correction_noise_m).
  double half_correction_noise_m = 0.015;
  GlobalOptions global;  ///< for views without a pose
};

enum class ViewMethod {
  none,           ///< refused before registering: the view has no points
  as_given,       ///< kept where its pose puts it: the first view, or `refine` off
  defines_frame,  ///< the first view, pose unknown: its camera frame becomes the model's
  icp,            ///< its known pose refined by ICP against the model
  icp_no_gain,    ///< ICP ran but fitted no better than the pose as given, which is kept
  joint,          ///< its known pose corrected with every other view's at once
  global,         ///< pose unknown: global registration against the model, then ICP
};

enum class ViewRefusal {
  none,         ///< accepted into the model
  no_points,    ///< nothing to register
  low_fitness,  ///< `fitness` below `min_fitness`
};

/// What became of one input view.
struct ViewRegistration {
  size_t index = 0;  ///< in the input
  bool has_pose = true;
  ViewMethod method = ViewMethod::as_given;
  ViewRefusal refusal = ViewRefusal::none;
  /// joint, icp and global only (0 otherwise): the fraction of the thinned
  /// view's points with a model point (joint: another view's point) within
  /// the finest ICP distance, and their RMSE in metres.
  double fitness = 0.0;
  double inlier_rmse_m = 0.0;
  /// Maps the view's cloud into the model's frame: what joint, icp or
  /// global found (identity otherwise); for a refused view, what they found
  /// (not applied).
  Pose T_model_view = Pose::Identity();

  [[nodiscard]] bool is_accepted() const { return refusal == ViewRefusal::none; }
};

/// Whether the merged cloud has colours.
enum class MergedColors {
  none,     ///< no accepted view has colours
  kept,     ///< every accepted view has them
  dropped,  ///< some have, but view `first_uncolored` has none, so none are kept
};

struct RegisteredViews {
  std::vector<View> views;  ///< the accepted views in the model frame, in input order
  /// Every point of the accepted views, in order, without normals; coloured
  /// only when every accepted view is (see `colors`).
  PointCloud merged;
  MergedColors colors = MergedColors::none;
  size_t first_uncolored = 0;  ///< input index of the first accepted view without colours
  std::vector<ViewRegistration> reports;  ///< one per input view, in input order
};

/// Registers `views`. When every view has a pose and `options.refine` is
/// on, all at once (register_jointly on each view thinned to the finest ICP
/// distance, normals facing its camera): a view whose fitness is below
/// `options.min_fitness` both before and after is refused (but never the
/// view with the most points), and the others are solved again without it.
/// Otherwise one at a time, in input order, each against the merge of those
/// accepted before it: the first view with points is kept as given (its
/// frame is the model's when it has no pose); a later view with a pose is
/// refined by ICP (unless `options.refine` is off), one without by global
/// registration. An ICP refinement is kept only when it fits better than
/// the pose as given (fitness up by 0.02, or inlier RMSE down by 10 % at no
/// loss of fitness): ICP on a noisy view slides along flat faces by more
/// than a good pose is off.
/// Both clouds are thinned to the finest ICP distance first, so each view
/// costs about the same however large the model grows. A view is refused
/// when it has no points or its fitness is below `options.min_fitness`.
/// Throws OptionError when `options.icp` has no distance or `min_fitness`
/// is outside [0, 1] (fields named without a prefix, e.g.
/// "icp.max_correspondence"), and what refine_icp, register_global,
/// register_jointly and voxel_downsample throw.
/// Progress: step "register", one unit per view.
RegisteredViews register_views(const std::vector<CapturedView>& views,
                               const RegisterViewsOptions& options, Progress* progress = nullptr);

}  // namespace nde5d::recon
