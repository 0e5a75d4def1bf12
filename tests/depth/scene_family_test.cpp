// The seeded family of reconstruction scenes (tests/fixtures/scenes.hpp):
// its specs cover what they promise, its meshes are closed and rest on the
// table, its poses carry bounded errors, its frames see the part, and a
// scene written as a capture folder reads back as it was.

#include "fixtures/scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "nde5d/depth/deproject.hpp"
#include "nde5d/io/depth_io.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::fixtures {
namespace {

namespace fs = std::filesystem;

constexpr int kFamily = 20;

// Directed edges whose reverse is missing, after welding vertices closer than
// 1 nm; edges in the plane z = 0 are left out when the part may be open there.
int open_edges(const Mesh& m, bool is_open_at_table) {
  std::map<std::tuple<long long, long long, long long>, int> ids;
  std::vector<int> weld(m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3d& p = m.vertices[i];
    const auto key = std::make_tuple(std::llround(p.x() * 1e9), std::llround(p.y() * 1e9),
                                     std::llround(p.z() * 1e9));
    weld[i] = ids.try_emplace(key, static_cast<int>(ids.size())).first->second;
  }
  std::map<std::pair<int, int>, int> count;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = weld[static_cast<size_t>(t[k])], b = weld[static_cast<size_t>(t[(k + 1) % 3])];
      if (a != b) ++count[{a, b}];
    }
  int open = 0;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int ia = t[k], ib = t[(k + 1) % 3];
      const int a = weld[static_cast<size_t>(ia)], b = weld[static_cast<size_t>(ib)];
      if (a == b) continue;
      if (is_open_at_table && m.vertices[static_cast<size_t>(ia)].z() == 0.0 &&
          m.vertices[static_cast<size_t>(ib)].z() == 0.0)
        continue;
      const auto it = count.find({b, a});
      if (it == count.end() || it->second != count[{a, b}]) ++open;
    }
  return open;
}

// Volume enclosed (divergence theorem about the origin); a sheet open only in
// the plane z = 0 loses nothing there, so it works for the skirted panels too.
double signed_volume(const Mesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.vertices[static_cast<size_t>(t[0])].dot(
             m.vertices[static_cast<size_t>(t[1])].cross(m.vertices[static_cast<size_t>(t[2])])) /
         6.0;
  return v;
}

bool is_panel(PartShape s) { return s == PartShape::curved_panel || s == PartShape::large_panel; }

PartShape scene_shape(unsigned index) { return family_spec(index).shape; }

// Scenes rendered in full: one of each shape, with and without fixtures,
// exact poses in 6.
const std::vector<unsigned> kRendered = {0, 6, 12, 8, 19};

const Scene& rendered(unsigned index) {
  static std::map<unsigned, Scene> cache;
  auto it = cache.find(index);
  if (it == cache.end()) it = cache.emplace(index, make_scene(family_spec(index))).first;
  return it->second;
}

// Family scene `index` with one view only, for what needs the geometry and a
// pose but not every frame.
const Scene& one_view(unsigned index) {
  static std::map<unsigned, Scene> cache;
  auto it = cache.find(index);
  if (it == cache.end()) {
    SceneSpec spec = family_spec(index);
    spec.views = 1;
    it = cache.emplace(index, make_scene(spec)).first;
  }
  return it->second;
}

TEST(SceneFamily, SpecsCoverShapesFixturesViewsAndScales) {
  std::set<PartShape> shapes;
  std::set<int> views;
  int with_vice = 0, with_clamps = 0, bare = 0, perturbed = 0;
  for (unsigned i = 0; i < kFamily; ++i) {
    const SceneSpec s = family_spec(i);
    shapes.insert(s.shape);
    views.insert(s.views);
    EXPECT_GE(s.scale, 0.7);
    EXPECT_LE(s.scale, 1.3);
    EXPECT_GE(s.clamps, 0);
    EXPECT_LE(s.clamps, 3);
    EXPECT_FALSE(s.vice_touching);  // the hard case is apart: vice_touching_spec
    EXPECT_TRUE(vice_touching_spec(i).vice_touching);
    EXPECT_EQ(s.seed, i);
    with_vice += s.vice ? 1 : 0;
    with_clamps += s.clamps > 0 ? 1 : 0;
    bare += !s.vice && s.clamps == 0 ? 1 : 0;
    perturbed += s.perturb ? 1 : 0;
    // Deterministic.
    const SceneSpec again = family_spec(i);
    EXPECT_EQ(again.scale, s.scale);
    EXPECT_EQ(again.clamps, s.clamps);
  }
  EXPECT_EQ(shapes.size(), 5u);
  EXPECT_EQ(*views.begin(), 3);
  EXPECT_EQ(*views.rbegin(), 15);
  EXPECT_EQ(views.size(), 13u);  // every count from 3 to 15
  EXPECT_GT(with_vice, 0);
  EXPECT_GT(with_clamps, 0);
  EXPECT_GT(bare, 0);
  EXPECT_GT(perturbed, kFamily / 2);
  EXPECT_LT(perturbed, kFamily);
}

TEST(SceneFamily, PartsAreClosedOutwardAndRestOnTheTable) {
  for (const PartShape shape :
       {PartShape::curved_panel, PartShape::twisted_blade, PartShape::box_with_holes,
        PartShape::l_bracket, PartShape::large_panel})
    for (const double scale : {0.7, 1.3}) {
      const Mesh part = make_part(shape, scale, 3);
      const std::string what = std::string(enum_name(shape)) + " x" + std::to_string(scale);
      const auto [lo, hi] = bounding_box(part);
      EXPECT_GE(lo.z(), -1e-9) << what;
      EXPECT_NEAR(lo.z(), 0.0, 1e-9) << what;  // resting, not floating
      EXPECT_NEAR(lo.x() + hi.x(), 0.0, 1e-9) << what;
      EXPECT_NEAR(lo.y() + hi.y(), 0.0, 1e-9) << what;
      EXPECT_EQ(open_edges(part, is_panel(shape)), 0) << what;
      EXPECT_GT(signed_volume(part), 0.0) << what;  // outward winding
      ASSERT_EQ(part.vertex_normals.size(), part.vertices.size()) << what;
    }
  // Sizes, at scale 1.
  const auto size = [](PartShape s) {
    const auto [lo, hi] = bounding_box(make_part(s, 1.0, 3));
    return Eigen::Vector3d(hi - lo);
  };
  EXPECT_NEAR(size(PartShape::curved_panel).x(), 0.40, 1e-9);
  EXPECT_NEAR(size(PartShape::box_with_holes).y(), 0.18, 1e-9);
  EXPECT_NEAR(size(PartShape::l_bracket).z(), 0.12, 1e-9);
  EXPECT_NEAR(size(PartShape::large_panel).x(), 1.0, 1e-9);
  EXPECT_NEAR(size(PartShape::twisted_blade).x(), 0.41, 1e-9);  // 6 cm block + 35 cm span
  // The blade is held 2 cm or more above the table: every vertex off the
  // table belongs to the blade or the top of its block.
  for (const double scale : {0.7, 1.0, 1.3}) {
    double lowest = 1.0;
    for (const auto& p : make_part(PartShape::twisted_blade, scale, 3).vertices)
      if (p.z() > 0.0) lowest = std::min(lowest, p.z());
    EXPECT_GE(lowest, 0.02) << scale;
  }
  // The box's pockets are real: its volume is the box's less 2-4 pockets.
  const double box_volume = 0.25 * 0.18 * 0.08;
  const double pockets = box_volume - signed_volume(make_part(PartShape::box_with_holes, 1.0, 3));
  EXPECT_GE(pockets, 2 * 0.03 * 0.03 * 0.02 - 1e-12);
  EXPECT_LE(pockets, 4 * 0.05 * 0.05 * 0.04 + 1e-12);
}

// The vice and clamps stand 3-8 cm from the part, or (the hard case) the
// vice's jaw touches it.
void expect_fixtures_placed(const SceneSpec& spec, const Scene& scene) {
  EXPECT_EQ(scene.all.triangles.size(),
            scene.part.triangles.size() + scene.fixtures.triangles.size());
  const auto [lo, hi] = bounding_box(scene.fixtures);
  EXPECT_EQ(lo.z(), 0.0) << scene.name;  // on the table, the table at z = 0
  // The vice and clamps without the faces on the table (the table itself,
  // their bottoms), which every part touches.
  Mesh upright;
  upright.vertices = scene.fixtures.vertices;
  for (const auto& t : scene.fixtures.triangles)
    if (upright.vertices[static_cast<size_t>(t[0])].z() > 0.0 ||
        upright.vertices[static_cast<size_t>(t[1])].z() > 0.0 ||
        upright.vertices[static_cast<size_t>(t[2])].z() > 0.0)
      upright.triangles.push_back(t);
  EXPECT_EQ(upright.empty(), !spec.vice && spec.clamps == 0) << scene.name;
  if (upright.empty()) return;
  // Vertices of each against the other's surface: a point contact puts a
  // part vertex on a jaw, a face contact a jaw corner on the part.
  const raycast::Scene fixtures(upright), part(scene.part);
  double gap = raycast::kInfinity;
  for (const auto& p : scene.part.vertices) gap = std::min(gap, fixtures.closest_point(p).distance);
  for (const auto& p : upright.vertices)
    if (p.z() > 0.0) gap = std::min(gap, part.closest_point(p).distance);
  if (spec.vice_touching) {
    EXPECT_LT(gap, 1e-6) << scene.name;
  } else {
    EXPECT_GE(gap, 0.03 - 1e-9) << scene.name;
  }
  EXPECT_LE(gap, 0.08 + 1e-9) << scene.name;
}

TEST(SceneFamily, FixturesStandBesideThePart) {
  for (unsigned i = 0; i < kFamily; ++i) expect_fixtures_placed(family_spec(i), one_view(i));
}

TEST(SceneFamily, TheHardCaseViceTouchesThePart) {
  for (const unsigned i : {1u, 6u, 12u}) {
    SceneSpec spec = vice_touching_spec(i);
    spec.views = 1;
    expect_fixtures_placed(spec, make_scene(spec));
  }
}

TEST(SceneFamily, PoseErrorsAreBoundedAndOnlyWhenPerturbed) {
  // Each view draws its error the same way: one view of each scene will do.
  for (unsigned i = 0; i < kFamily; ++i) {
    const Scene& scene = one_view(i);
    const bool is_perturbed = family_spec(i).perturb;
    ASSERT_EQ(scene.given_poses.size(), scene.true_poses.size());
    ASSERT_EQ(scene.frames.size(), scene.true_poses.size());
    for (size_t v = 0; v < scene.true_poses.size(); ++v) {
      const Pose E = scene.true_poses[v].inverse() * scene.given_poses[v];
      EXPECT_LE(E.translation().norm(), kMaxPoseErrorM + 1e-12) << scene.name;
      EXPECT_LE(Eigen::AngleAxisd(E.linear()).angle(), kMaxPoseErrorRad + 1e-12) << scene.name;
      if (!is_perturbed) {
        EXPECT_TRUE(scene.given_poses[v].matrix() == scene.true_poses[v].matrix());
      }
    }
    if (is_perturbed) {
      EXPECT_GT(scene.max_view_displacement_m, 0.0) << scene.name;
      // 2 mm plus a 0.5 deg turn of points up to 2.5 m from the camera.
      EXPECT_LT(scene.max_view_displacement_m, kMaxPoseErrorM + 2.5 * kMaxPoseErrorRad)
          << scene.name;
    } else {
      EXPECT_EQ(scene.max_view_displacement_m, 0.0) << scene.name;
    }
  }
}

TEST(SceneFamily, DeterministicForASeed) {
  const Scene& a = rendered(0);
  const Scene b = make_scene(family_spec(0));
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.all.vertices, b.all.vertices);
  EXPECT_EQ(a.max_view_displacement_m, b.max_view_displacement_m);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t v = 0; v < a.frames.size(); ++v) {
    EXPECT_TRUE(a.true_poses[v].matrix() == b.true_poses[v].matrix()) << v;
    EXPECT_EQ(a.frames[v].data, b.frames[v].data) << v;
  }
  SceneSpec other = family_spec(0);
  other.seed = 99;
  EXPECT_NE(make_scene(other).frames[0].data, a.frames[0].data);
}

// Every frame sees the part, and most frames have it in their middle: the
// views look at it. At the family's 0.4-1.0 m a part of 0.25 m takes only a
// few per cent of a D435 frame, hence two measures.
TEST(SceneFamily, FramesSeeThePart) {
  for (const unsigned i : kRendered) {
    const Scene& scene = rendered(i);
    const raycast::Scene part(scene.part);
    const CameraIntrinsics& K = scene.camera.intrinsics;
    int aimed = 0;
    double least = 1.0, most = 0.0;
    for (size_t v = 0; v < scene.frames.size(); ++v) {
      const Pose T_camera_world = scene.true_poses[v].inverse();
      const PointCloud cloud = depth::deproject(scene.frames[v], K, scene.true_poses[v]);
      size_t count = 0, on_part = 0, middle = 0, middle_on_part = 0;
      // Every 4th point is plenty for a share.
      for (size_t k = 0; k < cloud.points.size(); k += 4) {
        const Eigen::Vector3d& p = cloud.points[k];
        // Within 1 cm: noise (3.8 mm RMS at 1 m) and flying pixels spread it.
        const bool on = part.closest_point(p, 0.01).face >= 0;
        const Eigen::Vector3d q = T_camera_world * p;
        const bool is_middle =
            std::abs(K.fx * q.x() / q.z() + K.cx - K.width / 2.0) < K.width / 8.0 &&
            std::abs(K.fy * q.y() / q.z() + K.cy - K.height / 2.0) < K.height / 8.0;
        ++count;
        on_part += on ? 1 : 0;
        middle += is_middle ? 1 : 0;
        middle_on_part += on && is_middle ? 1 : 0;
      }
      const double share = static_cast<double>(on_part) / static_cast<double>(count);
      least = std::min(least, share);
      most = std::max(most, share);
      EXPECT_GT(share, 0.02) << scene.name << " view " << v;
      aimed += 5 * middle_on_part >= middle ? 1 : 0;
    }
    std::printf("%s: the part is %.1f-%.1f %% of a frame's valid pixels\n", scene.name.c_str(),
                100 * least, 100 * most);
    EXPECT_GT(2 * aimed, static_cast<int>(scene.frames.size())) << scene.name;
  }
}

TEST(SceneFamily, CaptureFolderRoundTrips) {
  const Scene& scene = rendered(8);
  const fs::path dir = fs::path(::testing::TempDir()) / "nde5d_scene_family" / scene.name;
  fs::remove_all(dir);
  write_capture(scene, dir);
  const io::Capture capture = io::read_capture(dir);
  EXPECT_EQ(capture.intrinsics.width, scene.camera.intrinsics.width);
  EXPECT_EQ(capture.intrinsics.fx, scene.camera.intrinsics.fx);
  EXPECT_EQ(capture.intrinsics.cx, scene.camera.intrinsics.cx);
  EXPECT_EQ(capture.depth_scale, scene.camera.depth_scale);
  ASSERT_EQ(capture.frames.size(), scene.frames.size());
  for (size_t v = 0; v < scene.frames.size(); ++v) {
    ASSERT_TRUE(capture.frames[v].T_world_camera.has_value());
    EXPECT_LT((capture.frames[v].T_world_camera->matrix() - scene.given_poses[v].matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
    EXPECT_EQ(io::read_depth_png(capture.frames[v].depth, capture.depth_scale).data,
              scene.frames[v].data);
  }
  fs::remove_all(dir);
}

TEST(SceneFamily, SeenSurfaceFacesTheCameras) {
  for (const unsigned i : {8u, 12u, 19u}) {
    const Scene& scene = rendered(i);
    const int n = 20000;
    const std::vector<Eigen::Vector3d> seen = seen_part_surface(scene, n, 5);
    EXPECT_EQ(seen, seen_part_surface(scene, n, 5));
    EXPECT_GT(seen.size(), static_cast<size_t>(n / 5)) << scene.name;
    // A closed part's bottom, on the table, is never seen.
    if (!is_panel(scene_shape(i))) {
      EXPECT_LT(seen.size(), static_cast<size_t>(n * 9 / 10)) << scene.name;
    }
    const raycast::Scene part(scene.part);
    for (const auto& p : seen) {
      const raycast::ClosestPoint c = part.closest_point(p);
      ASSERT_LT(c.distance, 1e-6) << scene.name;
      // On the upper, camera side: the outward normal points to a camera
      // within the incidence limit.
      const Eigen::Vector3d normal = face_normal_area(scene.part, c.face).normalized();
      double best = -1;
      for (const Pose& T : scene.true_poses)
        best = std::max(best, normal.dot((T.translation() - p).normalized()));
      EXPECT_GE(best, std::cos(scene.camera.max_incidence_rad) - 1e-9) << scene.name;
    }
  }
}

}  // namespace
}  // namespace nde5d::fixtures
