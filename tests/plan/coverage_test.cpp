// Coverage and spacing measured on the mesh: the region each approach
// sees, the share its readings' footprints cover, the largest gap, and the
// spacing on the surface against the requested step.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/plan/coverage.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::plan {
namespace {

using V = Eigen::Vector3d;

Approach from_above(const V& centre, double width, double height, double between_rows,
                    double along) {
  Approach a;
  a.T_world_approach = look_at_frame(centre + V(0, 0, 1), centre, V::UnitY(), "test");
  a.width_m = width;
  a.height_m = height;
  a.step_m = std::array{between_rows, along};
  return a;
}

struct Planned {
  Toolpath path;
  CoverageReport coverage;
};

Planned plan_and_measure(const Mesh& mesh, const std::vector<Approach>& approaches,
                         const CoverageOptions& o = {}) {
  const raycast::Scene scene(mesh);
  PlanOptions po;
  po.approaches = approaches;
  po.standoff_m = 0.005;
  Planned p;
  p.path = plan_toolpath(&mesh, &scene, po).path;
  p.coverage = measure_coverage(mesh, scene, approaches, p.path, po.standoff_m, o);
  return p;
}

// Plates of several sizes, triangulations and steps: the default footprint
// (0.75 x the larger step) covers every grid, and the spacing on a flat
// plate is the step.
TEST(Coverage, AGridOnAFlatPlateCoversItWithTheDefaultFootprint) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> size(0.05, 0.4), step(0.002, 0.01);
  std::uniform_int_distribution<int> cells(1, 30);
  for (int trial = 0; trial < 8; ++trial) {
    SCOPED_TRACE(trial);
    const double w = size(rng), h = size(rng);
    const Mesh plate = fixtures::plane(w, h, cells(rng), cells(rng));
    const double across = step(rng), along = step(rng);
    // The rectangle inside the plate, a whole number of steps.
    const double rw = across * std::floor(0.9 * w / across);
    const double rh = along * std::floor(0.9 * h / along);
    const Planned p = plan_and_measure(plate, {from_above(V::Zero(), rw, rh, across, along)});
    const CoverageReport& c = p.coverage;
    EXPECT_NEAR(c.footprint_m, 0.75 * std::max(across, along), 1e-12);
    EXPECT_GE(c.fraction, 0.995);
    EXPECT_NEAR(c.region_area_m2, rw * rh, 0.02 * rw * rh);
    EXPECT_NEAR(c.along.mean_m, along, 1e-9);
    EXPECT_NEAR(c.across.mean_m, across, 1e-9);
    EXPECT_LT(c.along.max_deviation, 1e-6);
    EXPECT_LT(c.across.max_deviation, 1e-6);
    double best = 1e9;
    for (const Waypoint& w : p.path.waypoints)
      best = std::min(best, (w.T_world_tool.translation() + 0.005 * w.T_world_tool.linear().col(2) -
                             c.largest_gap_at)
                                .norm());
    EXPECT_EQ(c.largest_gap_m, 0.0)
        << "brute " << best << " " << c.largest_gap_at.transpose() << " rect " << rw << " x " << rh
        << " steps " << across << " " << along << " fp " << c.footprint_m;
  }
}

// A missing row leaves a strip no footprint reaches: its width is twice
// (half the doubled gap - the footprint).
TEST(Coverage, AMissingRowIsAGapOfTheRightWidth) {
  const Mesh plate = fixtures::plane(0.3, 0.3, 6, 6);
  const Approach a = from_above(V::Zero(), 0.2, 0.2, 0.005, 0.002);
  const raycast::Scene scene(plate);
  PlanOptions po;
  po.approaches = {a};
  po.standoff_m = 0.005;
  Toolpath path = plan_toolpath(&plate, &scene, po).path;
  std::erase_if(path.waypoints, [](const Waypoint& w) { return w.row == 20; });
  const CoverageReport c = measure_coverage(plate, scene, {a}, path, 0.005, {});
  // Footprint 3.75 mm; readings 10 mm apart across the hole: a 2.5 mm strip.
  EXPECT_NEAR(c.largest_gap_m, 0.0025, 0.0012);
  const double strip = 0.0025 * 0.2 / (0.2 * 0.2);  // its share of the region
  EXPECT_NEAR(c.fraction, 1.0 - strip, 0.3 * strip);
  EXPECT_NEAR(c.largest_gap_at.y(), 0.0, 1e-9 + 0.1);
  EXPECT_NEAR(c.largest_gap_at.x(), -0.1 + 20 * 0.005, 0.0015);
}

// A closed box from above: only its top is the region (its sides face
// sideways, its bottom away); a plate hidden under another is not either.
TEST(Coverage, TheRegionIsWhatTheApproachSees) {
  const Mesh box = fixtures::box({-0.1, -0.1, 0.0}, {0.1, 0.1, 0.05});
  const Planned boxed = plan_and_measure(box, {from_above(V(0, 0, 0.05), 0.3, 0.3, 0.005, 0.005)});
  EXPECT_NEAR(boxed.coverage.region_area_m2, 0.04, 1e-6);
  EXPECT_GE(boxed.coverage.fraction, 0.995);

  Mesh stacked = fixtures::plane(0.2, 0.2, 4, 4);
  Mesh lower = fixtures::plane(0.4, 0.4, 4, 4);
  for (V& v : lower.vertices) v.z() -= 0.05;
  fixtures::append(stacked, lower);
  const Planned p = plan_and_measure(stacked, {from_above(V::Zero(), 0.1, 0.1, 0.005, 0.005)});
  EXPECT_NEAR(p.coverage.region_area_m2, 0.01, 1e-6);  // the upper plate's part only
  EXPECT_GE(p.coverage.fraction, 0.995);
}

// A footprint far smaller than the grid covers a known share: disks of
// radius r on a 5 mm x 5 mm grid cover pi r^2 / 25 mm^2.
TEST(Coverage, ASmallFootprintCoversTheShareOfItsDisks) {
  const Mesh plate = fixtures::plane(0.3, 0.3, 3, 3);
  CoverageOptions o;
  o.footprint_m = 0.001;
  const Planned p = plan_and_measure(plate, {from_above(V::Zero(), 0.2, 0.2, 0.005, 0.005)}, o);
  const double expected = 3.14159265358979 * 1e-6 / 25e-6;
  EXPECT_NEAR(p.coverage.fraction, expected, 0.1 * expected);
  EXPECT_GT(p.coverage.largest_gap_m, 0.0);
}

// A closed part seen from six sides: each surface point is claimed by the
// approach that sees it most squarely, so the approaches' rows do not lie
// over one another, and together they cover the whole part.
TEST(Coverage, SixApproachesAroundAClosedPartShareItWithoutOverlap) {
  const double radius = 0.1, step = 0.008;
  const Mesh sphere = fixtures::icosphere(radius, 5);
  const raycast::Scene scene(sphere);
  std::vector<Approach> around;
  for (const V& d :
       std::vector<V>{V(0, 0, 1), V(0, 0, -1), V(1, 0, 0), V(-1, 0, 0), V(0, 1, 0), V(0, -1, 0)}) {
    Approach a;
    const V up = std::abs(d.z()) > 0.5 ? V::UnitY() : V::UnitZ();
    a.T_world_approach = look_at_frame(0.5 * d, V::Zero(), up, "test");
    a.width_m = a.height_m = 2.2 * radius;
    a.step_m = std::array{step, step};
    around.push_back(a);
  }
  PlanOptions po;
  po.approaches = around;
  po.standoff_m = 0.005;
  po.method = Method::slice;
  const PlanResult planned = plan_toolpath(&sphere, &scene, po);
  long claimed = 0;
  for (const ApproachStats& s : planned.approaches) claimed += s.claimed_by_other;
  EXPECT_GT(claimed, 0);
  const CoverageReport c = measure_coverage(sphere, scene, around, planned.path, 0.005, {});
  EXPECT_GE(c.fraction, 0.995) << "largest gap " << c.largest_gap_m << " at "
                               << c.largest_gap_at.transpose();
  // Waypoints near another approach's waypoint: only along the claims'
  // borders. Without claiming every point of the sphere lies in two or
  // three approaches' rows.
  std::vector<V> points;
  for (const Waypoint& w : planned.path.waypoints)
    points.push_back(w.T_world_tool.translation() + 0.005 * w.T_world_tool.linear().col(2));
  size_t crowded = 0;
  for (size_t i = 0; i < points.size(); ++i)
    for (size_t j = 0; j < points.size(); ++j)
      if (planned.path.waypoints[i].segment != planned.path.waypoints[j].segment &&
          (points[i] - points[j]).norm() < 0.5 * step) {
        ++crowded;
        break;
      }
  EXPECT_LT(static_cast<double>(crowded), 0.05 * static_cast<double>(points.size()));
  // About one waypoint per step^2 of the sphere's area.
  const double expected = 4.0 * 3.14159265358979 * radius * radius / (step * step);
  EXPECT_NEAR(static_cast<double>(points.size()), expected, 0.15 * expected);
}

// Every planner keeps its rows and row ends the edge margin inside the
// rectangle, never past it; a grid by resolution puts them exactly there.
TEST(Region, RowsStartAndEndTheEdgeMarginInside) {
  const Mesh plate = fixtures::plane(0.4, 0.4, 7, 5);
  const raycast::Scene scene(plate);
  for (const double margin : {0.0, 0.003, 0.0125}) {
    for (const bool by_resolution : {false, true}) {
      Approach a = from_above(V::Zero(), 0.2, 0.15, 0.006, 0.004);
      a.edge_margin_m = margin;
      if (by_resolution) {
        a.step_m.reset();
        a.resolution = std::array{11, 17};
      }
      for (const auto& [method, spacing] : {std::pair{Method::ray_grid, Spacing::plane},
                                            {Method::ray_grid, Spacing::surface},
                                            {Method::slice, Spacing::plane}}) {
        SCOPED_TRACE(std::to_string(margin) + (by_resolution ? " resolution " : " step ") +
                     std::to_string(static_cast<int>(method)) +
                     std::to_string(static_cast<int>(spacing)));
        PlanOptions po;
        po.approaches = {a};
        po.method = method;
        po.spacing = spacing;
        const Toolpath path = plan_toolpath(&plate, &scene, po).path;
        ASSERT_FALSE(path.waypoints.empty());
        double u_lo = 1e9, u_hi = -1e9, v_lo = 1e9, v_hi = -1e9;
        for (const Waypoint& w : path.waypoints) {
          u_lo = std::min(u_lo, w.u), u_hi = std::max(u_hi, w.u);
          v_lo = std::min(v_lo, w.v), v_hi = std::max(v_hi, w.v);
        }
        EXPECT_GE(u_lo, -0.1 + margin - 1e-9);
        EXPECT_LE(u_hi, 0.1 - margin + 1e-9);
        EXPECT_GE(v_lo, -0.075 + margin - 1e-9);
        EXPECT_LE(v_hi, 0.075 - margin + 1e-9);
        if (by_resolution) {
          EXPECT_NEAR(u_lo, -0.1 + margin, 1e-9);
          EXPECT_NEAR(u_hi, 0.1 - margin, 1e-9);
          EXPECT_NEAR(v_lo, -0.075 + margin, 1e-9);
          EXPECT_NEAR(v_hi, 0.075 - margin, 1e-9);
        }
      }
    }
  }
}

// A triangular region on a plate: no waypoint outside it, the coverage
// region is the triangle, and its readings cover it but for the slivers
// between its slanted edge and the rows' last points.
TEST(Region, APolygonRegionIsScannedAndMeasuredAlone) {
  const Mesh plate = fixtures::plane(0.4, 0.4, 3, 3);
  const raycast::Scene scene(plate);
  Approach a = from_above(V::Zero(), 0.3, 0.3, 0.005, 0.005);
  a.region = {{-0.1, -0.1}, {0.12, -0.1}, {-0.1, 0.12}};
  for (const auto& [method, spacing] :
       {std::pair{Method::ray_grid, Spacing::plane}, std::pair{Method::ray_grid, Spacing::surface},
        std::pair{Method::slice, Spacing::plane}}) {
    SCOPED_TRACE(static_cast<int>(method) * 2 + static_cast<int>(spacing));
    PlanOptions po;
    po.approaches = {a};
    po.method = method;
    po.spacing = spacing;
    const PlanResult planned = plan_toolpath(&plate, &scene, po);
    ASSERT_FALSE(planned.path.waypoints.empty());
    for (const Waypoint& w : planned.path.waypoints) {
      EXPECT_GE(w.u, -0.1 - 1e-9);
      EXPECT_GE(w.v, -0.1 - 1e-9);
      EXPECT_LE(w.u + w.v, 0.02 + 1e-9);
    }
    if (spacing == Spacing::plane && method == Method::ray_grid) {
      EXPECT_GT(planned.approaches[0].outside_region, 0);
      for (const Waypoint& w : planned.path.waypoints)
        EXPECT_TRUE(in_region(a, w.u, w.v)) << w.u << " " << w.v;
    } else {
      // Slices and surface-spaced rows are cut at the polygon: the first row
      // on its left edge, each row from its bottom edge to within half a
      // step of its slanted one.
      EXPECT_EQ(planned.approaches[0].outside_region, 0);
      EXPECT_NEAR(planned.path.waypoints.front().u, -0.1, 1e-9);
      for (size_t i = 0; i < planned.path.waypoints.size(); ++i) {
        const Waypoint& w = planned.path.waypoints[i];
        const bool first = i == 0 || planned.path.waypoints[i - 1].row != w.row;
        const bool last =
            i + 1 == planned.path.waypoints.size() || planned.path.waypoints[i + 1].row != w.row;
        if (first) {
          EXPECT_NEAR(w.v, -0.1, 1e-9) << "row " << w.row;
        }
        if (last) {
          EXPECT_GE(w.u + w.v, 0.02 - 0.0025 - 1e-9) << "row " << w.row;
        }
      }
    }
    const CoverageReport c = measure_coverage(plate, scene, {a}, planned.path, 0.0, {});
    EXPECT_NEAR(c.region_area_m2, 0.5 * 0.22 * 0.22, 0.01 * 0.5 * 0.22 * 0.22);
    EXPECT_GE(c.fraction, 0.97);
  }
}

// A closed hollow box (an inner cavity, wound inward) scanned from above
// and its four sides, by each planner: every outer face it shows is
// covered, no waypoint lies on the cavity or the bottom, and each face's
// waypoints come from the one approach that faces it.
TEST(Coverage, FiveApproachesAroundAHollowBoxCoverItsOuterFaces) {
  Mesh box = fixtures::box({-0.1, -0.1, 0.0}, {0.1, 0.1, 0.1});
  Mesh cavity = fixtures::box({-0.08, -0.08, 0.02}, {0.08, 0.08, 0.08});
  for (Eigen::Vector3i& t : cavity.triangles) std::swap(t[1], t[2]);
  fixtures::append(box, cavity);
  const raycast::Scene scene(box);
  std::vector<Approach> around;
  for (const V& d : std::vector<V>{V(0, 0, 1), V(1, 0, 0), V(-1, 0, 0), V(0, 1, 0), V(0, -1, 0)}) {
    Approach a;
    const V centre(0, 0, 0.05);
    a.T_world_approach = look_at_frame(centre + 0.5 * d, centre,
                                       std::abs(d.z()) > 0.5 ? V::UnitY() : V::UnitZ(), "test");
    a.width_m = a.height_m = 0.24;
    a.step_m = std::array{0.006, 0.004};
    around.push_back(a);
  }
  for (const auto& [method, spacing] : {std::pair{Method::ray_grid, Spacing::plane},
                                        {Method::ray_grid, Spacing::surface},
                                        {Method::slice, Spacing::plane}}) {
    SCOPED_TRACE(static_cast<int>(method) * 10 + static_cast<int>(spacing));
    PlanOptions po;
    po.approaches = around;
    po.method = method;
    po.spacing = spacing;
    const Toolpath path = plan_toolpath(&box, &scene, po).path;
    ASSERT_GT(path.waypoints.size(), 1000u);
    std::map<int, std::set<int>> face_segments;  // outer face (axis, side) -> segments
    for (const Waypoint& w : path.waypoints) {
      const V p = w.T_world_tool.translation();  // standoff 0: on the surface
      const bool on_top = std::abs(p.z() - 0.1) < 1e-6;
      const bool on_x = std::abs(std::abs(p.x()) - 0.1) < 1e-6;
      const bool on_y = std::abs(std::abs(p.y()) - 0.1) < 1e-6;
      ASSERT_TRUE(on_top || on_x || on_y) << "off the outer faces: " << p.transpose();
      // By its normal: a point on an edge lies on two faces.
      const V& n = w.normal;
      const int face = n.z() > 0.9             ? 4
                       : std::abs(n.x()) > 0.9 ? (n.x() > 0 ? 0 : 1)
                                               : (n.y() > 0 ? 2 : 3);
      ASSERT_GT(n.cwiseAbs().maxCoeff(), 0.9) << n.transpose();
      face_segments[face].insert(w.segment);
    }
    EXPECT_EQ(face_segments.size(), 5u);
    for (const auto& [face, segments] : face_segments) EXPECT_EQ(segments.size(), 1u) << face;
    const CoverageReport c = measure_coverage(box, scene, around, path, 0.0, {});
    EXPECT_NEAR(c.region_area_m2, 0.04 + 4 * 0.02, 1e-6);
    EXPECT_GE(c.fraction, 0.995);
  }
}

// A reading covers only its own side of the surface: a 1 mm plate seen
// from above and below, read from above only, is half covered; and an
// approach that sees nothing covers nothing.
TEST(Coverage, ReadingsCoverTheirOwnSideAndAnEmptyRegionNothing) {
  const Mesh plate = fixtures::box({-0.1, -0.1, 0.0}, {0.1, 0.1, 0.001});
  const raycast::Scene scene(plate);
  Approach above = from_above(V(0, 0, 0.001), 0.15, 0.15, 0.005, 0.005);
  Approach below = above;
  below.T_world_approach = look_at_frame(V(0, 0, -1), V::Zero(), V::UnitY(), "test");
  PlanOptions po;
  po.approaches = {above};
  const Toolpath top = plan_toolpath(&plate, &scene, po).path;
  const CoverageReport both = measure_coverage(plate, scene, {above, below}, top, 0.0, {});
  EXPECT_NEAR(both.fraction, 0.5, 0.01);

  Approach away = above;
  away.T_world_approach = look_at_frame(V(0, 0, 1), V(0, 0, 2), V::UnitY(), "test");
  const CoverageReport none = measure_coverage(plate, scene, {away}, Toolpath{}, 0.0, {});
  EXPECT_EQ(none.region_faces, 0u);
  EXPECT_EQ(none.fraction, 0.0);
}

// A line array's elliptical footprint, its long axis across the rows,
// covers a 5 mm x 2 mm grid whose cells a circle of its short semi-axis
// would not; turned along the rows, the same ellipse leaves strips.
TEST(Coverage, AnEllipticalFootprintCoversByItsAxesInTheToolFrame) {
  const Mesh plate = fixtures::plane(0.3, 0.3, 4, 4);
  const Planned across = plan_and_measure(plate, {from_above(V::Zero(), 0.2, 0.2, 0.005, 0.002)},
                                          {std::nullopt, {{0.0015, 0.0036}}, std::nullopt});
  EXPECT_GE(across.coverage.fraction, 0.995);
  EXPECT_EQ(across.coverage.footprint_axes_m[1], 0.0036);
  EXPECT_NEAR(across.coverage.row_overlap, 1.0 - 0.005 / 0.0072, 1e-6);
  const Planned along = plan_and_measure(plate, {from_above(V::Zero(), 0.2, 0.2, 0.005, 0.002)},
                                         {std::nullopt, {{0.0036, 0.0015}}, std::nullopt});
  EXPECT_LT(along.coverage.fraction, 0.8);
  EXPECT_GT(along.coverage.largest_gap_m, 0.0);
}

// With back_faces: keep, a plate wound the wrong way (its normals down) is
// planned from above and read from above: covered from that side.
TEST(Coverage, AKeptBackFaceIsCoveredFromTheSideItIsRead) {
  Mesh plate = fixtures::plane(0.3, 0.3, 3, 3);
  for (Eigen::Vector3i& t : plate.triangles) std::swap(t[1], t[2]);
  compute_vertex_normals(plate);
  const raycast::Scene scene(plate);
  const Approach a = from_above(V::Zero(), 0.2, 0.2, 0.005, 0.005);
  PlanOptions po;
  po.approaches = {a};
  po.back_faces = BackFaces::keep;
  const Toolpath path = plan_toolpath(&plate, &scene, po).path;
  ASSERT_FALSE(path.waypoints.empty());
  const CoverageReport c = measure_coverage(plate, scene, {a}, path, 0.0, {}, true);
  EXPECT_GE(c.fraction, 0.995);
}

// The part's edge a whole number of steps from the rectangle's: a slicing
// plane lands exactly on it, where no face is crossed. The row along that
// edge is cut beside it, not lost (it was: 97.5 % covered on the Noether
// wavy mesh, a step of its border unread).
TEST(Coverage, ASlicingPlaneOnThePartsEdgeKeepsItsRow) {
  Mesh plate = fixtures::plane(0.1, 0.1, 7, 9);
  for (V& v : plate.vertices) v += V(0.05, 0.05, 0.0);  // x, y in [0, 0.1]
  const raycast::Scene scene(plate);
  const Approach a = from_above(V::Zero(), 0.08, 0.08, 0.004, 0.002);
  PlanOptions po;
  po.approaches = {a};
  po.method = Method::slice;
  const PlanResult planned = plan_toolpath(&plate, &scene, po);
  ASSERT_FALSE(planned.path.waypoints.empty());
  double u_lo = 1.0;
  for (const Waypoint& w : planned.path.waypoints) u_lo = std::min(u_lo, w.u);
  EXPECT_LT(u_lo, 1e-6);
  EXPECT_GE(u_lo, 0.0);
  const CoverageReport c = measure_coverage(plate, scene, {a}, planned.path, 0.0, {});
  EXPECT_GE(c.fraction, 0.995);
}

TEST(Coverage, ABadFootprintIsRefusedByName) {
  const Mesh plate = fixtures::plane(0.3, 0.3, 3, 3);
  const raycast::Scene scene(plate);
  CoverageOptions o;
  o.footprint_m = -0.001;
  try {
    (void)measure_coverage(plate, scene, {from_above(V::Zero(), 0.2, 0.2, 0.005, 0.005)}, {}, 0.005,
                           o);
    ADD_FAILURE() << "accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("plan.coverage.footprint"), std::string::npos);
  }
}

}  // namespace
}  // namespace nde5d::plan
