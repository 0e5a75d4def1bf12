#include "nde5d/recon/multi_view.hpp"

#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <optional>
#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/recon/clean.hpp"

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

// ICP brings every view into the frame of the first, whose own pose error
// then places the whole model; corrections that slide along a weakly held
// direction add up too. When every view has a pose, the model is moved by
// the inverse of the median correction instead (per component of the
// rotation vector and the translation), so that it sits where the poses put
// it: independent hand-eye errors cancel, and one grossly wrong pose, whose
// correction is large, does not move the model.
double median(std::vector<double> v) {
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  if (v.size() % 2 == 1) return v[m];
  return 0.5 * (v[m] + *std::max_element(v.begin(), v.begin() + static_cast<long>(m)));
}

void anchor_at_the_median_pose(const std::vector<CapturedView>& views,
                               std::vector<ViewRegistration>& reports,
                               std::vector<std::optional<View>>& accepted) {
  if (!std::all_of(views.begin(), views.end(), [](const CapturedView& v) { return v.has_pose; }))
    return;
  std::array<std::vector<double>, 6> parts;
  for (size_t i = 0; i < views.size(); ++i) {
    if (!accepted[i]) continue;
    const Eigen::AngleAxisd r(reports[i].T_model_view.linear());
    const Eigen::Vector3d w = r.angle() * r.axis();
    const Eigen::Vector3d t = reports[i].T_model_view.translation();
    for (int k = 0; k < 3; ++k) {
      parts[static_cast<size_t>(k)].push_back(w[k]);
      parts[static_cast<size_t>(k + 3)].push_back(t[k]);
    }
  }
  if (parts[0].size() < 2) return;
  Eigen::Vector3d w, t;
  for (int k = 0; k < 3; ++k) {
    w[k] = median(parts[static_cast<size_t>(k)]);
    t[k] = median(parts[static_cast<size_t>(k + 3)]);
  }
  Pose median_correction = Pose::Identity();
  if (w.norm() > 0)
    median_correction.linear() = Eigen::AngleAxisd(w.norm(), w / w.norm()).toRotationMatrix();
  median_correction.translation() = t;
  const Pose back = median_correction.inverse();
  for (size_t i = 0; i < views.size(); ++i) {
    if (!accepted[i]) continue;
    reports[i].T_model_view = back * reports[i].T_model_view;
    View& v = *accepted[i];
    v.cloud = transformed(v.cloud, back);
    v.camera_position = back * v.camera_position;
    v.camera_axis = back.linear() * v.camera_axis;
  }
}

IcpOptions with_noise(IcpOptions o, const CapturedView& v) {
  o.noise_m = v.noise_m;
  return o;
}

}  // namespace

RegisteredViews register_views(const std::vector<CapturedView>& views,
                               const RegisterViewsOptions& options, Progress* progress) {
  if (options.icp.max_correspondence_m.empty())
    throw OptionError("icp.max_correspondence", "needs at least one distance");
  if (!(options.min_fitness >= 0 && options.min_fitness <= 1))
    throw OptionError("min_fitness",
                      "must be in [0, 1], got " + std::to_string(options.min_fitness));
  // ICP against every merged point would grow with each view; a grid at the
  // finest correspondence distance keeps it linear.
  const double grid = options.icp.max_correspondence_m.back();
  IcpOptions known_pose = options.icp;
  known_pose.max_motion_noise_m = options.max_motion_noise_m;

  RegisteredViews out;
  out.reports.resize(views.size());
  std::vector<size_t> order(views.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (std::all_of(views.begin(), views.end(), [](const CapturedView& v) { return v.has_pose; }))
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return views[a].cloud.points.size() > views[b].cloud.points.size();
    });
  PointCloud target;  // the accepted views on the ICP grid, oriented, in processing order
  std::vector<std::optional<View>> accepted(views.size());
  for (size_t step = 0; step < order.size(); ++step) {
    report_progress(progress, "register", step, views.size());
    const size_t i = order[step];
    const CapturedView& v = views[i];
    ViewRegistration& r = out.reports[i];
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
  anchor_at_the_median_pose(views, out.reports, accepted);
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
