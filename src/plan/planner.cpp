#include "nde5d/plan/planner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "nde5d/core/error.hpp"
#include "nde5d/plan/slice.hpp"

namespace nde5d::plan {

namespace {

bool is_rotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

std::string fmt_count(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

void validate(const PlanOptions& options, bool has_mesh, const std::string& prefix) {
  if (options.approaches.empty())
    throw OptionError(prefix + ".approaches", "at least one approach is needed");
  if (!std::isfinite(options.standoff_m) || options.standoff_m < 0.0)
    throw OptionError(prefix + ".standoff",
                      "must be a finite length >= 0, got " + fmt_count(options.standoff_m));
  if (!(options.crease_angle_rad >= 0.0 && options.crease_angle_rad <= std::numbers::pi))
    throw OptionError(prefix + ".crease_angle", "must lie in [0, 180] degrees");
  if (options.orientation == Orientation::fixed && !is_rotation(options.fixed_R_world_tool))
    throw OptionError(prefix + ".fixed_rotation", "is not a rotation");
  const bool has_gantry =
      std::any_of(options.approaches.begin(), options.approaches.end(),
                  [](const Approach& a) { return a.mode == ApproachMode::gantry; });
  if (options.coverage.min_fraction && has_gantry)
    throw OptionError(prefix + ".coverage.min_coverage",
                      "coverage is measured on the part's mesh; gantry approaches have none");
  if (options.coverage.min_fraction && !can_measure_coverage(options))
    throw OptionError(prefix + ".coverage.footprint",
                      "is needed with min_coverage: no approach has a step to derive it from");
  double total_rays = 0.0;
  for (size_t i = 0; i < options.approaches.size(); ++i) {
    const Approach& a = options.approaches[i];
    const std::string field = prefix + ".approaches[" + std::to_string(i) + "]";
    if (!a.T_world_approach.matrix().allFinite() || !is_rotation(a.T_world_approach.linear()))
      throw OptionError(field, "the approach frame is not a finite rigid transform");
    if (!std::isfinite(a.width_m) || !std::isfinite(a.height_m) || a.width_m < 0.0 ||
        a.height_m < 0.0)
      throw OptionError(field + ".size", "width and height must be finite and >= 0");
    if (a.resolution.has_value() == a.step_m.has_value())
      throw OptionError(field, "give exactly one of resolution and step");
    if (a.resolution && ((*a.resolution)[0] < 1 || (*a.resolution)[1] < 1))
      throw OptionError(field + ".resolution", "needs at least 1 x 1 points, got " +
                                                   std::to_string((*a.resolution)[0]) + " x " +
                                                   std::to_string((*a.resolution)[1]));
    if (a.step_m && !((*a.step_m)[0] > 0.0 && (*a.step_m)[1] > 0.0 &&
                      std::isfinite((*a.step_m)[0]) && std::isfinite((*a.step_m)[1])))
      throw OptionError(field + ".step", "both steps must be finite and > 0");
    if (!(a.edge_margin_m >= 0.0) || 2.0 * a.edge_margin_m > std::min(a.width_m, a.height_m))
      throw OptionError(field + ".edge_margin", "must be >= 0 and at most half of each side, got " +
                                                    fmt_count(a.edge_margin_m));
    if (!a.region.empty()) {
      if (a.region.size() < 3)
        throw OptionError(field + ".region", "a polygon needs at least 3 corners, got " +
                                                 std::to_string(a.region.size()));
      for (const Eigen::Vector2d& p : a.region)
        if (!p.allFinite()) throw OptionError(field + ".region", "corners must be finite");
    }
    if (a.has_face_region() && a.mode == ApproachMode::gantry)
      throw OptionError(field + (a.region_mesh ? ".region_mesh" : ".faces"),
                        "a gantry approach has no mesh to take faces from");
    if (a.mode == ApproachMode::raycast) {
      if (!has_mesh)
        throw OptionError(
            field,
            "a raycast approach needs a mesh (mesh.path, or in a run a reconstruct: section)");
      if (!(a.max_distance_m > 0.0)) throw OptionError(field + ".max_distance", "must be > 0");
    }
    const auto [rows, cols] = grid_counts(a);
    const double rays = rows * cols;
    total_rays += rays;
    if (total_rays > kMaxRaysPerJob)
      throw OptionError(field + (a.resolution ? ".resolution" : ".step"),
                        fmt_count(rows) + " x " + fmt_count(cols) + " = " + fmt_count(rays) +
                            " rays; a job may cast at most " + fmt_count(kMaxRaysPerJob) +
                            " (split it into several jobs)");
  }
}

bool can_measure_coverage(const PlanOptions& options) {
  if (options.coverage.footprint_m || options.coverage.ellipse_m) return true;
  for (const Approach& a : options.approaches)
    for (const double step : surface_steps(a))
      if (step > 0.0) return true;
  return false;
}

PlanResult plan_toolpath(const Mesh* mesh, const raycast::Scene* scene,
                         const PlanOptions& options) {
  validate(options, mesh != nullptr && scene != nullptr);
  for (size_t i = 0; i < options.approaches.size(); ++i) {
    const Approach& a = options.approaches[i];
    const std::string field = "plan.approaches[" + std::to_string(i) + "]";
    if (a.has_face_region() && !a.face_mask)
      throw OptionError(field + (a.region_mesh ? ".region_mesh" : ".faces"),
                        "not resolved against the part's mesh (resolve_face_regions)");
    if (a.face_mask && a.face_mask->size() != mesh->triangles.size())
      throw OptionError(field + ".faces", "marks " + std::to_string(a.face_mask->size()) +
                                              " faces, the mesh has " +
                                              std::to_string(mesh->triangles.size()));
  }
  PlanResult result;
  for (size_t i = 0; i < options.approaches.size(); ++i) {
    const Approach a = inside_margin(options.approaches[i]);
    const int segment = static_cast<int>(i);
    std::vector<Waypoint>& out = result.path.waypoints;
    const size_t first = out.size();
    if (a.mode == ApproachMode::gantry)
      result.approaches.push_back(plan_gantry_grid(a, options, segment, out));
    else if (options.method == Method::slice)
      result.approaches.push_back(plan_slices(*mesh, *scene, a, options, segment, out));
    else if (options.spacing == Spacing::surface)
      result.approaches.push_back(plan_ray_grid_surface(*mesh, *scene, a, options, segment, out));
    else
      result.approaches.push_back(plan_ray_grid(*mesh, *scene, a, options, segment, out));
    if (a.face_mask)
      result.approaches.back().region_faces =
          std::count(a.face_mask->begin(), a.face_mask->end(), 1);
    const bool slices = a.mode == ApproachMode::raycast && options.method == Method::slice;
    if ((!a.region.empty() || a.face_mask) && !slices) {
      // Outside the polygon or the face set: dropped in place, so a row
      // keeps its col numbering and a gap across the region's border is a
      // gap. (The slicer cuts its rows at the border itself.)
      const auto outside = std::remove_if(
          out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
          [&](const Waypoint& w) { return !in_region(a, w.u, w.v) || !in_face_region(a, w.face); });
      result.approaches.back().outside_region = std::distance(outside, out.end());
      result.approaches.back().hits -= result.approaches.back().outside_region;
      out.erase(outside, out.end());
    }
  }
  if (mesh != nullptr && scene != nullptr) {
    const auto [lo, hi] = bounding_box(*mesh);
    claim_shared_surface(*scene, options.approaches, options.standoff_m,
                         1e-5 * std::max((hi - lo).norm(), 1e-3), result.path.waypoints,
                         result.approaches);
  }
  return result;
}

}  // namespace nde5d::plan
