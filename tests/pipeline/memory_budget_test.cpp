// Limits up front: mesh sizes read from headers, budgets in bytes or a
// share of the machine, and a job over its budget refused naming both.

#include "nde5d/pipeline/memory_budget.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/mesh_size.hpp"
#include "nde5d/nde/ascan.hpp"

namespace nde5d::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("nde5d_memory_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(MemoryBudget, MeshSizesComeFromTheHeaders) {
  const fs::path dir = scratch("sizes");
  const Mesh plate = fixtures::plane(1.0, 1.0, 7, 5);  // 70 triangles
  io::write_mesh_ply(plate, dir / "plate.ply");
  EXPECT_EQ(io::mesh_file_triangles(dir / "plate.ply"), 70.0);
  std::ofstream(dir / "quad.off")
      << "OFF\n# a comment\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  EXPECT_EQ(io::mesh_file_triangles(dir / "quad.off"), 1.0);
  std::ofstream(dir / "inline.off") << "OFF 3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n";
  EXPECT_EQ(io::mesh_file_triangles(dir / "inline.off"), 1.0);
  {  // a binary STL of 3 facets
    std::ofstream stl(dir / "three.stl", std::ios::binary);
    const std::string header(80, ' ');
    stl.write(header.data(), 80);
    const std::uint32_t n = 3;
    stl.write(reinterpret_cast<const char*>(&n), 4);
    const std::string facet(50, '\0');
    for (int i = 0; i < 3; ++i) stl.write(facet.data(), 50);
  }
  EXPECT_EQ(io::mesh_file_triangles(dir / "three.stl"), 3.0);
  EXPECT_EQ(io::mesh_file_triangles(dir / "absent.ply"), 0.0);
}

// A log's rows are counted from its first MiB; its text and parsed rows
// both count, and a log not written yet (a simulated scan's) does not.
TEST(MemoryBudget, LogsAreEstimatedFromTheirHeads) {
  const fs::path dir = scratch("logs");
  {
    std::ofstream readings(dir / "readings.csv");
    readings << "t,amp,tof\n";
    for (int i = 0; i < 200'000; ++i) readings << i * 1e-3 << ',' << (i % 97) * 0.01 << ",1.5e-6\n";
  }
  FuseJob job;
  job.mesh.path = dir / "absent.ply";
  job.poses = dir / "not_yet.csv";
  job.readings = dir / "readings.csv";
  const MemoryEstimate e = estimate_fuse_memory(job);
  const auto size = static_cast<double>(fs::file_size(dir / "readings.csv"));
  // 200,001 lines, their lengths growing: the head's rate is within 10 %.
  const double rows = (e.bytes - size) / (3 * 8.0 + kBytesPerLogRow);
  EXPECT_NEAR(rows, 200'001.0, 20'000.0) << e.what;
  EXPECT_NE(e.what.find("rows of readings.csv"), std::string::npos) << e.what;
  EXPECT_EQ(e.what.find("not_yet"), std::string::npos) << e.what;
}

// A-scans count their file and their samples as floats, by the value size
// their header gives; a header that cannot be read counts the worst case.
TEST(MemoryBudget, AScansCountTheirSamplesAsFloats) {
  const fs::path dir = scratch("npy");
  const std::vector<float> values(3000, 0.5f);
  std::ofstream(dir / "f4.npy", std::ios::binary) << nde::npy_bytes(values, 30, 100);
  std::ofstream(dir / "i2.npy", std::ios::binary) << nde::npy_bytes(values, 30, 100, true);
  std::ofstream(dir / "bad.npy", std::ios::binary) << std::string(500, 'x');
  const auto estimate = [&](const std::string& name) {
    FuseJob job;
    job.mesh.path = dir / "absent.ply";
    job.poses = dir / "not_yet.csv";
    job.ascans = AScanInput{dir / name, dir / "no_times.csv", {}};
    return estimate_fuse_memory(job).bytes / static_cast<double>(fs::file_size(dir / name));
  };
  EXPECT_DOUBLE_EQ(estimate("f4.npy"), 2.0);
  EXPECT_DOUBLE_EQ(estimate("i2.npy"), 3.0);
  EXPECT_DOUBLE_EQ(estimate("bad.npy"), 5.0);
}

TEST(MemoryBudget, BudgetsInBytesOrAShareOfTheMachine) {
  EXPECT_DOUBLE_EQ(parse_memory_budget("8 GB"), 8e9);
  EXPECT_DOUBLE_EQ(parse_memory_budget("512MB"), 512e6);
  EXPECT_DOUBLE_EQ(parse_memory_budget("2 GiB"), 2.0 * 1024 * 1024 * 1024);
  EXPECT_DOUBLE_EQ(parse_memory_budget("1000"), 1000.0);
  ASSERT_GT(machine_memory_bytes(), 0.0);
  EXPECT_NEAR(parse_memory_budget("50 %"), 0.5 * machine_memory_bytes(), 1.0);
  for (const char* bad : {"8 parsecs", "0 GB", "-1 GB", "150 %", "lots", ""})
    EXPECT_THROW(parse_memory_budget(bad), OptionError) << bad;
}

// A 10^4 x 10^4 grid over a mesh whose header claims 10^8 triangles: the
// estimate names both and the budget's option; within budget, no error.
TEST(MemoryBudget, AJobOverItsBudgetIsRefusedNamingTheEstimate) {
  const fs::path dir = scratch("refuse");
  std::ofstream(dir / "huge.ply")
      << "ply\nformat binary_little_endian 1.0\nelement vertex 50000000\n"
         "property float x\nproperty float y\nproperty float z\n"
         "element face 100000000\nproperty list uchar int vertex_indices\n"
         "end_header\n";
  PlanJob job;
  job.mesh = MeshSource{dir / "huge.ply", "m"};
  plan::Approach a;
  a.width_m = a.height_m = 1.0;
  a.resolution = std::array{1000, 1000};
  job.plan.approaches = {a};
  const MemoryEstimate e = estimate_plan_memory(job);
  EXPECT_DOUBLE_EQ(e.bytes, 1e8 * kBytesPerTriangle + 1e6 * kBytesPerRay);
  EXPECT_NE(e.what.find("1e+08 triangles of huge.ply ~ 20.0 GB"), std::string::npos) << e.what;
  EXPECT_NE(e.what.find("1e+06 grid points ~ 400 MB"), std::string::npos) << e.what;
  try {
    check_memory_budget(e, 16e9);
    FAIL() << "not refused";
  } catch (const InputError& err) {
    const std::string what = err.what();
    EXPECT_NE(what.find("about 20.4 GB of memory"), std::string::npos) << what;
    EXPECT_NE(what.find("more than --max-memory 16.0 GB allows"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(check_memory_budget(e, 50e9));
}

}  // namespace
}  // namespace nde5d::pipeline
