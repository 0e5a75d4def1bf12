// `nde5d fuse`'s work on a long scan: N scalar readings against N poses
// (1 kHz each, a 1 m x 1 m plate scanned in rows 2 mm apart at 50 mm/s),
// run as the command runs it (pipeline::run_fuse: files streamed, fused,
// every output written), beside the bare cost of reading the same files a
// block at a time and parsing every number in them with std::from_chars,
// in the same run; peak memory of each. Then N / 100 A-scans of 2,048
// samples gated (front wall and a defect gate following it) beside a bare
// pass over the same samples.
//
//   build/bench/bench_fuse [readings=10000000]

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "fixtures/shapes.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/fuse.hpp"
#include "nde5d/nde/simulate.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/pipeline/nde_stage.hpp"
#include "nde5d/plan/planner.hpp"
#include "peak_memory.hpp"

namespace fs = std::filesystem;
using namespace nde5d;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void write_file(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

// Every number of a CSV parsed and summed, the file read 8 MB at a time:
// the least a streaming reader must do.
double bare_parse(const fs::path& file) {
  double sum = 0;
  std::FILE* f = std::fopen(file.c_str(), "rb");
  std::string buf;
  size_t carry = 0;
  bool header = true;
  for (;;) {
    buf.resize(carry + (size_t{8} << 20));
    const size_t got = std::fread(buf.data() + carry, 1, size_t{8} << 20, f);
    buf.resize(carry + got);
    const size_t end = got ? buf.rfind('\n') + 1 : buf.size();
    const char* p = buf.data();
    const char* e = buf.data() + end;
    if (header) {
      while (p < e && *p != '\n') ++p;
      header = false;
    }
    while (p < e) {
      ++p;
      double v = 0;
      const auto r = std::from_chars(p, e, v);
      if (r.ec == std::errc()) {
        sum += v;
        p = r.ptr;
      }
      while (p < e && *p != ',' && *p != '\n') ++p;
    }
    carry = buf.size() - end;
    buf.erase(0, end);
    if (!got) break;
  }
  std::fclose(f);
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 10000000L;
  std::printf("hardware threads %u, TBB uses %d; %ld readings against as many poses\n",
              std::thread::hardware_concurrency(), tbb::info::default_concurrency(), n);
  // The plate and a raster long enough for n readings at 1 kHz and 50 mm/s.
  const Mesh plate = fixtures::plane(1.2, 1.2, 12, 12);
  const raycast::Scene scene(plate);
  const double length_m = static_cast<double>(n) / 1000.0 * 0.05;
  const int rows = std::max(2, static_cast<int>(std::ceil(length_m / 1.0)));
  plan::Approach ap;
  ap.T_world_approach = plan::look_at_frame({0, 0, 1}, {0, 0, 0}, {0, 1, 0}, "approach");
  ap.width_m = 0.002 * (rows - 1);
  ap.height_m = 1.0;
  ap.resolution = std::array<int, 2>{rows, 101};
  ap.max_distance_m = 2.0;
  plan::PlanOptions po;
  po.approaches = {ap};
  po.standoff_m = 0.005;
  const Toolpath path =
      order::order_rows(plan::plan_toolpath(&plate, &scene, po).path, order::RowOrder::zigzag);
  nde::SimulateOptions sim;
  sim.pose_rate_hz = 1000;
  sim.reading_rate_hz = 1000;
  sim.transit_speed_mps = 0.05;
  sim.clock_offset_s = 0.02;
  sim.defects = {{nde::DefectKind::flat_bottom_hole,
                  {0.1, 0.1, 0.01},
                  0.006,
                  0.0,
                  0.002,
                  0.01,
                  Eigen::Vector3d::UnitX()}};
  const fs::path dir = fs::temp_directory_path() / "nde5d_bench_fuse";
  fs::create_directories(dir);
  {
    const nde::SimulatedScan scan = nde::simulate(plate, scene, path, sim);
    write_file(dir / "poses.csv", nde::pose_log_csv(scan.poses));
    write_file(dir / "readings.csv", nde::readings_csv(scan.readings));
    std::printf("simulated %.0f s of scanning: %zu poses, %zu readings\n", scan.duration_s,
                scan.poses.t_s.size(), scan.readings.size());
  }
  io::write_mesh_ply(plate, dir / "plate.ply");
  write_file(dir / "toolpath.csv", io::toolpath_to_csv(path));

  // nde5d fuse, as the command runs it.
  pipeline::FuseJob job;
  job.mesh.path = dir / "plate.ply";
  job.poses = dir / "poses.csv";
  job.readings = dir / "readings.csv";
  job.toolpath = dir / "toolpath.csv";
  job.fuse.clock_offset_s = sim.clock_offset_s;
  bench::reset_peak_rss();
  const double base_gib = bench::peak_rss_gib();
  auto t0 = std::chrono::steady_clock::now();
  const pipeline::FuseSummary fused = pipeline::run_fuse(job, dir / "out", nullptr);
  const double fuse = seconds_since(t0);
  const double fuse_gib = bench::peak_rss_gib() - base_gib;

  // The bare cost: the bytes, a block at a time, and every number in them.
  bench::reset_peak_rss();
  const double bare_base = bench::peak_rss_gib();
  t0 = std::chrono::steady_clock::now();
  const double checksum = bare_parse(dir / "poses.csv") + bare_parse(dir / "readings.csv");
  const double bare = seconds_since(t0);
  const double bare_gib = bench::peak_rss_gib() - bare_base;
  std::printf(
      "files: %.0f MB of poses, %.0f MB of readings\n"
      "  bare: read + every number parsed %.2f s (checksum %.3g), peak %.3f GiB\n"
      "  nde5d fuse (read, fuse, write every output): %.2f s (target <= 10 s for 10M) = %.2fx "
      "bare; peak RSS %.3f GiB above the %.2f GiB before\n"
      "  imaged %zu of %zu\n",
      static_cast<double>(fs::file_size(dir / "poses.csv")) / 1e6,
      static_cast<double>(fs::file_size(dir / "readings.csv")) / 1e6, bare, checksum, bare_gib,
      fuse, fuse / bare, fuse_gib, base_gib, fused.imaged, fused.readings_in);
  std::printf("  its stages (report.json timings): %s\n",
              nlohmann::json::parse(io::read_text_file(dir / "out" / "report.json"))["timings"]
                  .dump()
                  .c_str());

  // A-scans: n / 100 of 2,048 samples, gated, beside a bare pass over them.
  const size_t count = static_cast<size_t>(std::max(1L, n / 100));
  nde::AScans scans;
  scans.count = count;
  scans.samples = 2048;
  scans.full_scale = 32767;
  scans.data.resize(count * 2048);
  for (size_t k = 0; k < scans.data.size(); ++k)
    scans.data[k] = static_cast<float>(((k * 2654435761u) >> 16) % 2000) - 1000.0f;
  for (size_t k = 0; k < count; ++k) {
    scans.data[k * 2048 + 400] = 26000;
    scans.data[k * 2048 + 700 + k % 50] = -12000;
  }
  std::vector<double> times(count);
  for (size_t k = 0; k < count; ++k) times[k] = 0.001 * static_cast<double>(k);
  nde::AScanSetup setup;
  setup.gates = {
      {"front", 1e-6, 6e-6, 50, nde::GateMode::absolute, nde::TimeOfFlight::peak, ""},
      {"defect", 1e-6, 6e-6, 20, nde::GateMode::absolute, nde::TimeOfFlight::peak, "front"}};
  t0 = std::chrono::steady_clock::now();
  double bare_sum = 0;
  for (float v : scans.data) bare_sum += std::abs(v);
  const double bare_pass = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const nde::Readings gated = nde::gate_features(scans, times, setup);
  const double gating = seconds_since(t0);
  std::printf(
      "A-scans: %zu of 2048 samples gated in %.2f s (target <= 10 s for 100,000), bare pass "
      "%.3f s (checksum %.3g): %.1fx\n",
      count, gating, bare_pass, bare_sum, gating / bare_pass);
  (void)gated;
  if (!std::getenv("NDE5D_BENCH_KEEP")) fs::remove_all(dir);  // kept: to profile `nde5d fuse`
  return 0;
}
