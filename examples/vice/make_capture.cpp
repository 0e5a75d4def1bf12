// Regenerates examples/vice: a curved car-body panel on a table beside a
// vice, captured by the virtual D435 from six flange poses whose reported
// poses carry a hand-eye error (tests/fixtures/scenes.hpp, the family the
// reconstruction tests use). Writes capture/ (capture.yaml, depth_NN.png),
// fixtures.ply (the table and the vice, the obstacles) and truth.ply (the
// part, for the reconstruction's accuracy).
// Usage: build/tests/make_vice_capture examples/vice

#include <cstdio>
#include <filesystem>

#include "fixtures/scenes.hpp"
#include "nde5d/io/mesh_io.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_vice_capture DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  nde5d::fixtures::SceneSpec spec;
  spec.shape = nde5d::fixtures::PartShape::curved_panel;
  spec.vice = true;
  spec.views = 6;
  spec.distance_lo_m = 0.5;
  spec.distance_hi_m = 0.8;
  spec.seed = 7;
  const nde5d::fixtures::Scene scene = nde5d::fixtures::make_scene(spec);
  nde5d::fixtures::write_capture(scene, dir / "capture");
  nde5d::io::write_mesh_ply(scene.fixtures, dir / "fixtures.ply");
  nde5d::io::write_mesh_ply(scene.part, dir / "truth.ply");
  std::printf("%s: %zu views, part %zu triangles, fixtures %zu triangles\n", scene.name.c_str(),
              scene.frames.size(), scene.part.triangles.size(), scene.fixtures.triangles.size());
  return 0;
}
