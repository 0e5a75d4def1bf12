// The linker: leads along the normal, retracts that keep clearance and are
// the shortest of the alternatives, cutting rows fixed, a fixed point of
// itself, and a clear error when nothing works.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "contact_raster.hpp"
#include "fixtures/cell.hpp"
#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/motion/link.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/planner.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::motion {
namespace {

LinkOptions base_options() {
  LinkOptions o;
  o.safety.probe = {0.005, 0.1, 0.0};
  o.safety.clearance_m = 0.005;
  o.safety.standoff_m = 0.005;
  o.lead_m = 0.02;
  return o;
}

Waypoint surface_at(const Eigen::Vector3d& surface_point, double standoff, int row, int col) {
  Waypoint w;
  w.T_world_tool = fixtures::tool_down(surface_point + standoff * Eigen::Vector3d::UnitZ());
  w.row = row;
  w.col = col;
  w.normal = Eigen::Vector3d::UnitZ();
  return w;
}

std::string describe(const Certificate& c) {
  std::string s;
  for (const Violation& v : c.violations) s += to_string(v) + "\n";
  return s;
}

// The real planner: one row along world x through the origin, seen from
// above, `points` over `length_m`, standoff 5 mm.
Toolpath planned_row(const Mesh& mesh, double length_m, int points, plan::Orientation orientation) {
  plan::Approach a;
  a.T_world_approach = plan::look_at_frame({0, 0, 0.5}, {0, 0, 0}, {1, 0, 0}, "test");
  a.width_m = 0.0;
  a.height_m = length_m;
  a.resolution = std::array{1, points};
  plan::PlanOptions po;
  po.standoff_m = 0.005;
  po.orientation = orientation;
  po.approaches = {a};
  const raycast::Scene scene(mesh);
  return plan::plan_toolpath(&mesh, &scene, po).path;
}

TEST(Link, LeadsRunAlongTheNormalAndHomeOpensAndClosesThePath) {
  const fixtures::RobotCell rc = fixtures::robot_cell();
  const Cell cell(rc.panel, {{"table", rc.table}, {"vice", rc.vice}});
  LinkOptions o = base_options();
  o.T_world_home = fixtures::tool_down({0.0, 0.0, 0.3});
  o.blend_radius_m = 0.003;
  const Toolpath scan = fixtures::cell_scan(rc, 0.005);
  const LinkResult r = link_toolpath(scan, cell, o);
  const auto& w = r.path.waypoints;
  ASSERT_GE(w.size(), scan.waypoints.size() + 2);
  EXPECT_EQ(w.front().kind, WaypointKind::home);
  EXPECT_EQ(w.back().kind, WaypointKind::home);
  ASSERT_EQ(r.blend_radius_m.size(), w.size());
  size_t rows = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    const bool exact = w[i].kind == WaypointKind::surface || w[i].kind == WaypointKind::home;
    EXPECT_EQ(r.blend_radius_m[i], exact ? 0.0 : 0.003) << i;
    if (w[i].kind != WaypointKind::approach) continue;
    ++rows;
    // Lead-in: lead straight above the first waypoint of the row, same rotation.
    ASSERT_EQ(w[i + 1].kind, WaypointKind::surface);
    const Eigen::Vector3d d = w[i].position() - w[i + 1].position();
    EXPECT_NEAR((d - 0.02 * w[i + 1].normal).norm(), 0.0, 1e-12);
    EXPECT_TRUE(w[i].T_world_tool.linear().isApprox(w[i + 1].T_world_tool.linear(), 1e-12));
  }
  EXPECT_EQ(rows, 14u);  // 5 + 3 + 3 + 3 rows, none split
  EXPECT_EQ(r.report.rows_entered, 14);
  // The surface waypoints are the scan's, in its order.
  std::vector<Waypoint> surface;
  std::copy_if(w.begin(), w.end(), std::back_inserter(surface),
               [](const Waypoint& x) { return x.kind == WaypointKind::surface; });
  ASSERT_EQ(surface.size(), scan.waypoints.size());
  for (size_t i = 0; i < surface.size(); ++i)
    EXPECT_TRUE(surface[i].T_world_tool.isApprox(scan.waypoints[i].T_world_tool, 0.0)) << i;
  const Certificate c = check_path(r.path, cell, o.safety);
  EXPECT_TRUE(c.ok()) << describe(c);
}

TEST(Link, LinkingItsOwnOutputChangesNothing) {
  const fixtures::RobotCell rc = fixtures::robot_cell();
  const Cell cell(rc.panel, {{"table", rc.table}, {"vice", rc.vice}});
  LinkOptions o = base_options();
  o.T_world_home = fixtures::tool_down({0.0, 0.35, 0.1});
  Toolpath scan = fixtures::cell_scan(rc, 0.005);
  // With a row across the ridge, so subdivision and splitting are in play.
  for (const double x : {-0.06, -0.03, 0.0, 0.03, 0.06}) {
    Waypoint w = surface_at({x, -0.14, x > -0.015 && x < 0.015 ? 0.05 : 0.02}, 0.005, 0, 0);
    w.segment = 7;
    scan.waypoints.push_back(w);
  }
  const LinkResult once = link_toolpath(scan, cell, o);
  const LinkResult twice = link_toolpath(once.path, cell, o);
  ASSERT_EQ(twice.path.waypoints.size(), once.path.waypoints.size());
  for (size_t i = 0; i < once.path.waypoints.size(); ++i) {
    const Waypoint& a = once.path.waypoints[i];
    const Waypoint& b = twice.path.waypoints[i];
    EXPECT_EQ(a.kind, b.kind) << i;
    EXPECT_EQ(a.segment, b.segment) << i;
    EXPECT_EQ(a.row, b.row) << i;
    EXPECT_TRUE(a.T_world_tool.isApprox(b.T_world_tool, 0.0)) << i;
  }
  EXPECT_EQ(twice.report.waypoints_inserted, 0);
  EXPECT_EQ(twice.report.rows_split, once.report.rows_split);
}

TEST(Link, RowAcrossTheRidgeIsSplitOrSubdividedAndCertified) {
  const fixtures::RobotCell rc = fixtures::robot_cell();
  const Cell cell(rc.panel, {{"table", rc.table}, {"vice", rc.vice}});
  // One row along x across the ridge, 5 points over 12 cm.
  const Toolpath planned = planned_row(rc.panel, 0.12, 5, plan::Orientation::face);
  ASSERT_EQ(planned.waypoints.size(), 5u);
  LinkOptions o = base_options();
  const Certificate raw = check_path(planned, cell, o.safety);
  size_t cuts = 0;
  for (const Violation& v : raw.violations) cuts += v.kind == ViolationKind::segment_cuts_part;
  ASSERT_GE(cuts, 2u) << "the row must cut the ridge's two walls: " << describe(raw);
  for (const RowFix fix : {RowFix::subdivide, RowFix::split}) {
    o.row_fix = fix;
    const LinkResult r = link_toolpath(planned, cell, o);
    EXPECT_GE(r.report.rows_split, 2) << static_cast<int>(fix);
    const Certificate c = check_path(r.path, cell, o.safety);
    EXPECT_TRUE(c.ok()) << describe(c);
    EXPECT_EQ(c.on_surface, 5u + r.report.waypoints_inserted);
  }
}

TEST(Link, SubdivisionFollowsACurvedSurface) {
  // A sphere scanned along a coarse row: the straight moves sag toward the
  // surface by more than the tolerance; inserted points on the surface fix it.
  const Mesh sphere = fixtures::icosphere(0.1, 5);
  const Cell cell(sphere, {});
  const Toolpath planned = planned_row(sphere, 0.12, 4, plan::Orientation::interpolated);
  LinkOptions o = base_options();
  o.safety.probe.radius_m = 0.003;
  o.safety.clearance_m = 0.002;
  o.max_subdivisions = 4;
  const Certificate raw = check_path(planned, cell, o.safety);
  ASSERT_FALSE(raw.ok());
  const LinkResult r = link_toolpath(planned, cell, o);
  EXPECT_GT(r.report.waypoints_inserted, 0);
  EXPECT_EQ(r.report.rows_split, 0);
  const Certificate c = check_path(r.path, cell, o.safety);
  EXPECT_TRUE(c.ok()) << describe(c);
  EXPECT_EQ(c.on_surface, planned.waypoints.size() + r.report.waypoints_inserted);
}

// Small cells with seeded random boxes between two rows: the linker's
// transit is never longer than the shortest alternative that the
// independent checker finds clear, and equals it unless that alternative
// sits inside the linker's safety margin (clearance + h).
TEST(Link, RetractIsTheShortestClearAlternative) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Mesh plate = fixtures::plane(1.0, 1.0, 4, 4);
  int retracted = 0, equal = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const double height = 0.02 + 0.25 * u(rng);
    const double half_width = 0.02 + 0.3 * u(rng);
    const double y0 = -0.35 * u(rng);
    const Mesh wall = fixtures::box({-0.03, y0 - half_width, 0.0}, {0.03, y0 + half_width, height});
    const Cell cell(plate, {{"wall", wall}});
    Toolpath p;
    p.waypoints = {surface_at({-0.2, 0, 0}, 0.005, 0, 0), surface_at({0.2, 0, 0}, 0.005, 1, 0)};
    LinkOptions o = base_options();
    o.retract_height_m = 0.04;
    o.retract_levels = 5;
    o.lateral_step_m = 0.12;
    o.lateral_steps = 3;
    LinkResult r;
    try {
      r = link_toolpath(p, cell, o);
    } catch (const LinkError&) {
      continue;  // checked against the brute force below: nothing may be clear then
    }
    // [approach, s0, retract, transit..., approach, s1, retract]
    const auto& w = r.path.waypoints;
    const size_t from = 2;
    size_t to = from + 1;
    while (w[to].kind == WaypointKind::transit) ++to;
    double linked_length = 0.0;
    for (size_t i = from; i < to; ++i)
      linked_length += (w[i + 1].position() - w[i].position()).norm();
    retracted += to > from + 1;

    double best = raycast::kInfinity, best_clearance = 0.0;
    for (const TransitCandidate& c :
         transit_candidates(w[from].T_world_tool, Eigen::Vector3d::UnitZ(), w[to].T_world_tool,
                            Eigen::Vector3d::UnitZ(), o)) {
      Toolpath q;
      q.waypoints.push_back(w[from]);
      for (const Pose& v : c.via) {
        Waypoint t = w[from];
        t.kind = WaypointKind::transit;
        t.T_world_tool = v;
        q.waypoints.push_back(t);
      }
      q.waypoints.push_back(w[to]);
      const Certificate cert = check_path(q, cell, o.safety);
      if (cert.ok() && c.length_m < best) {
        best = c.length_m;
        best_clearance = cert.min_clearance.distance_m;
      }
    }
    ASSERT_TRUE(std::isfinite(best)) << trial;
    EXPECT_GE(linked_length, best - 1e-12) << trial;
    if (best_clearance >= o.safety.clearance_m + o.safety.sample_spacing_m()) {
      EXPECT_NEAR(linked_length, best, 1e-12) << trial;
      equal += std::abs(linked_length - best) < 1e-12;
    }
  }
  EXPECT_GE(retracted, 8) << "too few trials needed a retract to test anything";
  EXPECT_GE(equal, 8);
}

TEST(Link, NoClearTransitStopsNamingTheRows) {
  const Mesh plate = fixtures::plane(1.0, 1.0, 4, 4);
  // A wall wider and taller than every alternative, under a low workspace ceiling.
  const Mesh wall = fixtures::box({-0.03, -0.6, 0.0}, {0.03, 0.6, 0.3});
  const Cell cell(plate, {{"wall", wall}});
  Toolpath p;
  p.waypoints = {surface_at({-0.2, 0, 0}, 0.005, 3, 0), surface_at({0.2, 0, 0}, 0.005, 4, 0)};
  p.waypoints[0].segment = 2;
  p.waypoints[1].segment = 2;
  LinkOptions o = base_options();
  o.safety.workspace.shape = Workspace::Shape::box;
  o.safety.workspace.min_m = {-0.5, -0.5, -0.1};
  o.safety.workspace.max_m = {0.5, 0.5, 0.25};
  try {
    (void)link_toolpath(p, cell, o);
    FAIL() << "linked through a wall";
  } catch (const LinkError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("segment 2 row 3"), std::string::npos) << what;
    EXPECT_NE(what.find("segment 2 row 4"), std::string::npos) << what;
  }
  // Without the ceiling it goes over.
  o.safety.workspace.shape = Workspace::Shape::none;
  o.retract_levels = 8;
  const LinkResult r = link_toolpath(p, cell, o);
  EXPECT_TRUE(check_path(r.path, cell, o.safety).ok());
  EXPECT_EQ(r.report.transits_retracted, 1);
}

TEST(Link, SafePlaneAndSphereAreAlternatives) {
  const Mesh plate = fixtures::plane(1.0, 1.0, 4, 4);
  const Mesh wall = fixtures::box({-0.03, -0.6, 0.0}, {0.03, 0.6, 0.3});
  const Cell cell(plate, {{"wall", wall}});
  Toolpath p;
  p.waypoints = {surface_at({-0.2, 0, 0}, 0.005, 0, 0), surface_at({0.2, 0, 0}, 0.005, 1, 0)};
  LinkOptions o = base_options();
  o.retract_levels = 1;
  o.lateral_steps = 0;
  EXPECT_THROW((void)link_toolpath(p, cell, o), LinkError);
  o.safe_plane = SafePlane{{0, 0, 0.35}, {0, 0, 1}};
  const LinkResult plane = link_toolpath(p, cell, o);
  EXPECT_TRUE(check_path(plane.path, cell, o.safety).ok());
  double top = 0.0;
  for (const Waypoint& w : plane.path.waypoints) top = std::max(top, w.position().z());
  EXPECT_NEAR(top, 0.35, 1e-12);
  o.safe_plane.reset();
  o.safe_sphere = SafeSphere{{0, 0, 0}, 0.45};
  const LinkResult sphere = link_toolpath(p, cell, o);
  const Certificate c = check_path(sphere.path, cell, o.safety);
  EXPECT_TRUE(c.ok()) << describe(c);
  for (const Waypoint& w : sphere.path.waypoints)
    if (w.kind == WaypointKind::transit) {
      EXPECT_NEAR(w.position().norm(), 0.45, 1e-9);
    }
}

// Pocket floor 2 mm from its wall: the 5 mm probe's shaft hits the rim. By
// default that waypoint is left out and counted (the row has a hole there);
// with unfit_waypoints: error the path is refused, naming it.
// The default probe in contact (plan.standoff 0, the default) on seeded
// curved sheets and cylinders: its TCP sits on the surface, inside it by
// float round-off, and its scan lines dip by each convex stretch's sag.
// Every waypoint is kept (none "does not fit"), no row is split, and the
// linked path certifies clean.
TEST(Link, AContactProbeKeepsEveryWaypointOfACurvedPart) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 6; ++trial) {
    const Mesh mesh = fixtures::curved_contact_part(trial, rng);
    const Toolpath path = contact_raster(mesh, 12, 20);
    ASSERT_EQ(path.waypoints.size(), 240u) << "trial " << trial;
    const Cell cell(mesh, {});
    LinkOptions o;              // every default; the standoff is the plan's
    o.safety.standoff_m = 0.0;  // plan.standoff's default
    const LinkResult linked = link_toolpath(path, cell, o);
    EXPECT_EQ(linked.report.waypoints_unfit, 0) << "trial " << trial;
    EXPECT_EQ(linked.report.rows_split, 0) << "trial " << trial;
    EXPECT_EQ(linked.report.rows_entered, 12) << "trial " << trial;
    const Certificate c = check_path(linked.path, cell, o.safety);
    EXPECT_TRUE(c.ok()) << "trial " << trial << "\n" << describe(c);
  }
}

TEST(Link, ProbeThatDoesNotFitAtAWaypointIsLeftOutOrAnError) {
  const fixtures::RobotCell rc = fixtures::robot_cell();
  const Cell cell(rc.panel, {});
  const double z = rc.geometry.pocket_floor_z;
  Toolpath p;
  for (int col = 0; col < 3; ++col) {
    // Cols 0 and 2 sit mid-pocket, col 1 against its wall.
    const double x = rc.geometry.pocket_min_x + (col == 1 ? 0.002 : 0.03);
    Waypoint w = surface_at({x, 0.01 * col, z}, 0.005, 6, col);
    w.segment = 1;
    p.waypoints.push_back(w);
  }
  LinkOptions o = base_options();
  const LinkResult linked = link_toolpath(p, cell, o);
  EXPECT_EQ(linked.report.waypoints_unfit, 1);
  size_t surface = 0;
  for (const Waypoint& w : linked.path.waypoints) {
    if (w.kind != WaypointKind::surface) continue;
    ++surface;
    EXPECT_NE(w.col, 1);
  }
  EXPECT_EQ(surface, 2u);
  EXPECT_EQ(linked.report.rows_entered, 2);  // the hole splits the row
  EXPECT_TRUE(check_path(linked.path, cell, o.safety).ok());

  o.unfit_waypoints = UnfitWaypoints::error;
  try {
    (void)link_toolpath(p, cell, o);
    FAIL() << "accepted";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("segment 1 row 6 col 1"), std::string::npos) << e.what();
  }
}

// A plate (normal +z) with a flap folded back over it along its y = -0.1
// edge: consistently wound, so its normal points down, lifted 0.5 um so it
// is strictly the closest face for points above it. Mesh simplifiers leave
// such slivers; the REACH panel has two at its side flanges.
Mesh plate_with_folded_flap() {
  Mesh m;
  m.vertices = {
      {-0.1, -0.1, 0.0}, {0.1, -0.1, 0.0}, {0.1, 0.1, 0.0}, {-0.1, 0.1, 0.0}, {0.0, -0.06, 5e-7}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 0, 4}};
  return m;
}

TEST(Link, FaceFoldedOverItsNeighbourDoesNotPutThePointAboveItInside) {
  const Cell cell(plate_with_folded_flap(), {});
  // Above the flap: the flap (facing down) and the plate (facing up) meet
  // the point at the same distance, so no face's normal tells the side; the
  // point's own ray does: outside.
  const SignedDistance above = cell.signed_distance(0, {0.0, -0.08, 0.01}, 0.05);
  ASSERT_TRUE(above.is_near);
  EXPECT_NEAR(above.distance_m, 0.01, 1e-6);
  EXPECT_EQ(above.side, 1);
  // Away from the flap the plate's side is known on both sides.
  EXPECT_EQ(cell.signed_distance(0, {0.0, 0.05, 0.01}, 0.05).side, 1);
  EXPECT_EQ(cell.signed_distance(0, {0.0, 0.05, -0.01}, 0.05).side, -1);
}

TEST(Link, RowOverAFoldedFaceLinksAndCertifiesClean) {
  // Before the fix the flap's sign put the nose "inside" the plate: the
  // checker called a scan at standoff a collision (the linker, which only
  // looks within radius + clearance + h, missed it where the sign flipped
  // farther out, as on the REACH panel).
  const Cell cell(plate_with_folded_flap(), {});
  LinkOptions o = base_options();
  o.safety.probe = {0.002, 0.02, 0.0};
  Toolpath p;
  for (int k = 0; k <= 8; ++k)
    p.waypoints.push_back(surface_at({-0.04 + 0.01 * k, -0.08, 0.0}, 0.005, 0, k));
  const Certificate planned = check_path(p, cell, o.safety);
  EXPECT_TRUE(planned.ok()) << describe(planned);
  const LinkResult r = link_toolpath(p, cell, o);
  const Certificate c = check_path(r.path, cell, o.safety);
  EXPECT_TRUE(c.ok()) << describe(c);
}

TEST(Link, GapOfColumnsInARowIsLeftAndReEntered) {
  // A row over a plate whose columns 3..6 missed (as past a panel's edge):
  // col 2 -> col 7 is not a scan move. The linker leaves the row there and
  // the checker judges that move by the non-contact rule.
  const Mesh plate = fixtures::plane(1.0, 1.0, 4, 4);
  const Cell cell(plate, {});
  const LinkOptions o = base_options();
  Toolpath p;
  for (const int col : {0, 1, 2, 7, 8, 9})
    p.waypoints.push_back(surface_at({0.0, -0.1 + 0.02 * col, 0.0}, 0.005, 0, col));
  EXPECT_FALSE(is_scan_move(p.waypoints[2], p.waypoints[3]));
  EXPECT_TRUE(is_scan_move(p.waypoints[1], p.waypoints[2]));
  // Straight across the gap at standoff: the nose is within clearance of the part.
  const Certificate raw = check_path(p, cell, o.safety);
  ASSERT_FALSE(raw.ok());
  for (const Violation& v : raw.violations) {
    EXPECT_EQ(v.waypoint, 2u) << describe(raw);
    EXPECT_TRUE(v.is_move) << describe(raw);
  }
  const LinkResult r = link_toolpath(p, cell, o);
  EXPECT_EQ(r.report.row_gaps, 1);
  EXPECT_EQ(r.report.rows_entered, 2);
  const auto& w = r.path.waypoints;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if (w[i].kind == WaypointKind::surface && w[i].col == 2) {
      EXPECT_EQ(w[i + 1].kind, WaypointKind::retract) << i;
    }
  }
  const Certificate c = check_path(r.path, cell, o.safety);
  EXPECT_TRUE(c.ok()) << describe(c);
}

TEST(Link, BadOptionsNameTheirField) {
  const Mesh plate = fixtures::plane(1.0, 1.0, 4, 4);
  const Cell cell(plate, {});
  const Toolpath p{{surface_at({0, 0, 0}, 0.005, 0, 0)}};
  using Edit = void (*)(LinkOptions&);
  const std::vector<std::pair<Edit, std::string>> cases = {
      {[](LinkOptions& o) { o.lead_m = 0.0; }, "motion.lead"},
      {[](LinkOptions& o) { o.blend_radius_m = 0.011; }, "motion.blend_radius"},
      {[](LinkOptions& o) { o.retract_height_m = -1; }, "motion.retract_height"},
      {[](LinkOptions& o) { o.retract_levels = 0; }, "motion.retract_levels"},
      {[](LinkOptions& o) { o.lateral_step_m = 0; }, "motion.lateral_step"},
      {[](LinkOptions& o) { o.lateral_steps = 11; }, "motion.lateral_steps"},
      {[](LinkOptions& o) { o.max_subdivisions = -1; }, "motion.max_subdivisions"},
      {[](LinkOptions& o) {
         o.T_world_home = Pose::Identity();
         o.T_world_home->linear() *= 2.0;
       },
       "motion.home"},
      {[](LinkOptions& o) {
         o.safe_plane = SafePlane{{0, 0, 0}, {0, 0, 0}};
       },
       "motion.safe_plane"},
      {[](LinkOptions& o) {
         o.safe_sphere = SafeSphere{{0, 0, 0}, 0.0};
       },
       "motion.safe_sphere"},
      {[](LinkOptions& o) { o.safety.probe.radius_m = -1; }, "motion.probe.radius"},
  };
  for (const auto& [edit, field] : cases) {
    LinkOptions o = base_options();
    edit(o);
    try {
      (void)link_toolpath(p, cell, o);
      ADD_FAILURE() << field << " accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field + ":", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace nde5d::motion
