#include "nde5d/plan/planner.hpp"
#include "nde5d/plan/surface_frame.hpp"

namespace nde5d::plan {

ApproachStats plan_gantry_grid(const Approach& approach, const PlanOptions& options, int segment,
                               std::vector<Waypoint>& out) {
  const Pose& T = approach.T_world_approach;
  const auto at = [&](int axis) {
    return axis_samples(
        axis == 0 ? approach.width_m : approach.height_m,
        approach.resolution ? std::optional((*approach.resolution)[static_cast<size_t>(axis)])
                            : std::nullopt,
        approach.step_m ? std::optional((*approach.step_m)[static_cast<size_t>(axis)])
                        : std::nullopt);
  };
  const std::vector<double> us = at(0), vs = at(1);
  const Eigen::Vector3d x = T.linear().col(0), y = T.linear().col(1), z = T.linear().col(2);
  const Eigen::Matrix3d R = options.orientation == Orientation::fixed ? options.fixed_R_world_tool
                                                                      : tool_rotation(-z, y, x);

  ApproachStats stats;
  stats.rays = static_cast<long>(us.size() * vs.size());
  stats.hits = stats.rays;
  stats.misses_per_row.assign(us.size(), 0);
  out.reserve(out.size() + us.size() * vs.size());
  for (size_t r = 0; r < us.size(); ++r)
    for (size_t c = 0; c < vs.size(); ++c) {
      Waypoint w;
      const Eigen::Vector3d surface = T.translation() + us[r] * x + vs[c] * y;
      w.T_world_tool.linear() = R;
      w.T_world_tool.translation() = surface - options.standoff_m * R.col(2);
      w.kind = WaypointKind::surface;
      w.segment = segment;
      w.row = static_cast<int>(r);
      w.col = static_cast<int>(c);
      w.u = us[r];
      w.v = vs[c];
      w.normal = z;
      out.push_back(w);
    }
  return stats;
}

}  // namespace nde5d::plan
