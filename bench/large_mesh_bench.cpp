// A 1000 x 1000 ray grid over a mesh of more than ten million triangles (the
// thesis' planner failed above 32,767 faces). Prints the time of each stage,
// the peak memory of planning, and the casting rate beside a bare Embree
// loop over the same rays and mesh.
//
//   build/bench/bench_large_mesh [cells_per_side=2237] [--no-file]
// 2237 cells per side make 2 * 2237^2 = 10,008,338 triangles. With --no-file
// the mesh is planned as generated; otherwise it goes through a binary PLY
// in the temp folder and io::read_mesh first (timed apart: "load").

#include <tbb/info.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "bare_embree.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/planner.hpp"
#include "peak_memory.hpp"

namespace {

using namespace nde5d;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A 2 m x 2 m wavy sheet: n x n cells, two triangles each, amplitude 5 cm.
Mesh wavy_sheet(int n) {
  Mesh m;
  m.vertices.reserve(static_cast<size_t>(n + 1) * (n + 1));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -1.0 + 2.0 * i / n, y = -1.0 + 2.0 * j / n;
      m.vertices.emplace_back(x, y, 0.05 * std::sin(3 * x) * std::cos(2 * y));
    }
  m.triangles.reserve(2 * static_cast<size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      m.triangles.emplace_back(a, a + 1, a + n + 2);
      m.triangles.emplace_back(a, a + n + 2, a + n + 1);
    }
  compute_vertex_normals(m);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  int cells = 2237;
  bool use_file = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-file") == 0)
      use_file = false;
    else
      cells = std::stoi(argv[i]);
  }
  std::printf("hardware threads %u, TBB uses %d\n", std::thread::hardware_concurrency(),
              tbb::info::default_concurrency());

  Mesh mesh = wavy_sheet(cells);
  std::printf("mesh: %zu triangles, %zu vertices\n", mesh.triangles.size(), mesh.vertices.size());
  if (use_file) {
    const auto path = std::filesystem::temp_directory_path() / "nde5d_bench_large_mesh.ply";
    io::write_mesh_ply(mesh, path);
    mesh = Mesh{};
    const auto t = Clock::now();
    io::MeshReport report;
    mesh = io::read_mesh(path, {}, &report);
    std::printf("load      %7.2f s  (binary PLY, %.0f MB, validated and repaired; peak %.2f GiB)\n",
                seconds_since(t), std::filesystem::file_size(path) / 1e6, bench::peak_rss_gib());
    std::filesystem::remove(path);
  }

  plan::PlanOptions options;
  options.standoff_m = 0.005;
  plan::Approach a;
  a.T_world_approach = plan::look_at_frame({0, 0, 1}, {0, 0, 0}, {0, 1, 0}, "bench");
  a.width_m = a.height_m = 1.9;
  a.resolution = std::array{1000, 1000};
  a.max_distance_m = 2.0;
  options.approaches = {a};

  bench::reset_peak_rss();
  const auto t0 = Clock::now();
  const raycast::Scene scene(mesh);
  const double t_bvh = seconds_since(t0);
  const auto t1 = Clock::now();
  plan::PlanResult planned = plan::plan_toolpath(&mesh, &scene, options);
  const double t_cast = seconds_since(t1);
  const auto t2 = Clock::now();
  const Toolpath path = order::order_rows(std::move(planned.path), order::RowOrder::zigzag);
  const double t_order = seconds_since(t2);
  const double plan_total = seconds_since(t0);
  const double peak = bench::peak_rss_gib();

  std::printf("bvh       %7.2f s\n", t_bvh);
  std::printf("raycast   %7.2f s  (%ld rays, %ld waypoints, incl. shading-normal adjacency)\n",
              t_cast, planned.approaches[0].rays, planned.approaches[0].hits);
  std::printf("order     %7.2f s\n", t_order);
  std::printf("plan      %7.2f s  total (bvh + raycast + order; target < 10 s)\n", plan_total);
  std::printf("peak RSS  %7.2f GiB during planning, mesh included (target < 6 GiB)\n", peak);
  std::printf("path      %7.3f m, %zu waypoints\n", path_length(path).total_m(),
              path.waypoints.size());

  // Reference: bare Embree on the same mesh and rays.
  const auto t3 = Clock::now();
  const bench::BareEmbree bare(mesh);
  const double t_bare_bvh = seconds_since(t3);
  const double step = 1.9 / 999;
  const auto t4 = Clock::now();
  const auto [bare_hits, tsum] =
      bare.cast_grid({-0.95, -0.95, 1}, {step, 0, 0}, {0, step, 0}, {0, 0, -1}, 1000, 1000);
  const double t_bare_cast = seconds_since(t4);
  std::printf("reference bare Embree: bvh %.2f s, cast %.3f s (%ld hits, t-sum %.1f)\n", t_bare_bvh,
              t_bare_cast, bare_hits, tsum);
  std::printf("ratio     planner raycast stage / bare cast = %.2fx slower; bvh %.2fx\n",
              t_cast / t_bare_cast, t_bvh / t_bare_bvh);
  return 0;
}
