#include "nde5d/recon/multi_view.hpp"

#include <algorithm>
#include <optional>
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
  out.reports.resize(views.size());
  std::vector<size_t> order(views.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (std::all_of(views.begin(), views.end(), [](const CapturedView& v) { return v.has_pose; }))
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return views[a].cloud.points.size() > views[b].cloud.points.size();
    });
  PointCloud merged;  // registration target, in processing order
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
    if (merged.points.empty()) {
      r.method = v.has_pose ? ViewMethod::as_given : ViewMethod::defines_frame;
    } else if (v.has_pose && !options.refine) {
      r.method = ViewMethod::as_given;
    } else {
      const PointCloud source = voxel_downsample(PointCloud{v.cloud.points, {}, {}}, grid);
      const PointCloud target = voxel_downsample(merged, grid);
      r.method = v.has_pose ? ViewMethod::icp : ViewMethod::global;
      const RegistrationResult found =
          v.has_pose ? refine_icp(source, target, Pose::Identity(), options.icp)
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
    merged.points.insert(merged.points.end(), view.cloud.points.begin(), view.cloud.points.end());
    accepted[i] = std::move(view);
  }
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
