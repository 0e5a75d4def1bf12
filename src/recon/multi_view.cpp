#include "nde5d/recon/multi_view.hpp"

#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/recon/clean.hpp"

namespace nde5d::recon {

namespace {

PointCloud transformed(const PointCloud& c, const Pose& T) {
  PointCloud out = c;
  for (auto& p : out.points) p = T * p;
  for (auto& n : out.normals) n = T.linear() * n;
  return out;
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

  RegisteredViews out;
  PointCloud& merged = out.merged;
  bool has_uncolored = false;
  for (size_t i = 0; i < views.size(); ++i) {
    report_progress(progress, "register", i, views.size());
    const CapturedView& v = views[i];
    ViewRegistration& r = out.reports.emplace_back();
    r.index = i;
    r.has_pose = v.has_pose;
    if (v.cloud.points.empty()) {
      r.method = ViewMethod::none;
      r.refusal = ViewRefusal::no_points;
      continue;
    }
    if (merged.points.empty()) {
      r.method = v.has_pose ? ViewMethod::as_given : ViewMethod::defines_frame;
    } else if (v.has_pose && !options.refine) {
      r.method = ViewMethod::as_given;
    } else {
      const PointCloud source = voxel_downsample(v.cloud, grid);
      // Until a view without colours arrives, only some merged points have
      // them; registration needs the points alone.
      const bool partial_colors = !merged.colors.empty() && merged.colors.size() != merged.points.size();
      const PointCloud target =
          partial_colors ? voxel_downsample(PointCloud{merged.points, {}, {}}, grid)
                         : voxel_downsample(merged, grid);
      r.method = v.has_pose ? ViewMethod::icp : ViewMethod::global;
      const RegistrationResult found =
          v.has_pose ? refine_icp(source, target, Pose::Identity(), options.icp)
                     : register_global(source, target, options.global, options.icp);
      r.fitness = found.fitness;
      r.inlier_rmse_m = found.inlier_rmse_m;
      r.T_model_view = found.T_target_source;
      if (found.fitness < options.min_fitness) {
        r.refusal = ViewRefusal::low_fitness;
        continue;
      }
    }
    const Pose T_model_camera = r.T_model_view * v.T_world_camera;
    View view{transformed(v.cloud, r.T_model_view), T_model_camera.translation(),
              T_model_camera.linear().col(2)};
    merged.points.insert(merged.points.end(), view.cloud.points.begin(), view.cloud.points.end());
    merged.colors.insert(merged.colors.end(), view.cloud.colors.begin(), view.cloud.colors.end());
    if (view.cloud.colors.empty() && !has_uncolored) {
      has_uncolored = true;
      out.first_uncolored = i;
    }
    out.views.push_back(std::move(view));
  }
  if (merged.colors.empty()) {
    out.colors = MergedColors::none;
  } else if (has_uncolored) {
    merged.colors.clear();
    out.colors = MergedColors::dropped;
  } else {
    out.colors = MergedColors::kept;
  }
  return out;
}

}  // namespace nde5d::recon
