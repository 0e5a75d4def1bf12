#pragma once
// A seeded family of scans for the nde tests: a curved sheet of random
// curvature and tilt, a zigzag raster over part of it, and three flat-bottom
// holes at random places, simulated with a random clock offset.

#include <cmath>
#include <random>

#include "fixtures/shapes.hpp"
#include "nde5d/nde/simulate.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::testing {

struct ScanCase {
  Mesh mesh;
  std::unique_ptr<raycast::Scene> scene;
  Pose T_world_approach;
  Toolpath path;
  nde::SimulateOptions sim;
  double row_step_m = 0.003, point_step_m = 0.001;
  /// A surface point's (u, v) on the approach rectangle.
  [[nodiscard]] Eigen::Vector2d uv(const Eigen::Vector3d& p) const {
    return (T_world_approach.inverse() * p).head<2>();
  }
};

/// `wavy`: ripples of 4 mm and 30 mm wavelength on the sheet, so a row is
/// far from its chord. `row_step_m`: between the raster's rows.
inline ScanCase make_scan_case(unsigned seed, bool wavy = false, double row_step_m = 0.003) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  ScanCase c;
  c.row_step_m = row_step_m;
  const double a = 1.5 * U(rng), b = 1.5 * U(rng), tx = 0.15 * U(rng), ty = 0.15 * U(rng);
  c.mesh = fixtures::skirted_sheet(0.07, 0.06, 71, 61, [=](double x, double y) {
    const double ripple =
        wavy ? 0.004 * std::sin(2 * M_PI * x / 0.03) * std::cos(2 * M_PI * y / 0.03) : 0.0;
    return 0.03 + a * x * x + b * y * y + tx * x + ty * y + ripple;
  });
  c.scene = std::make_unique<raycast::Scene>(c.mesh);
  plan::Approach ap;
  ap.T_world_approach = plan::look_at_frame({0, 0, 0.5}, {0, 0, 0}, {0, 1, 0}, "approach");
  c.T_world_approach = ap.T_world_approach;
  ap.width_m = 0.081;
  ap.height_m = 0.07;
  ap.step_m = std::array<double, 2>{c.row_step_m, c.point_step_m};
  ap.max_distance_m = 1.0;
  plan::PlanOptions po;
  po.approaches = {ap};
  po.standoff_m = 0.005;
  c.path = order::order_rows(plan::plan_toolpath(&c.mesh, c.scene.get(), po).path,
                             order::RowOrder::zigzag);
  c.sim.seed = seed;
  c.sim.clock_offset_s = 0.01 + 0.05 * (U(rng) + 1) / 2;
  // Three holes apart from each other and from the raster's edges.
  std::vector<Eigen::Vector2d> at;
  while (at.size() < 3) {
    const Eigen::Vector2d p(0.03 * U(rng), 0.025 * U(rng));
    bool apart = true;
    for (const auto& q : at) apart = apart && (p - q).norm() > 0.025;
    if (!apart) continue;
    at.push_back(p);
    nde::Defect d;
    d.kind = nde::DefectKind::flat_bottom_hole;
    d.at = c.T_world_approach * Eigen::Vector3d(p.x(), p.y(), -0.45);
    d.diameter_m = 0.004 + 0.004 * (U(rng) + 1) / 2;
    d.depth_m = 0.001 + 0.002 * (U(rng) + 1) / 2;
    c.sim.defects.push_back(d);
  }
  return c;
}

}  // namespace nde5d::testing
