#include "nde5d/recon/multi_view.hpp"

#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <optional>
#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/recon/clean.hpp"
#include "nde5d/recon/joint_registration.hpp"

namespace nde5d::recon {

namespace {

// The view on the ICP grid with normals facing the camera that saw it, so
// that ICP tells the two faces of a thin wall apart.
PointCloud oriented_sample(const PointCloud& cloud, double grid, double normal_radius,
                           const Eigen::Vector3d& camera) {
  const PointCloud down = voxel_downsample(PointCloud{cloud.points, {}, {}}, grid);
  open3d::geometry::PointCloud pcd;
  pcd.points_ = down.points;
  pcd.EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(normal_radius, 30));
  pcd.OrientNormalsTowardsCameraLocation(camera);
  return PointCloud{std::move(pcd.points_), std::move(pcd.normals_), {}};
}

PointCloud transformed(const PointCloud& c, const Pose& T) {
  PointCloud out = c;
  for (auto& p : out.points) p = T * p;
  for (auto& n : out.normals) n = T.linear() * n;
  return out;
}

IcpOptions with_noise(IcpOptions o, const CapturedView& v) {
  o.noise_m = v.noise_m;
  return o;
}

// Each view against the views accepted before it, in input order: views
// without a pose need a model to be found in, and views with one, when
// `refine` is off, are kept as given.
void register_one_at_a_time(const std::vector<CapturedView>& views,
                            const RegisterViewsOptions& options,
                            std::vector<ViewRegistration>& reports,
                            std::vector<std::optional<View>>& accepted, Progress* progress) {
  const double grid = options.icp.max_correspondence_m.back();
  IcpOptions known_pose = options.icp;
  known_pose.max_motion_noise_m = options.max_motion_noise_m;
  PointCloud target;  // the accepted views on the ICP grid, oriented, in input order
  for (size_t i = 0; i < views.size(); ++i) {
    report_progress(progress, "register", i, views.size());
    const CapturedView& v = views[i];
    ViewRegistration& r = reports[i];
    r.index = i;
    r.has_pose = v.has_pose;
    if (v.cloud.points.empty()) {
      r.method = ViewMethod::none;
      r.refusal = ViewRefusal::no_points;
      continue;
    }
    const Eigen::Vector3d camera = v.T_world_camera.translation();
    const PointCloud source = oriented_sample(v.cloud, grid, options.icp.normal_radius_m, camera);
    if (target.points.empty()) {
      r.method = v.has_pose ? ViewMethod::as_given : ViewMethod::defines_frame;
    } else if (v.has_pose && !options.refine) {
      r.method = ViewMethod::as_given;
    } else {
      r.method = v.has_pose ? ViewMethod::icp : ViewMethod::global;
      const RegistrationResult found =
          v.has_pose ? refine_icp(source, target, Pose::Identity(), with_noise(known_pose, v))
                     : register_global(source, target, options.global, options.icp);
      r.fitness = found.fitness;
      r.inlier_rmse_m = found.inlier_rmse_m;
      r.T_model_view = found.T_target_source;
      if (v.has_pose && !(found.fitness >= found.initial_fitness + 0.02 ||
                          (found.inlier_rmse_m <= 0.9 * found.initial_rmse_m &&
                           found.fitness >= found.initial_fitness))) {
        r.method = ViewMethod::icp_no_gain;
        r.fitness = found.initial_fitness;
        r.inlier_rmse_m = found.initial_rmse_m;
        r.T_model_view = Pose::Identity();
      }
      // Refused only when even ICP's best fit is poor: a pose kept as given
      // may fit loosely where the views barely overlap.
      if (std::max(found.fitness, r.fitness) < options.min_fitness) {
        r.refusal = ViewRefusal::low_fitness;
        continue;
      }
    }
    const Pose T_model_camera = r.T_model_view * v.T_world_camera;
    View view{transformed(v.cloud, r.T_model_view), T_model_camera.translation(),
              T_model_camera.linear().col(2)};
    const PointCloud placed = transformed(source, r.T_model_view);
    target.points.insert(target.points.end(), placed.points.begin(), placed.points.end());
    target.normals.insert(target.normals.end(), placed.normals.begin(), placed.normals.end());
    accepted[i] = std::move(view);
  }
}

// Every view with every other at once (recon::register_jointly), when all
// have poses. A view fitting the others worse than `min_fitness` before and
// after is refused, and the rest are solved again without it.
void register_all_at_once(const std::vector<CapturedView>& views,
                          const RegisterViewsOptions& options,
                          std::vector<ViewRegistration>& reports,
                          std::vector<std::optional<View>>& accepted, Progress* progress) {
  const double grid = options.icp.max_correspondence_m.back();
  JointOptions joint;
  joint.max_correspondence_m = options.icp.max_correspondence_m;
  joint.max_iterations = options.icp.max_iterations;
  joint.half_correction_noise_m = options.half_correction_noise_m;
  std::vector<size_t> in;  // the views still in the problem
  for (size_t i = 0; i < views.size(); ++i) {
    reports[i].index = i;
    reports[i].has_pose = true;
    if (views[i].cloud.points.empty()) {
      reports[i].method = ViewMethod::none;
      reports[i].refusal = ViewRefusal::no_points;
    } else {
      in.push_back(i);
    }
  }
  std::vector<JointView> samples(views.size());
  for (size_t i : in) {
    report_progress(progress, "register", i, views.size());
    const Eigen::Vector3d camera = views[i].T_world_camera.translation();
    samples[i] = {oriented_sample(views[i].cloud, grid, options.icp.normal_radius_m, camera),
                  views[i].noise_m};
  }
  for (bool refused = true; refused && !in.empty();) {
    std::vector<JointView> problem;
    for (size_t i : in) problem.push_back(samples[i]);
    const JointResult found = register_jointly(problem, joint);
    std::vector<size_t> kept;
    refused = false;
    // The view with the most points is kept however it fits, as the first
    // view is one at a time: the model is never empty for want of overlap.
    const size_t largest = static_cast<size_t>(
        std::max_element(in.begin(), in.end(),
                         [&](size_t a, size_t b) {
                           return views[a].cloud.points.size() < views[b].cloud.points.size();
                         }) -
        in.begin());
    for (size_t k = 0; k < in.size(); ++k) {
      ViewRegistration& r = reports[in[k]];
      r.method = in.size() > 1 ? ViewMethod::joint : ViewMethod::as_given;
      r.fitness = found.fitness[k];
      r.inlier_rmse_m = found.rmse_m[k];
      r.T_model_view = found.corrections[k];
      if (k != largest &&
          std::max(found.fitness[k], found.initial_fitness[k]) < options.min_fitness) {
        r.refusal = ViewRefusal::low_fitness;
        refused = true;
      } else {
        kept.push_back(in[k]);
      }
    }
    in = std::move(kept);
  }
  for (size_t i : in) {
    const ViewRegistration& r = reports[i];
    const Pose T_model_camera = r.T_model_view * views[i].T_world_camera;
    accepted[i] = View{transformed(views[i].cloud, r.T_model_view), T_model_camera.translation(),
                       T_model_camera.linear().col(2)};
  }
}

}  // namespace

RegisteredViews register_views(const std::vector<CapturedView>& views,
                               const RegisterViewsOptions& options, Progress* progress) {
  if (options.icp.max_correspondence_m.empty())
    throw OptionError("icp.max_correspondence", "needs at least one distance");
  if (!(options.min_fitness >= 0 && options.min_fitness <= 1))
    throw OptionError("min_fitness",
                      "must be in [0, 1], got " + std::to_string(options.min_fitness));
  RegisteredViews out;
  out.reports.resize(views.size());
  std::vector<std::optional<View>> accepted(views.size());
  const bool all_posed =
      std::all_of(views.begin(), views.end(), [](const CapturedView& v) { return v.has_pose; });
  if (all_posed && options.refine)
    register_all_at_once(views, options, out.reports, accepted, progress);
  else
    register_one_at_a_time(views, options, out.reports, accepted, progress);
  // Outputs in input order.
  bool has_uncolored = false;
  for (size_t i = 0; i < views.size(); ++i) {
    if (!accepted[i]) continue;
    View& view = *accepted[i];
    out.merged.points.insert(out.merged.points.end(), view.cloud.points.begin(),
                             view.cloud.points.end());
    out.merged.colors.insert(out.merged.colors.end(), view.cloud.colors.begin(),
                             view.cloud.colors.end());
    if (view.cloud.colors.empty() && !has_uncolored) {
      has_uncolored = true;
      out.first_uncolored = i;
    }
    out.views.push_back(std::move(view));
  }
  PointCloud& merged_out = out.merged;
  if (merged_out.colors.empty()) {
    out.colors = MergedColors::none;
  } else if (has_uncolored) {
    merged_out.colors.clear();
    out.colors = MergedColors::dropped;
  } else {
    out.colors = MergedColors::kept;
  }
  return out;
}

}  // namespace nde5d::recon
