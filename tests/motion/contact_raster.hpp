#pragma once
// Shared by the linker's and the certificate's contact tests: a 0.1 m square
// raster from 0.8 m above, planned with every default (plan.standoff 0: a
// contact probe) and its rows in zigzag order.

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/approach.hpp"
#include "nde5d/plan/planner.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::motion {

inline Toolpath contact_raster(const Mesh& mesh, int rows, int cols) {
  plan::Approach a;
  a.T_world_approach = plan::look_at_frame({0, 0, 0.8}, {0, 0, 0}, {0, 1, 0}, "test");
  a.width_m = 0.1;
  a.height_m = 0.1;
  a.resolution = std::array{rows, cols};
  plan::PlanOptions po;
  po.approaches = {a};
  const raycast::Scene scene(mesh);
  return order::order_rows(plan::plan_toolpath(&mesh, &scene, po).path, {});
}

}  // namespace nde5d::motion
