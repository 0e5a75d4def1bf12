// isolate_part with its defaults on scenes of the seeded family, at the views'
// true poses (registration is not under test here): clamps standing beside
// a part are dropped even where the table's noise tail and flying pixels lie
// between them, and a thin face lying on the table (a bracket's leg, 4-10 mm
// thick) stays with the part.

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "fixtures/scenes.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/depth/jump_edges.hpp"
#include "nde5d/raycast/scene.hpp"
#include "nde5d/recon/isolate.hpp"
#include "nde5d/recon/scale.hpp"

namespace nde5d::recon {
namespace {

struct Kept {
  size_t part_in = 0, part_out = 0;        // within 3 mm of the part, not of the table or fixtures
  size_t fixture_in = 0, fixture_out = 0;  // of the vice and clamps, above the table
};

Kept isolate_scene(unsigned index) {
  const fixtures::Scene scene = fixtures::make_scene(fixtures::family_spec(index));
  std::vector<View> views;
  for (size_t v = 0; v < scene.frames.size(); ++v) {
    const DepthImage frame = depth::remove_jump_edges(scene.frames[v], scene.camera.intrinsics, {});
    const Pose& T = scene.true_poses[v];
    views.push_back(
        {depth::deproject(frame, scene.camera.intrinsics, T), T.translation(), T.linear().col(2)});
  }
  const Isolation iso = isolate_part(views, measure_scale(views), {});
  const raycast::Scene part(scene.part), fixtures(scene.fixtures);
  const auto tally = [&](const std::vector<View>& vs, size_t& on_part, size_t& on_fixture) {
    for (const View& v : vs)
      for (const Eigen::Vector3d& p : v.cloud.points) {
        const double to_part = part.closest_point(p).distance;
        const double to_fixtures = fixtures.closest_point(p).distance;
        if (to_part < 0.003 && to_fixtures > 0.003)
          ++on_part;
        else if (p.z() > 0.015 && to_fixtures < 0.003)
          ++on_fixture;
      }
  };
  Kept k;
  tally(views, k.part_in, k.fixture_in);
  tally(iso.views, k.part_out, k.fixture_out);
  std::printf(
      "%s: part %zu -> %zu points, vice and clamps %zu -> %zu; low cells %zu (%zu dropped)\n",
      scene.name.c_str(), k.part_in, k.part_out, k.fixture_in, k.fixture_out, iso.low_cells,
      iso.low_cells_dropped);
  return k;
}

// Three clamps 3-8 cm from a twisted blade, 15 views: before low cells were
// kept out of the clustering, the table's leftovers joined one clamp to the
// blade (25 % of the mesh far from the part).
TEST(IsolateFamily, ClampsBesideTheBladeAreDropped) {
  const Kept k = isolate_scene(11);
  ASSERT_GT(k.fixture_in, 10000u);
  EXPECT_LT(k.fixture_out, k.fixture_in / 100);
  EXPECT_GT(k.part_out, 0.9 * static_cast<double>(k.part_in));
}

// A bracket whose leg lies on the table, 3 views and three clamps: the leg's
// top is within two noise bands of the table, but it is a face, not noise.
TEST(IsolateFamily, AThinLegOnTheTableStaysWithThePart) {
  const Kept k = isolate_scene(13);
  EXPECT_GT(k.part_out, 0.9 * static_cast<double>(k.part_in));
  EXPECT_LT(k.fixture_out, k.fixture_in / 100);
}

}  // namespace
}  // namespace nde5d::recon
