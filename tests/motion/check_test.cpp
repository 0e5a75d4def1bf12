// The certificate: a clean linked path passes; every planted fault is found
// at its waypoint with its kind; sampling misses no more than it says.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

using fixtures::RobotCell;

Cell make_cell(const RobotCell& rc) {
  return Cell(rc.panel, {{"table", rc.table}, {"vice", rc.vice}});
}

LinkOptions cell_options() {
  LinkOptions o;
  o.safety.probe = {0.005, 0.1, 0.0};
  o.safety.clearance_m = 0.005;
  o.safety.standoff_m = 0.005;
  o.safety.workspace.shape = Workspace::Shape::box;
  o.safety.workspace.min_m = {-0.5, -0.5, -0.01};
  o.safety.workspace.max_m = {0.5, 0.5, 0.4};
  o.T_world_home = fixtures::tool_down({0.0, 0.35, 0.1});
  o.lead_m = 0.02;
  o.blend_radius_m = 0.002;
  return o;
}

struct Linked {
  RobotCell rc = fixtures::robot_cell();
  Cell cell = make_cell(rc);
  LinkOptions options = cell_options();
  Toolpath scan = fixtures::cell_scan(rc, 0.005);
  LinkResult linked = link_toolpath(scan, cell, options);
};

const Linked& linked() {
  static const Linked l;
  return l;
}

bool has(const Certificate& c, size_t waypoint, bool is_move, ViolationKind kind) {
  return std::any_of(c.violations.begin(), c.violations.end(), [&](const Violation& v) {
    return v.waypoint == waypoint && v.is_move == is_move && v.kind == kind;
  });
}

std::string describe(const Certificate& c) {
  std::string s;
  for (const Violation& v : c.violations) s += to_string(v) + "\n";
  return s;
}

TEST(Check, LinkedCellScanIsClean) {
  const Linked& l = linked();
  const Certificate c = check_path(l.linked.path, l.cell, l.options.safety);
  EXPECT_TRUE(c.ok()) << describe(c);
  EXPECT_EQ(c.waypoints_checked, l.linked.path.waypoints.size());
  EXPECT_EQ(c.segments_checked, l.linked.path.waypoints.size() - 1);
  // Every surface waypoint is a data point, no linking waypoint is.
  size_t surface = 0;
  for (size_t i = 0; i < l.linked.path.waypoints.size(); ++i) {
    const bool is_surface = l.linked.path.waypoints[i].kind == WaypointKind::surface;
    surface += is_surface;
    EXPECT_EQ(c.is_on_surface[i] != 0, is_surface) << i;
  }
  EXPECT_EQ(c.on_surface, surface);
  EXPECT_EQ(surface, l.scan.waypoints.size());
  EXPECT_GE(c.min_clearance.distance_m, l.options.safety.clearance_m);
  EXPECT_TRUE(std::isfinite(c.min_clearance.distance_m));
  // The ridge and the vice (home is behind it) forced retracts.
  EXPECT_GE(l.linked.report.transits_retracted, 2);
  EXPECT_DOUBLE_EQ(c.sampling_bound_m, 0.0025);
}

TEST(Check, UnlinkedPathHasItsViolationsFound) {
  const Linked& l = linked();
  const Certificate c = check_path(l.scan, l.cell, l.options.safety);
  ASSERT_FALSE(c.ok());
  // A step from one row to the next at standoff is a row change: the nose
  // may be near the part as on a scan move, and its TCP line keeps the
  // standoff. Every other move between rows skims the part with the whole
  // body, with no lift: a clearance (or collision) violation.
  for (size_t i = 0; i + 1 < l.scan.waypoints.size(); ++i) {
    const Waypoint& a = l.scan.waypoints[i];
    const Waypoint& b = l.scan.waypoints[i + 1];
    if (a.segment == b.segment && a.row == b.row) continue;
    const bool body =
        has(c, i, true, ViolationKind::clearance) || has(c, i, true, ViolationKind::body_collision);
    EXPECT_EQ(body, !is_row_change(a, b)) << "move " << i << "\n" << describe(c);
  }
  // Segment 0 to segment 1 goes straight through the ridge.
  size_t into_seg1 = 0;
  while (l.scan.waypoints[into_seg1 + 1].segment == 0) ++into_seg1;
  EXPECT_TRUE(has(c, into_seg1, true, ViolationKind::body_collision)) << describe(c);
  // Scan moves themselves are fine.
  for (const Violation& v : c.violations) {
    const Waypoint& a = l.scan.waypoints[v.waypoint];
    ASSERT_TRUE(v.is_move) << describe(c);
    const Waypoint& b = l.scan.waypoints[v.waypoint + 1];
    EXPECT_FALSE(a.segment == b.segment && a.row == b.row) << v.waypoint;
  }
  // A row change whose TCP line dips toward the part is found as a scan
  // move's would be: a raster stepping over the ridge at standoff.
  Toolpath over = l.scan;
  size_t step = 0;
  while (!is_row_change(over.waypoints[step], over.waypoints[step + 1])) ++step;
  over.waypoints[step + 1].T_world_tool.translation().z() -= 0.02;  // 20 mm into the part
  EXPECT_TRUE(has(check_path(over, l.cell, l.options.safety), step, true,
                  ViolationKind::segment_cuts_part));
}

size_t index_of(const Toolpath& p, WaypointKind kind, size_t nth) {
  for (size_t i = 0; i < p.waypoints.size(); ++i)
    if (p.waypoints[i].kind == kind && nth-- == 0) return i;
  ADD_FAILURE() << "no such waypoint";
  return 0;
}

TEST(Check, WaypointOneMillimetreInsideThePartIsFound) {
  const Linked& l = linked();
  Toolpath p = l.linked.path;
  const size_t k = index_of(p, WaypointKind::surface, 20);
  Waypoint& w = p.waypoints[k];
  // TCP 1 mm below the surface it looks at.
  w.T_world_tool.translation() -= (0.005 + 0.001) * w.normal;
  const Certificate c = check_path(p, l.cell, l.options.safety);
  EXPECT_TRUE(has(c, k, false, ViolationKind::waypoint_inside_part)) << describe(c);
  for (const Violation& v : c.violations) {
    EXPECT_TRUE(v.waypoint == k || (v.is_move && v.waypoint + 1 == k)) << describe(c);
    if (v.kind == ViolationKind::waypoint_inside_part) {
      EXPECT_NEAR(v.distance_m, 0.001, 1e-6);
    }
  }
}

TEST(Check, WaypointOneMillimetreOffStandoffIsNotADataPoint) {
  const Linked& l = linked();
  Toolpath p = l.linked.path;
  const size_t k = index_of(p, WaypointKind::surface, 33);
  p.waypoints[k].T_world_tool.translation() -= 0.001 * p.waypoints[k].normal;
  const Certificate c = check_path(p, l.cell, l.options.safety);
  ASSERT_TRUE(has(c, k, false, ViolationKind::off_surface)) << describe(c);
  EXPECT_EQ(c.is_on_surface[k], 0);
  for (const Violation& v : c.violations) {
    // The scan moves into and out of it now sag below standoff - tolerance.
    if (v.kind == ViolationKind::off_surface) {
      EXPECT_EQ(v.waypoint, k);
      EXPECT_NEAR(v.distance_m, -0.001, 1e-6);
    } else {
      EXPECT_EQ(v.kind, ViolationKind::segment_cuts_part) << describe(c);
      EXPECT_TRUE(v.is_move && (v.waypoint == k || v.waypoint + 1 == k)) << describe(c);
    }
  }
}

TEST(Check, TransitThroughTheViceIsFound) {
  const Linked& l = linked();
  // Drop the transit waypoints that take the probe from home around the vice.
  Toolpath p;
  p.waypoints.push_back(l.linked.path.waypoints.front());
  size_t i = 1;
  while (l.linked.path.waypoints[i].kind == WaypointKind::transit) ++i;
  ASSERT_GT(i, 1u) << "home to the first row needs no detour: the test proves nothing";
  p.waypoints.insert(p.waypoints.end(), l.linked.path.waypoints.begin() + i,
                     l.linked.path.waypoints.end());
  const Certificate c = check_path(p, l.cell, l.options.safety);
  ASSERT_TRUE(has(c, 0, true, ViolationKind::body_collision)) << describe(c);
  EXPECT_EQ(c.violations.front().against, "vice");
  EXPECT_EQ(c.violations.size(), 1u) << describe(c);
}

TEST(Check, RowAcrossTheRidgeIsFound) {
  const Linked& l = linked();
  Toolpath p;
  // One row of two points either side of the ridge, with proper leads.
  const double z = l.rc.geometry.top_z + 0.005;
  const auto surface = [&](double x, int col) {
    Waypoint w;
    w.T_world_tool = fixtures::tool_down({x, 0.0, z});
    w.segment = 4;
    w.row = 2;
    w.col = col;
    w.normal = Eigen::Vector3d::UnitZ();
    return w;
  };
  Waypoint in = surface(-0.03, -1), out = surface(0.03, -1);
  in.kind = WaypointKind::approach;
  out.kind = WaypointKind::retract;
  in.T_world_tool.translation().z() += 0.04;
  out.T_world_tool.translation().z() += 0.04;
  p.waypoints = {in, surface(-0.03, 0), surface(0.03, 1), out};
  const Certificate c = check_path(p, l.cell, l.options.safety);
  EXPECT_TRUE(has(c, 1, true, ViolationKind::segment_cuts_part)) << describe(c);
  EXPECT_TRUE(has(c, 1, true, ViolationKind::body_collision)) << describe(c);
  for (const Violation& v : c.violations) EXPECT_EQ(v.waypoint, 1u) << describe(c);
}

// Three waypoints scanning the pocket's -x wall from inside the pocket: the
// probe body lies along +x, toward the opposite wall 55 mm away.
Toolpath pocket_wall_row(const fixtures::CellGeometry& g, double standoff) {
  Toolpath p;
  for (int k = 0; k < 3; ++k) {
    Waypoint w;
    Pose T = Pose::Identity();
    T.linear().col(2) = -Eigen::Vector3d::UnitX();
    T.linear().col(0) = Eigen::Vector3d::UnitY();
    T.linear().col(1) = T.linear().col(2).cross(T.linear().col(0));
    T.translation() = Eigen::Vector3d(g.pocket_min_x + standoff, -0.01 + 0.01 * k,
                                      0.5 * (g.pocket_floor_z + g.top_z));
    w.T_world_tool = T;
    w.segment = 9;
    w.col = k;
    w.normal = Eigen::Vector3d::UnitX();
    p.waypoints.push_back(w);
  }
  return p;
}

TEST(Check, ProbeTooLongForThePocketIsFound) {
  const Linked& l = linked();
  SafetyOptions o = l.options.safety;
  o.probe = {0.002, 0.03, 0.0};
  o.clearance_m = 0.002;
  const Toolpath p = pocket_wall_row(l.rc.geometry, o.standoff_m);
  const Certificate short_probe = check_path(p, l.cell, o);
  EXPECT_TRUE(short_probe.ok()) << describe(short_probe);
  EXPECT_EQ(short_probe.on_surface, 3u);
  // The face still sits at standoff from the wall; the shaft now reaches the
  // opposite wall (0.06 - 0.005 = 0.055 m away).
  o.probe.length_m = 0.08;
  const Certificate long_probe = check_path(p, l.cell, o);
  for (size_t k = 0; k < 3; ++k)
    EXPECT_TRUE(has(long_probe, k, false, ViolationKind::body_collision)) << describe(long_probe);
  for (const Violation& v : long_probe.violations) {
    EXPECT_EQ(v.against, "part");
    EXPECT_TRUE(v.kind == ViolationKind::body_collision) << describe(long_probe);
  }
}

// The linked path with its second transit waypoint lifted to z = 0.45 m,
// 5 cm above the workspace box.
Toolpath lifted_transit(const Linked& l, size_t& k) {
  Toolpath p = l.linked.path;
  k = index_of(p, WaypointKind::transit, 1);
  p.waypoints[k].T_world_tool.translation().z() = 0.45;
  return p;
}

TEST(Check, PointOutsideTheWorkspaceIsFound) {
  const Linked& l = linked();
  size_t k = 0;
  const Toolpath p = lifted_transit(l, k);
  const Certificate c = check_path(p, l.cell, l.options.safety);
  ASSERT_TRUE(has(c, k, false, ViolationKind::outside_workspace)) << describe(c);
  EXPECT_NEAR(c.violations.front().distance_m, 0.05, 1e-12);
  EXPECT_EQ(c.violations.size(), 1u) << describe(c);
  // The same with a reach sphere.
  SafetyOptions o = l.options.safety;
  o.workspace.shape = Workspace::Shape::sphere;
  o.workspace.centre_m = {0, 0, 0};
  o.workspace.radius_m = 0.45;
  const Certificate s = check_path(p, l.cell, o);
  EXPECT_TRUE(has(s, k, false, ViolationKind::outside_workspace)) << describe(s);
}

// Seeded random plants of two kinds at random waypoints: the checker finds
// every one at its index, and nothing anywhere else.
TEST(Check, FindsEveryPlantedFault) {
  const Linked& l = linked();
  std::mt19937 rng(7);
  const size_t n = l.linked.path.waypoints.size();
  int planted = 0, found = 0;
  for (int trial = 0; trial < 24; ++trial) {
    Toolpath p = l.linked.path;
    const size_t k = std::uniform_int_distribution<size_t>(0, n - 1)(rng);
    Waypoint& w = p.waypoints[k];
    ViolationKind kind;
    if (w.kind == WaypointKind::surface) {
      w.T_world_tool.translation() -= (0.005 + 0.001) * w.normal;
      kind = ViolationKind::waypoint_inside_part;
    } else {
      w.T_world_tool.translation().x() = 0.6;
      kind = ViolationKind::outside_workspace;
    }
    ++planted;
    const Certificate c = check_path(p, l.cell, l.options.safety);
    found += has(c, k, false, kind);
    for (const Violation& v : c.violations)
      EXPECT_TRUE(v.waypoint == k || (v.is_move && v.waypoint + 1 == k)) << describe(c);
  }
  EXPECT_EQ(found, planted);
}

// Sampling misses at most h: a probe sweeps past a point-like obstacle (a
// 1 um triangle); the clearance the checker reports lies within
// [true, true + h] of a dense brute-force minimum over the swept axis.
TEST(Check, SamplingMissesAtMostTheStatedBound) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Mesh part = fixtures::box({-1.0, -1.0, -2.0}, {1.0, 1.0, -1.9});  // far away
  SafetyOptions o;
  o.probe = {0.01, 0.1, 0.02};
  o.clearance_m = 0.0;
  o.report_distance_m = 0.2;
  o.sample_fraction = 1.0;  // coarsest allowed: the bound is loosest
  const double h = o.sample_spacing_m();
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Vector3d q(0.05 * u(rng), 0.05 * u(rng), 0.2 + 0.02 * u(rng));
    Mesh dot;
    dot.vertices = {q, q + Eigen::Vector3d(1e-6, 0, 0), q + Eigen::Vector3d(0, 1e-6, 0)};
    dot.triangles = {{0, 1, 2}};
    const Cell cell(part, {{"dot", dot}});
    Waypoint a, b;
    a.kind = b.kind = WaypointKind::transit;
    a.T_world_tool = fixtures::tool_down({-0.1, 0.03 * u(rng), 0.12});
    b.T_world_tool = fixtures::tool_down({0.1, 0.03 * u(rng), 0.12 + 0.02 * u(rng)});
    b.T_world_tool.linear() =
        Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitX()) * b.T_world_tool.linear();
    Toolpath p;
    p.waypoints = {a, b};
    const Certificate c = check_path(p, cell, o);
    // Dense in time, exact along the axis (point to segment).
    double truth = raycast::kInfinity;
    for (int i = 0; i <= 20000; ++i) {
      const Pose T = interpolate(a.T_world_tool, b.T_world_tool, i / 20000.0);
      const Eigen::Vector3d p0 = axis_point(T, o.probe.tcp_offset_m);
      const Eigen::Vector3d d = axis_point(T, o.probe.tcp_offset_m + o.probe.length_m) - p0;
      const double t = std::clamp((q - p0).dot(d) / d.squaredNorm(), 0.0, 1.0);
      truth = std::min(truth, (p0 + t * d - q).norm() - o.probe.radius_m);
    }
    ASSERT_TRUE(std::isfinite(c.min_clearance.distance_m)) << trial;
    EXPECT_GE(c.min_clearance.distance_m, truth - 2e-5) << trial;
    EXPECT_LE(c.min_clearance.distance_m, truth + h) << trial;
  }
}

TEST(Check, BadOptionsNameTheirField) {
  const Linked& l = linked();
  using Edit = void (*)(SafetyOptions&);
  const std::vector<std::pair<Edit, std::string>> cases = {
      {[](SafetyOptions& o) { o.probe.radius_m = 0.0; }, "motion.probe.radius"},
      {[](SafetyOptions& o) { o.probe.length_m = -1.0; }, "motion.probe.length"},
      {[](SafetyOptions& o) { o.probe.tcp_offset_m = std::nan(""); }, "motion.probe.tcp_offset"},
      {[](SafetyOptions& o) { o.clearance_m = -0.001; }, "motion.clearance"},
      {[](SafetyOptions& o) { o.sample_fraction = 1.5; }, "motion.sample_fraction"},
      {[](SafetyOptions& o) { o.standoff_m = -1.0; }, "motion.standoff"},
      {[](SafetyOptions& o) { o.standoff_tolerance_m = 0.0; }, "motion.standoff_tolerance"},
      {[](SafetyOptions& o) { o.report_distance_m = 0.0; }, "motion.report_distance"},
      {[](SafetyOptions& o) { o.workspace.max_m.z() = -1.0; }, "motion.workspace.box"},
      {[](SafetyOptions& o) {
         o.workspace.shape = Workspace::Shape::sphere;
         o.workspace.radius_m = -1.0;
       },
       "motion.workspace.sphere"},
  };
  for (const auto& [edit, field] : cases) {
    SafetyOptions o = l.options.safety;
    edit(o);
    try {
      (void)check_path(l.scan, l.cell, o);
      ADD_FAILURE() << field << " accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field + ":", 0), 0u) << e.what();
    }
  }
}

TEST(Check, EmptyMeshIsRefusedByName) {
  const RobotCell rc = fixtures::robot_cell();
  try {
    const Cell cell(rc.panel, {{"vice", Mesh{}}});
    FAIL() << "empty obstacle accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vice"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nde5d::motion

namespace nde5d::motion {
namespace {

// A closed rib along x, 20 mm wide, its roof rising at 45 degrees to a
// crest line of vertices 30 mm up: the pentagon (y, z) extruded over x.
Mesh rib() {
  const std::array<Eigen::Vector2d, 5> section = {
      Eigen::Vector2d(-0.01, 0.0), Eigen::Vector2d(0.01, 0.0), Eigen::Vector2d(0.01, 0.02),
      Eigen::Vector2d(0.0, 0.03), Eigen::Vector2d(-0.01, 0.02)};
  Mesh m;
  for (const double x : {-0.1, 0.1})
    for (const Eigen::Vector2d& p : section) m.vertices.emplace_back(x, p.x(), p.y());
  for (int k = 0; k < 5; ++k) {
    const int a = k, b = (k + 1) % 5;
    m.triangles.emplace_back(a, b, b + 5);
    m.triangles.emplace_back(a, b + 5, a + 5);
  }
  for (int k = 1; k < 4; ++k) {
    m.triangles.emplace_back(0, k + 1, k);
    m.triangles.emplace_back(5, 5 + k, 5 + k + 1);
  }
  // Outward winding: the section is convex, so each face turns away from
  // the rib's axis.
  const Eigen::Vector3d centre(0, 0, 0.015);
  for (Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    if ((b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) < 0.0) std::swap(t[1], t[2]);
  }
  return m;
}

// The held-out cell's defect: a pose whose TCP is 2 mm inside the rib
// exactly under its crest (a line of vertices) was reported 31 mm above the
// part at -(query radius + probe radius). The sample itself now decides its
// side at an edge: the depth, place and minimum clearance match a pose just
// off the crest.
TEST(Check, ASideAtARidgeIsTheSamplesOwn) {
  SafetyOptions o;
  o.probe = {0.005, 0.1, 0.0};
  o.clearance_m = 0.002;
  const Cell cell(rib(), {});
  auto worst_at = [&](double y) {
    Toolpath path;
    Waypoint w;
    w.kind = WaypointKind::transit;
    w.T_world_tool = fixtures::tool_down({0.0, y, 0.028});
    path.waypoints = {w};
    const Certificate c = check_path(path, cell, o);
    Violation worst;
    worst.distance_m = 1.0;
    for (const Violation& v : c.violations)
      if (v.kind == ViolationKind::body_collision && v.distance_m < worst.distance_m) worst = v;
    EXPECT_LT(worst.distance_m, 0.0) << describe(c);
    return std::make_pair(worst, c.min_clearance);
  };
  const auto [crest, crest_min] = worst_at(0.0);
  const auto [off, off_min] = worst_at(0.0002);
  // 2 mm under a 45-degree roof: 1.41 mm deep, minus the probe's 5 mm radius.
  EXPECT_NEAR(crest.distance_m, -0.0064, 0.0008);
  EXPECT_NEAR(crest.distance_m, off.distance_m, 0.0005);
  EXPECT_LT(std::abs(crest.where.z() - 0.028), 0.005) << crest.where.transpose();
  EXPECT_NEAR(crest_min.distance_m, off_min.distance_m, 0.0005);
}

// Coordinates beyond any cell are bad input, not a place to sample; a move
// longer than the workspace's diagonal is outside it at once.
TEST(Check, FarCoordinatesAreRefusedAndLongMovesNotSampled) {
  SafetyOptions o;
  o.probe = {0.005, 0.1, 0.0};
  const Cell cell(rib(), {});
  Toolpath path;
  Waypoint a, b;
  a.kind = b.kind = WaypointKind::transit;
  a.T_world_tool = fixtures::tool_down({0.0, 0.0, 0.2});
  b.T_world_tool = fixtures::tool_down({1e300, 0.0, 0.2});
  path.waypoints = {a, b};
  EXPECT_THROW(check_path(path, cell, o), InputError);
  path.waypoints[1].T_world_tool = fixtures::tool_down({900.0, 0.0, 0.2});
  o.workspace.shape = Workspace::Shape::box;
  o.workspace.min_m = {-0.5, -0.5, -0.1};
  o.workspace.max_m = {0.5, 0.5, 0.5};
  const Certificate c = check_path(path, cell, o);
  EXPECT_TRUE(has(c, 0, true, ViolationKind::outside_workspace)) << describe(c);
  EXPECT_LT(c.poses_sampled, 10u);  // not the 10^6 poses of 900 m at 2.5 mm
}

// A contact probe (standoff 0, the plan's default) on a seeded family of
// gently curved sheets, planned and ordered with defaults and left unlinked:
// its TCP sits on the surface (inside it by round-off half the time), its
// nose ends exactly at the clearance, and its scan moves and row changes are
// chords that dip below convex stretches by microns. None of that is a
// violation; a chord that dips deeper than the tolerance is.
TEST(Check, AContactPathIsCleanWithinItsTolerance) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    const Mesh mesh = fixtures::curved_contact_part(trial, rng);
    const Toolpath path = contact_raster(mesh, 25, 25);
    ASSERT_EQ(path.waypoints.size(), 625u) << "trial " << trial;
    const Cell cell(mesh, {});
    SafetyOptions safety;
    safety.standoff_m = 0.0;  // plan.standoff's default
    const Certificate c = check_path(path, cell, safety);
    EXPECT_TRUE(c.ok()) << "trial " << trial << "\n" << describe(c);
    EXPECT_EQ(c.on_surface, path.waypoints.size()) << "trial " << trial;
  }
  // Two contact points 40 mm apart on a cylinder of radius 0.1 m: the chord
  // between them sags 0.04^2 / (8 * 0.1) = 2 mm into it.
  const Mesh cylinder = fixtures::cylinder_arc(0.1, 0.6, 0.1, 400, 20);
  const Cell cell(cylinder, {});
  Toolpath p;
  for (int k = 0; k < 2; ++k) {
    const double theta = (k - 0.5) * 2.0 * std::asin(0.02 / 0.1);
    const Eigen::Vector3d n(std::sin(theta), 0.0, std::cos(theta));
    Waypoint w;
    w.T_world_tool.linear().col(0) = Eigen::Vector3d::UnitY();
    w.T_world_tool.linear().col(2) = -n;
    w.T_world_tool.linear().col(1) = (-n).cross(Eigen::Vector3d::UnitY());
    w.T_world_tool.translation() = 0.1 * n;
    w.normal = n;
    w.col = k;
    p.waypoints.push_back(w);
  }
  SafetyOptions safety;
  const Certificate c = check_path(p, cell, safety);
  ASSERT_TRUE(has(c, 0, true, ViolationKind::segment_cuts_part)) << describe(c);
  for (const Violation& v : c.violations) {
    EXPECT_TRUE(v.is_move && v.waypoint == 0) << describe(c);  // the probe's face dips too
    if (v.kind == ViolationKind::segment_cuts_part) {
      EXPECT_NEAR(v.distance_m, -0.002, 1e-4);
    }
  }
}

}  // namespace
}  // namespace nde5d::motion
