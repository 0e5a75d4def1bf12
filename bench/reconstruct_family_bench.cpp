// `nde5d reconstruct` with default options on the seeded scene family
// (tests/fixtures/scenes.hpp), beside the plain Open3D pipeline a user
// would write in ten lines (voxel 2 mm, normals 1 cm, RANSAC plane 4 mm,
// largest DBSCAN cluster at 6 mm, Poisson depth 9, 5 % density trim) on the
// same frames and poses, in the same run. Both are scored after one rigid
// best fit of the mesh to the part where the poses were perturbed, and in
// place from exact poses (tests/fixtures/scene_score.hpp).
//
//   build/bench/bench_reconstruct_family [first=0] [count=20] [touching=4]
//
// `touching` scenes of the hard case (the vice's jaw touching the part,
// fixtures::vice_touching_spec(6, 9, ...)) follow the family, apart from
// its tally.

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/utility/Logging.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "fixtures/scene_score.hpp"
#include "fixtures/scenes.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"

namespace {

using namespace nde5d;
namespace fs = std::filesystem;
namespace o3d = open3d::geometry;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The plain Open3D pipeline, on the frames deprojected at the given poses.
Mesh open3d_script(const fixtures::Scene& scene) {
  o3d::PointCloud merged;
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  for (size_t v = 0; v < scene.frames.size(); ++v) {
    const PointCloud c =
        depth::deproject(scene.frames[v], scene.camera.intrinsics, scene.given_poses[v]);
    merged.points_.insert(merged.points_.end(), c.points.begin(), c.points.end());
    eye += scene.given_poses[v].translation() / static_cast<double>(scene.frames.size());
  }
  auto cloud = merged.VoxelDownSample(0.002);
  cloud->EstimateNormals(o3d::KDTreeSearchParamHybrid(0.01, 30));
  cloud->OrientNormalsTowardsCameraLocation(eye);
  const auto [plane, on_plane] = cloud->SegmentPlane(0.004, 3, 1000);
  cloud = cloud->SelectByIndex(on_plane, true);
  const std::vector<int> labels = cloud->ClusterDBSCAN(0.006, 10);
  std::vector<size_t> size;
  for (int l : labels)
    if (l >= 0) {
      if (static_cast<size_t>(l) >= size.size()) size.resize(static_cast<size_t>(l) + 1, 0);
      ++size[static_cast<size_t>(l)];
    }
  const auto largest = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<size_t> keep;
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == largest) keep.push_back(i);
  cloud = cloud->SelectByIndex(keep);
  auto [mesh, density] = o3d::TriangleMesh::CreateFromPointCloudPoisson(*cloud, 9);
  std::vector<double> sorted = density;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 20),
                   sorted.end());
  const double cut = sorted[sorted.size() / 20];
  std::vector<bool> low(density.size());
  for (size_t i = 0; i < density.size(); ++i) low[i] = density[i] < cut;
  mesh->RemoveVerticesByMask(low);
  Mesh out;
  out.vertices = mesh->vertices_;
  out.triangles = mesh->triangles_;
  compute_vertex_normals(out);
  return out;
}

struct Tally {
  int scenes = 0, meets = 0, wins_mean = 0, wins_p95 = 0, loses_over_10pct = 0;
  double worst_mean = 0, worst_p95 = 0;
  std::string worst;
};

}  // namespace

int main(int argc, char** argv) {
  const unsigned first = argc > 1 ? static_cast<unsigned>(std::stoul(argv[1])) : 0;
  const unsigned count = argc > 2 ? static_cast<unsigned>(std::stoul(argv[2])) : 20;
  const unsigned touching = argc > 3 ? static_cast<unsigned>(std::stoul(argv[3])) : 4;
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  std::printf(
      "hardware threads %u, TBB uses %d; %u scenes of the family from %u, %u of the "
      "hard case; defaults only\n",
      std::thread::hardware_concurrency(), tbb::info::default_concurrency(), count, first,
      touching);
  std::printf("%-32s | %-36s | %-27s | %s\n", "scene", "nde5d: mean p95 seen far rigid  s",
              "Open3D: mean p95 seen far", "bars");
  const fs::path tmp = fs::temp_directory_path() / "nde5d_bench_family";
  // One scene with the defaults, beside the Open3D pipeline; prints its row.
  struct Row {
    fixtures::SceneScore s, r;
    bool meets = false;
    std::string name;
  };
  const auto run = [&](const fixtures::SceneSpec& spec) {
    const fixtures::Scene scene = fixtures::make_scene(spec);
    fs::remove_all(tmp);
    fixtures::write_capture(scene, tmp / "capture");
    pipeline::ReconstructJob job;
    job.capture = tmp / "capture";
    const auto t0 = Clock::now();
    const Mesh mesh = pipeline::run_reconstruct(job, tmp / "out").mesh;
    const double seconds = since(t0);
    Row row{fixtures::score(mesh, scene), fixtures::score(open3d_script(scene), scene), false,
            scene.name};
    const fixtures::SceneScore& s = row.s;
    const fixtures::SceneScore& r = row.r;
    row.meets = fixtures::meets_bars(s, scene);
    std::printf("%-32s | %5.3f %5.3f %5.3f %5.2f%% %4.2f %4.0f | %5.3f %5.3f %5.3f %6.2f%% | %s\n",
                scene.name.c_str(), s.accuracy.mean_m * 1e3, s.accuracy.p95_m * 1e3,
                s.completeness.p95_m * 1e3, s.far_area_fraction * 100, s.rigid_residual_m * 1e3,
                seconds, r.accuracy.mean_m * 1e3, r.accuracy.p95_m * 1e3,
                r.completeness.p95_m * 1e3, r.far_area_fraction * 100,
                row.meets ? "met" : "MISSED");
    std::fflush(stdout);
    return row;
  };
  Tally t;
  for (unsigned i = first; i < first + count; ++i) {
    const Row row = run(fixtures::family_spec(i));
    const fixtures::SceneScore& s = row.s;
    const fixtures::SceneScore& r = row.r;
    const bool meets = row.meets;
    ++t.scenes;
    t.meets += meets ? 1 : 0;
    t.wins_mean += s.accuracy.mean_m < r.accuracy.mean_m ? 1 : 0;
    t.wins_p95 += s.accuracy.p95_m < r.accuracy.p95_m ? 1 : 0;
    t.loses_over_10pct +=
        s.accuracy.mean_m > 1.1 * r.accuracy.mean_m || s.accuracy.p95_m > 1.1 * r.accuracy.p95_m
            ? 1
            : 0;
    if (s.accuracy.p95_m > t.worst_p95) {
      t.worst_p95 = s.accuracy.p95_m;
      t.worst_mean = s.accuracy.mean_m;
      t.worst = row.name;
    }
  }
  // The hard case, apart from the family: the vice's jaw touches the part,
  // and the defaults keep it (an empty-scene capture removes it; see
  // docs/reconstruction.md).
  if (touching > 0) std::printf("the hard case, the vice touching the part (defaults only):\n");
  for (unsigned k = 0; k < touching; ++k) (void)run(fixtures::vice_touching_spec(6 + 3 * k));
  fs::remove_all(tmp);
  std::printf(
      "bars met on %d of %d scenes; nde5d beats Open3D on mean in %d, on p95 in %d; loses by "
      "more than 10 %% in %d; worst p95 %.3f mm (mean %.3f) on %s\n"
      "(mm; far: mesh area > 10 mm from the part; rigid: the best fit's largest displacement, 0 "
      "for exact poses, judged in place; "
      "s: nde5d's wall time)\n",
      t.meets, t.scenes, t.wins_mean, t.wins_p95, t.loses_over_10pct, t.worst_p95 * 1e3,
      t.worst_mean * 1e3, t.worst.c_str());
  return 0;
}
