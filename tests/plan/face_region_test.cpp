// A region given as a set of the part's faces, or as a mesh lying on the
// part: every planner keeps to it, and coverage measures it alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/plan/coverage.hpp"
#include "nde5d/plan/face_region.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::plan {
namespace {

using V = Eigen::Vector3d;

V centroid(const Mesh& m, size_t f) {
  const Eigen::Vector3i t = m.triangles[f];
  return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}

// The faces of `m` whose centroid satisfies `in`, as a mesh of their own.
Mesh cut(const Mesh& m, const std::vector<char>& in) {
  Mesh out;
  out.vertices = m.vertices;
  for (size_t f = 0; f < m.triangles.size(); ++f)
    if (in[f] != 0) out.triangles.push_back(m.triangles[f]);
  return out;
}

double area(const Mesh& m, const std::vector<char>& in) {
  double a = 0.0;
  for (size_t f = 0; f < m.triangles.size(); ++f)
    if (in[f] != 0) a += 0.5 * face_normal_area(m, static_cast<int>(f)).norm();
  return a;
}

// Whether surface point `p` on `face` lies on an edge whose other face is
// not in `mask` (or that has none), or on a vertex of a face not in `mask`
// (a row may cross the border through a corner), within a micron (rays are
// cast in float: a border found by rays is off by ~1e-8 m).
bool on_set_border(const Mesh& m, const std::vector<char>& mask, int face, const V& p) {
  const Eigen::Vector3i t = m.triangles[static_cast<size_t>(face)];
  for (int k = 0; k < 3; ++k) {
    if ((m.vertices[static_cast<size_t>(t[k])] - p).norm() > 1e-6) continue;
    for (size_t g = 0; g < m.triangles.size(); ++g)
      if (mask[g] == 0 && (m.triangles[g].array() == t[k]).any()) return true;
  }
  for (int k = 0; k < 3; ++k) {
    const int a = t[k], b = t[(k + 1) % 3];
    const V& pa = m.vertices[static_cast<size_t>(a)];
    const V& pb = m.vertices[static_cast<size_t>(b)];
    const double u = std::clamp((p - pa).dot(pb - pa) / (pb - pa).squaredNorm(), 0.0, 1.0);
    if ((pa + u * (pb - pa) - p).norm() > 1e-6) continue;
    bool inside_neighbour = false;
    for (size_t g = 0; g < m.triangles.size(); ++g) {
      const Eigen::Vector3i s = m.triangles[g];
      const bool has_a = s[0] == a || s[1] == a || s[2] == a;
      const bool has_b = s[0] == b || s[1] == b || s[2] == b;
      if (static_cast<int>(g) != face && has_a && has_b && mask[g] != 0) inside_neighbour = true;
    }
    if (!inside_neighbour) return true;
  }
  return false;
}

// Each piece of a row (a new row, or col + 2) starts on the set's border.
void expect_pieces_start_on_the_border(const Mesh& m, const std::vector<char>& mask,
                                       const Toolpath& path, double standoff) {
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    const Waypoint& w = path.waypoints[i];
    const bool starts =
        i == 0 || path.waypoints[i - 1].row != w.row || w.col != path.waypoints[i - 1].col + 1;
    if (!starts) continue;
    const V p = w.T_world_tool * V(0, 0, standoff);
    EXPECT_TRUE(on_set_border(m, mask, w.face, p)) << "row " << w.row << " col " << w.col;
  }
}

// A wavy sheet, a disk of its faces picked at random: each planner's
// waypoints lie on those faces only, coverage measures exactly their area
// and the readings cover it (but for the jagged rim of whole triangles).
TEST(FaceRegion, EveryPlannerKeepsToAFaceSetAndCoverageMeasuresIt) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> amp(0.0, 0.03), at(-0.06, 0.06), radius(0.03, 0.08);
  for (int trial = 0; trial < 4; ++trial) {
    SCOPED_TRACE(trial);
    const double a = amp(rng);
    const Mesh sheet = fixtures::height_field(
        fixtures::lin(-0.2, 0.2, 80), fixtures::lin(-0.2, 0.2, 80),
        [a](double x, double y) { return a * std::sin(12 * x) * std::cos(9 * y); });
    const raycast::Scene scene(sheet);
    const double cx = at(rng);  // one statement each: argument order is the compiler's
    const Eigen::Vector2d c(cx, at(rng));
    const double r = radius(rng);
    auto mask = std::make_shared<std::vector<char>>(sheet.triangles.size(), 0);
    for (size_t f = 0; f < sheet.triangles.size(); ++f)
      (*mask)[f] = (centroid(sheet, f).head<2>() - c).norm() <= r ? 1 : 0;
    Approach ap;
    ap.T_world_approach = look_at_frame(V(0, 0, 1), V::Zero(), V::UnitY(), "test");
    ap.width_m = ap.height_m = 0.38;
    ap.step_m = std::array{0.004, 0.004};
    ap.faces = {0};  // given, so it needs the mask
    ap.face_mask = mask;
    for (const auto& [method, spacing] : {std::pair{Method::ray_grid, Spacing::plane},
                                          std::pair{Method::ray_grid, Spacing::surface},
                                          std::pair{Method::slice, Spacing::plane}}) {
      SCOPED_TRACE(static_cast<int>(method) * 2 + static_cast<int>(spacing));
      PlanOptions po;
      po.approaches = {ap};
      po.method = method;
      po.spacing = spacing;
      po.standoff_m = 0.005;
      const PlanResult planned = plan_toolpath(&sheet, &scene, po);
      ASSERT_FALSE(planned.path.waypoints.empty());
      EXPECT_EQ(planned.approaches[0].region_faces, std::count(mask->begin(), mask->end(), 1));
      for (const Waypoint& w : planned.path.waypoints) ASSERT_TRUE(in_face_region(ap, w.face));
      if (method == Method::slice || spacing == Spacing::surface) {
        // Slices and surface-spaced rows cut each piece at the set's border:
        // it starts on an edge to a face outside the set, and nothing is
        // made outside.
        EXPECT_EQ(planned.approaches[0].outside_region, 0);
        expect_pieces_start_on_the_border(sheet, *mask, planned.path, po.standoff_m);
      } else {
        EXPECT_GT(planned.approaches[0].outside_region, 0);
      }
      const CoverageReport cov =
          measure_coverage(sheet, scene, {ap}, planned.path, po.standoff_m, {});
      EXPECT_EQ(static_cast<long>(cov.region_faces), planned.approaches[0].region_faces);
      EXPECT_NEAR(cov.region_area_m2, area(sheet, *mask), 1e-9);
      EXPECT_GE(cov.fraction, 0.97);
    }
  }
}

// Planning with a face set that was never resolved is refused by name.
TEST(FaceRegion, AnUnresolvedFaceSetIsRefused) {
  const Mesh plate = fixtures::plane(0.2, 0.2, 4, 4);
  const raycast::Scene scene(plate);
  PlanOptions po;
  Approach ap;
  ap.T_world_approach = look_at_frame(V(0, 0, 1), V::Zero(), V::UnitY(), "test");
  ap.width_m = ap.height_m = 0.1;
  ap.resolution = std::array{3, 3};
  ap.faces = {1, 2};
  po.approaches = {ap};
  EXPECT_THROW(plan_toolpath(&plate, &scene, po), OptionError);
  po.approaches[0].face_mask = std::make_shared<std::vector<char>>(3, 1);  // wrong size
  EXPECT_THROW(plan_toolpath(&plate, &scene, po), OptionError);
}

// A patch cut from the part and lifted off it by less than the tolerance
// marks exactly the faces it was cut from; a coarse quad over a finely
// meshed plate (a CAD face over a scan) marks the faces under it.
TEST(FaceRegion, FacesNearARegionMeshAreThoseItLiesOn) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> at(-0.05, 0.05), lift(-0.0009, 0.0009);
  for (int trial = 0; trial < 4; ++trial) {
    SCOPED_TRACE(trial);
    const Mesh sheet =
        fixtures::height_field(fixtures::lin(-0.1, 0.1, 60), fixtures::lin(-0.1, 0.1, 40),
                               [](double x, double y) { return 0.02 * std::sin(20 * x + 7 * y); });
    const double cx = at(rng);  // one statement each: argument order is the compiler's
    const Eigen::Vector2d c(cx, at(rng));
    std::vector<char> in(sheet.triangles.size(), 0);
    for (size_t f = 0; f < sheet.triangles.size(); ++f)
      in[f] = std::abs(centroid(sheet, f).x() - c.x()) < 0.03 &&
                      std::abs(centroid(sheet, f).y() - c.y()) < 0.02
                  ? 1
                  : 0;
    Mesh patch = cut(sheet, in);
    const double dz = lift(rng);
    for (V& v : patch.vertices) v.z() += dz;
    EXPECT_EQ(faces_near(sheet, patch, 0.001), in);
  }
  const Mesh plate = fixtures::plane(0.2, 0.2, 50, 50);
  Mesh quad;
  quad.vertices = {V(-0.05, -0.03, 0.0005), V(0.07, -0.03, 0.0005), V(0.07, 0.04, 0.0005),
                   V(-0.05, 0.04, 0.0005)};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<char> under = faces_near(plate, quad, 0.001);
  for (size_t f = 0; f < plate.triangles.size(); ++f) {
    const V p = centroid(plate, f);
    EXPECT_EQ(under[f] != 0, p.x() > -0.05 && p.x() < 0.07 && p.y() > -0.03 && p.y() < 0.04)
        << p.transpose();
  }
}

}  // namespace
}  // namespace nde5d::plan
