// `nde5d plan` on a large part end to end, as a user runs it: the CLI in a
// child process, default options (so the certificate and the coverage run),
// a binary PLY from disk. Each stage of its report.json timings is printed
// beside a bare reference measured in the same run, in a child process of
// its own (so its peak memory is its own):
//   load      the file's bytes read (fread), and Open3D's ReadTriangleMesh
//   bvh       a bare Embree scene of the same triangles (ROBUST, like nde5d's)
//   raycast   the same grid cast bare (rtcIntersect16 over coherent tiles)
//   check     as many bare Embree point queries as the certificate made
//   coverage  one bare occlusion ray and one 8-nearest-reading query per face
//   write     the output folder's bytes written with fwrite and fsync
// and the two processes' peak memory (getrusage of each child).
//
//   build/bench/bench_end_to_end [cells_per_side=2237] [grid=1000]
// 2237 cells per side make 2 * 2237^2 = 10,008,338 triangles.

#include <fcntl.h>
#include <open3d/io/TriangleMeshIO.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <unistd.h>
#include <nanoflann.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bare_embree.hpp"
#include "fixtures/shapes.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "peak_memory.hpp"

namespace {

using namespace nde5d;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr double kHalf = 1.0;  // the sheet spans [-1, 1]^2 m
double height(double x, double y) { return 0.02 * std::sin(3 * x) * std::cos(2 * y); }

Mesh wavy_sheet(int n) {
  const std::vector<double> lines = fixtures::lin(-kHalf, kHalf, n);
  Mesh m = fixtures::height_field(lines, lines, height);
  m.vertex_normals.clear();  // a PLY of x y z and faces, as a scanner or CAD export writes
  return m;
}

// The approach grid: `grid` x `grid` rays over 1.9 m x 1.9 m from z = 1 m down.
constexpr double kSize = 1.9;
double grid_step(int grid) { return kSize / (grid - 1); }

struct Child {
  int status = -1;
  double seconds = 0.0;
  double peak_gib = 0.0;
};

Child run_child(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  const auto t = Clock::now();
  pid_t pid = 0;
  Child c;
  if (posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), environ) != 0) return c;
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  c.seconds = seconds_since(t);
  c.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.peak_gib = static_cast<double>(usage.ru_maxrss) / (1024.0 * 1024.0);  // kB
  posix_spawn_file_actions_destroy(&files);
  return c;
}

// The cloud the coverage reference queries: the grid's surface points.
struct Cloud {
  std::vector<Eigen::Vector3d> p;
  [[nodiscard]] size_t kdtree_get_point_count() const { return p.size(); }
  [[nodiscard]] double kdtree_get_pt(size_t i, size_t k) const { return p[i][static_cast<int>(k)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};

// The bare program: prints one JSON object of its stage times.
int bare(const fs::path& ply, int grid, long queries, long faces, double write_bytes,
         const fs::path& scratch) {
  nlohmann::json out;
  auto t = Clock::now();
  {
    std::FILE* f = std::fopen(ply.c_str(), "rb");
    std::vector<char> bytes(fs::file_size(ply));
    const size_t got = std::fread(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    out["bytes"] = seconds_since(t);
    out["bytes_read"] = got;
  }
  t = Clock::now();
  open3d::geometry::TriangleMesh o3d;
  open3d::io::ReadTriangleMesh(ply.string(), o3d);
  out["open3d_read"] = seconds_since(t);
  Mesh mesh;
  mesh.vertices = std::move(o3d.vertices_);
  for (const Eigen::Vector3i& tri : o3d.triangles_) mesh.triangles.push_back(tri);
  o3d.Clear();

  t = Clock::now();
  const bench::BareEmbree scene(mesh);
  out["bvh"] = seconds_since(t);
  const double step = grid_step(grid);
  t = Clock::now();
  const auto [hits, tsum] = scene.cast_grid({-kSize / 2, -kSize / 2, 1}, {step, 0, 0}, {0, step, 0},
                                            {0, 0, -1}, grid, grid);
  out["raycast"] = seconds_since(t);
  out["hits"] = hits;
  out["peak_gib"] = bench::peak_rss_gib();  // the bare program: read, scene, cast

  // The certificate's queries: along each grid point's probe axis (21
  // samples, 5 mm apart from the surface up), as many as it made.
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<size_t>(queries));
  for (long k = 0; static_cast<long>(points.size()) < queries; ++k) {
    const long g = (k / 21) % (static_cast<long>(grid) * grid);
    const double x = -kSize / 2 + step * static_cast<double>(g / grid);
    const double y = -kSize / 2 + step * static_cast<double>(g % grid);
    points.emplace_back(x, y, height(x, y) + 0.005 * static_cast<double>(k % 21));
  }
  t = Clock::now();
  const auto [near, dsum] = scene.closest_points(points, 0.035);
  out["check"] = seconds_since(t);
  out["check_found"] = near;

  // Coverage: per face, the ray to the approach and the nearest readings.
  std::vector<Eigen::Vector3d> centroids(static_cast<size_t>(faces));
  for (size_t f = 0; f < centroids.size(); ++f) {
    const Eigen::Vector3i& tri = mesh.triangles[f % mesh.triangles.size()];
    centroids[f] = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0 +
                   Eigen::Vector3d(0, 0, 1e-5);
  }
  Cloud cloud;
  for (int r = 0; r < grid; ++r)
    for (int c = 0; c < grid; ++c) {
      const double x = -kSize / 2 + step * r, y = -kSize / 2 + step * c;
      cloud.p.emplace_back(x, y, height(x, y));
    }
  t = Clock::now();
  const long blocked = scene.occluded(centroids, {0, 0, 1}, 1.0);
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>,
                                                   Cloud, 3, unsigned>;
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<double> nearest(centroids.size());
  tbb::parallel_for(size_t{0}, centroids.size(), [&](size_t f) {
    unsigned index[8];
    double d2[8];
    nanoflann::KNNResultSet<double, unsigned> set(8);
    set.init(index, d2);
    tree.findNeighbors(set, centroids[f].data(), nanoflann::SearchParams());
    nearest[f] = d2[0];
  });
  out["coverage"] = seconds_since(t);
  out["coverage_blocked"] = blocked;

  // The outputs' bytes, written and synced.
  t = Clock::now();
  {
    const std::vector<char> block(1 << 20, 'x');
    std::FILE* f = std::fopen((scratch / "bytes.bin").c_str(), "wb");
    for (double left = write_bytes; left > 0; left -= static_cast<double>(block.size()))
      std::fwrite(block.data(), 1,
                  static_cast<size_t>(std::min(left, static_cast<double>(block.size()))), f);
    std::fflush(f);
    fsync(fileno(f));
    std::fclose(f);
  }
  out["write"] = seconds_since(t);
  fs::remove(scratch / "bytes.bin");
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 8 && std::strcmp(argv[1], "--bare") == 0)
    return bare(argv[2], std::stoi(argv[3]), std::stol(argv[4]), std::stol(argv[5]),
                std::stod(argv[6]), argv[7]);
  const int cells = argc > 1 ? std::stoi(argv[1]) : 2237;
  const int grid = argc > 2 ? std::stoi(argv[2]) : 1000;
  std::printf("hardware threads %u, TBB uses %d\n", std::thread::hardware_concurrency(),
              tbb::info::default_concurrency());

  const fs::path dir = fs::temp_directory_path() / "nde5d_bench_end_to_end";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path ply = dir / "sheet.ply";
  {
    const Mesh mesh = wavy_sheet(cells);
    io::write_mesh_ply(mesh, ply);
    std::printf("part: wavy 2 m sheet, %zu triangles, %zu vertices, binary PLY %.0f MB\n",
                mesh.triangles.size(), mesh.vertices.size(),
                static_cast<double>(fs::file_size(ply)) / 1e6);
  }
  // The job a user writes for it, run by `nde5d run` with its defaults: the
  // plan (certified, coverage measured), then scene.html and report.md.
  std::ofstream(dir / "job.yaml") << "mesh: {path: sheet.ply}\nplan:\n  approaches:\n"
                                  << "    - {origin: [0, 0, 1], look_at: [0, 0, 0], up: [0, 1, 0], "
                                  << "size: [" << kSize << ", " << kSize << "], resolution: ["
                                  << grid << ", " << grid << "]}\n";
  const Child plan =
      run_child({NDE5D_CLI, "run", (dir / "job.yaml").string(), "--out", (dir / "out").string()},
                dir / "run.log");
  if (plan.status != 0 && plan.status != 3) {
    std::printf("nde5d run failed (exit %d); see %s\n", plan.status, (dir / "run.log").c_str());
    return 1;
  }
  std::ifstream report_file(dir / "out" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  const nlohmann::json& timings = report["timings"];
  const long queries = report["certificate"]["distance_queries"].get<long>();
  const long faces = report["mesh"]["triangles"].get<long>();
  double bytes = 0.0;  // what the plan wrote (not scene.html and the report page)
  for (const auto& name : report["stages"]["plan"]["files"])
    bytes += static_cast<double>(fs::file_size(dir / "out" / name.get<std::string>()));

  const fs::path self = fs::read_symlink("/proc/self/exe");
  run_child({self.string(), "--bare", ply.string(), std::to_string(grid), std::to_string(queries),
             std::to_string(faces), std::to_string(bytes), dir.string()},
            dir / "bare.json");
  std::ifstream bare_file(dir / "bare.json");
  const nlohmann::json b = nlohmann::json::parse(bare_file);

  const auto t = [&](const char* stage) { return timings.value(stage, 0.0); };
  std::printf("\n%-9s %9s %9s %7s  %s\n", "stage", "nde5d s", "bare s", "ratio", "bare reference");
  const auto row = [&](const char* stage, double ours, double ref, const std::string& what) {
    std::printf("%-9s %9.2f %9.2f %6.2fx  %s\n", stage, ours, ref, ref > 0 ? ours / ref : 0.0,
                what.c_str());
  };
  row("load", t("load"), b["open3d_read"].get<double>(),
      "Open3D ReadTriangleMesh (the bytes alone: " +
          std::to_string(b["bytes"].get<double>()).substr(0, 4) + " s)");
  row("bvh", t("bvh"), b["bvh"].get<double>(), "Embree scene, ROBUST");
  row("raycast", t("raycast"), b["raycast"].get<double>(),
      "the same " + std::to_string(grid * grid) + " rays, rtcIntersect16 tiles");
  row("cell", t("cell"), 0.0, "(none: the planner's scene is the certificate's)");
  row("check", t("check"), b["check"].get<double>(),
      std::to_string(queries) + " Embree point queries (the certificate's count)");
  row("coverage", t("coverage"), b["coverage"].get<double>(),
      "an occlusion ray and an 8-NN query per face (" + std::to_string(faces) + ")");
  row("write", t("write"), b["write"].get<double>(),
      std::to_string(static_cast<long>(bytes / 1e6)) + " MB fwrite + fsync");
  double bare_total = 0.0;
  for (const char* k : {"open3d_read", "bvh", "raycast", "check", "coverage", "write"})
    bare_total += b[k].get<double>();
  row("plan", t("total"), bare_total, "every stage above, bare");
  row("view", plan.seconds - t("total"), 0.0,
      "(none: scene.html and report.md's two pictures; the viewer's issue)");
  const double bare_plan =
      b["open3d_read"].get<double>() + b["bvh"].get<double>() + b["raycast"].get<double>();
  std::printf(
      "\nend to end: nde5d run %.2f s (exit %d), its plan %.2f s, vs the bare read + "
      "scene + cast %.2f s: run %.2fx, plan %.2fx (target <= 2x)\n",
      plan.seconds, plan.status, t("total"), bare_plan, plan.seconds / bare_plan,
      t("total") / bare_plan);
  const double bare_peak = b["peak_gib"].get<double>();
  std::printf(
      "peak memory: nde5d run %.2f GiB vs the bare read + scene + cast %.2f GiB: %.2fx "
      "(target <= 1.2x)\n",
      plan.peak_gib, bare_peak, plan.peak_gib / bare_peak);
  std::printf("waypoints %ld, certificate violations %ld, coverage %.4f; outputs:",
              report["waypoints"].get<long>(), report["certificate"]["violation_count"].get<long>(),
              report["coverage"].value("fraction", 0.0));
  for (const auto& e : fs::directory_iterator(dir / "out"))
    std::printf(" %s %.0f MB", e.path().filename().c_str(),
                static_cast<double>(fs::file_size(e.path())) / 1e6);
  std::printf("\n");
  fs::remove_all(dir);
  return 0;
}
