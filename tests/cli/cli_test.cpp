// The CLI's contract: exit 0 with all outputs, or exit 2 with one clear line
// naming the file, field or flag, and no output at all.

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "fixtures/cli.hpp"
#include "fixtures/shapes.hpp"
#include "nde5d/depth/virtual_camera.hpp"
#include "nde5d/io/depth_io.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/nde/formats.hpp"
#include "nde5d/nde/fuse.hpp"

namespace {

namespace fs = std::filesystem;

using Result = nde5d::fixtures::CliResult;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("nde5d_cli_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Result run(const std::string& args, const fs::path& dir) {
  return nde5d::fixtures::run_cli(args, dir);
}

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A panel mesh in a temp folder and the flags of a good plan over it.
struct Fixture {
  fs::path dir, mesh, out;
  std::string flags;
};

Fixture make_fixture(const std::string& name) {
  Fixture f;
  f.dir = scratch(name);
  f.mesh = f.dir / "panel.ply";
  f.out = f.dir / "out";
  nde5d::io::write_mesh_ply(nde5d::fixtures::plane(2.0, 2.0, 4, 4), f.mesh);
  f.flags = "plan --mesh " + f.mesh.string() + " --out " + f.out.string() +
            " --origin 0,0,1 --look-at 0,0,0 --up 0,1,0 --size 2,2 --resolution 11,30";
  return f;
}

void expect_bad_input(const Result& r, const std::string& needle, const fs::path& out) {
  nde5d::fixtures::record_bad_input(r);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
  EXPECT_FALSE(fs::exists(out)) << "partial output left in " << out;
  // No staging folder left behind either.
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(Cli, PlansTheThesisPanelAndWritesEveryOutput) {
  const Fixture f = make_fixture("good");
  const Result r = run(f.flags + " --standoff '5 mm'", f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(read(f.out / "report.json"));
  EXPECT_EQ(report["rays"], 330);
  EXPECT_EQ(report["hits"], 330);
  EXPECT_EQ(report["misses"], 0);
  EXPECT_EQ(report["back_faces"], 0);
  EXPECT_EQ(report["waypoints"], 330);
  EXPECT_NEAR(report["path_length_m"]["total"].get<double>(), 24.0, 24e-9);
  for (const char* stage : {"load", "raycast", "order", "write"})
    EXPECT_TRUE(report["timings"].contains(stage)) << stage;
  EXPECT_DOUBLE_EQ(report["options"]["plan"]["standoff"].get<double>(), 0.005);
  const std::string csv = read(f.out / "toolpath.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 331);
  // toolpath.npy holds the same path; toolpath.json only on request.
  const nde5d::Toolpath npy = nde5d::io::read_toolpath(f.out / "toolpath.npy");
  EXPECT_EQ(nde5d::io::toolpath_to_csv(npy), csv);
  EXPECT_FALSE(fs::exists(f.out / "toolpath.json"));
  ASSERT_EQ(
      run(f.flags + " --standoff '5 mm' --toolpath-json --toolpath-csv never", f.dir).exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(read(f.out / "toolpath.json"))["waypoints"].size(), 330u);
  EXPECT_FALSE(fs::exists(f.out / "toolpath.csv"));
  EXPECT_EQ(nde5d::io::toolpath_to_csv(nde5d::io::read_toolpath(f.out / "toolpath.npy")), csv);
}

TEST(CliBadInput, AToolpathNpyCutShortOrOfAnotherKind) {
  const Fixture f = make_fixture("bad_npy");
  ASSERT_EQ(run(f.flags, f.dir).exit_code, 0);
  const std::string good = read(f.out / "toolpath.npy");
  write(f.dir / "short.npy", good.substr(0, good.size() - 50));
  expect_bad_input(run("order --toolpath " + (f.dir / "short.npy").string() + " --out " +
                           (f.dir / "o1").string(),
                       f.dir),
                   "short.npy: the header says 330 waypoints", f.dir / "o1");
  write(f.dir / "path.txt", read(f.out / "toolpath.csv"));
  expect_bad_input(
      run("order --toolpath " + (f.dir / "path.txt").string() + " --out " + (f.dir / "o2").string(),
          f.dir),
      "path.txt: a toolpath is a .npy or a .csv file", f.dir / "o2");
}

// NumPy reads toolpath.npy as it is, fields by name (docs/formats.md), to
// the same numbers as toolpath.csv. Debian's python3-numpy (scripts/setup).
TEST(CliOutputs, NumpyReadsTheToolpathAsTheCsvHoldsIt) {
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "no /usr/bin/python3 with numpy (Debian python3-numpy)";
  const Fixture f = make_fixture("numpy");
  ASSERT_EQ(run(f.flags + " --standoff '5 mm'", f.dir).exit_code, 0);
  write(f.dir / "check.py", R"(import csv, sys, numpy
a = numpy.load(sys.argv[1])
rows = list(csv.DictReader(open(sys.argv[2])))
kinds = ["surface", "approach", "retract", "transit", "home"]
assert len(a) == len(rows), (len(a), len(rows))
for r, w in zip(rows, a):
    for k in ("x", "y", "z", "qw", "qx", "qy", "qz", "nx", "ny", "nz", "u", "v"):
        assert float(r[k]) == w[k], (k, r[k], w[k])
    for k in ("segment", "row", "col", "face"):
        assert int(r[k]) == w[k], (k, r[k], w[k])
    assert kinds[w["kind"]] == r["kind"]
print(len(a))
)");
  const std::string command = "/usr/bin/python3 " + (f.dir / "check.py").string() + " " +
                              (f.out / "toolpath.npy").string() + " " +
                              (f.out / "toolpath.csv").string() + " > " +
                              (f.dir / "numpy.out").string() + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << read(f.dir / "numpy.out");
  EXPECT_EQ(read(f.dir / "numpy.out"), "330\n");
}

TEST(Cli, ProgressIsDrawnOnATerminalOnly) {
  const Fixture f = make_fixture("progress");
  const Result piped = run(f.flags, f.dir);
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.err.find('\r'), std::string::npos) << piped.err;
  // script(1) gives the command a pseudo-terminal and copies what it drew.
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1)";
  const fs::path typescript = f.dir / "tty.txt";
  const std::string cmd = "script -qec \"" + std::string(NDE5D_CLI) + " " + f.flags + "\" " +
                          typescript.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string tty = read(typescript);
  for (const char* step : {"load", "bvh", "raycast", "order", "write"})
    EXPECT_NE(tty.find("\rnde5d: " + std::string(step)), std::string::npos) << step << "\n" << tty;
  EXPECT_NE(tty.find("1/1 [####################]"), std::string::npos) << tty;
  // --quiet silences it on a terminal too.
  const std::string quiet = "script -qec \"" + std::string(NDE5D_CLI) + " --quiet " + f.flags +
                            "\" " + typescript.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(quiet.c_str()), 0);
  EXPECT_EQ(read(typescript).find("nde5d: load"), std::string::npos);
}

TEST(Cli, JobFileAndFlagsMeanTheSame) {
  const Fixture f = make_fixture("same");
  write(f.dir / "job.yaml", R"(mesh: {path: panel.ply, units: m}
plan:
  approaches:
    - origin: [0, 0, 1]
      look_at: [0, 0, 0]
      up: [0, 1, 0]
      size: [2, 2]
      resolution: [11, 30]
  standoff: 5 mm
  order: zigzag
)");
  ASSERT_EQ(run(f.flags + " --standoff 0.005", f.dir).exit_code, 0);
  const std::string from_flags = read(f.out / "toolpath.csv");
  const fs::path out2 = f.dir / "out2";
  const Result r =
      run("plan --job " + (f.dir / "job.yaml").string() + " --out " + out2.string(), f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read(out2 / "toolpath.csv"), from_flags);
  // A flag overrides the job: a step replaces the job's resolution.
  const fs::path out3 = f.dir / "out3";
  ASSERT_EQ(
      run("plan --job " + (f.dir / "job.yaml").string() + " --step 0.5,0.5 --out " + out3.string(),
          f.dir)
          .exit_code,
      0);
  EXPECT_EQ(nlohmann::json::parse(read(out3 / "report.json"))["rays"], 25);
}

TEST(Cli, RunSubcommandRunsTheJob) {
  const Fixture f = make_fixture("run");
  write(f.dir / "job.yaml",
        "mesh: {path: panel.ply}\nplan:\n  approaches:\n    - {origin: [0, 0, 1], "
        "look_at: [0, 0, 0], size: [1, 1], resolution: [3, 3]}\n");
  const Result r =
      run("run " + (f.dir / "job.yaml").string() + " --report none --out " + f.out.string(), f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(read(f.out / "report.json"))["waypoints"], 9);
}

TEST(CliBadInput, MissingMeshFile) {
  const Fixture f = make_fixture("nomesh");
  fs::remove(f.mesh);
  expect_bad_input(run(f.flags, f.dir), f.mesh.string(), f.out);
}

TEST(CliBadInput, ZeroByteMesh) {
  const Fixture f = make_fixture("zerobyte");
  write(f.mesh, "");
  expect_bad_input(run(f.flags, f.dir), f.mesh.string(), f.out);
}

TEST(CliBadInput, GarbageMesh) {
  const Fixture f = make_fixture("garbage");
  std::string junk(4096, '\0');
  for (size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<char>((i * 2654435761u) >> 13);
  write(f.mesh, junk);
  expect_bad_input(run(f.flags, f.dir), f.mesh.string(), f.out);
}

// The coverage a job asks for: reached, the plan passes and says it; missed
// (a footprint far smaller than the grid), it exits 3 with every output
// written, coverage.ply among them.
TEST(Cli, AMissedMinimumCoverageExits3WithEverythingWritten) {
  const Fixture f = make_fixture("coverage");
  const std::string flags = f.flags + " --set 'plan.coverage.min_coverage=99.5 %'";
  Result r = run(flags, f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto report = nlohmann::json::parse(read(f.out / "report.json"));
  EXPECT_GE(report["coverage"]["fraction"].get<double>(), 0.995);
  EXPECT_TRUE(report["coverage"]["ok"].get<bool>());
  EXPECT_NE(r.err.find("coverage:"), std::string::npos) << r.err;

  r = run(flags + " --set 'plan.coverage.footprint=5 mm'", f.dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("below plan.coverage.min_coverage 99.50 %"), std::string::npos) << r.err;
  report = nlohmann::json::parse(read(f.out / "report.json"));
  EXPECT_FALSE(report["coverage"]["ok"].get<bool>());
  EXPECT_LT(report["coverage"]["fraction"].get<double>(), 0.5);
  for (const char* file : {"toolpath.csv", "coverage.ply", "report.json"})
    EXPECT_TRUE(fs::exists(f.out / file)) << file;
  // The coloured region reads back as the region.
  const nde5d::Mesh region = nde5d::io::read_mesh(f.out / "coverage.ply");
  EXPECT_EQ(region.triangles.size(), report["coverage"]["region_faces"].get<size_t>());
}

// The REACH panel in its cell, planned by slicing instead of the ray grid:
// linked, solved for the arm, certified with it, the program written.
TEST(CliRun, TheCellExamplePlansBySlicingThroughTheRobot) {
  const fs::path dir = scratch("cell_slice");
  const fs::path out = dir / "out";
  const Result r =
      run("run " + (fs::path(NDE5D_SOURCE_DIR) / "examples/cell/job.yaml").string() + " --out " +
              out.string() + " --report none --no-view --set plan.method=slice",
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report["options"]["plan"]["method"], "slice");
  EXPECT_TRUE(report["certificate"]["ok"].get<bool>());
  EXPECT_NE(report["certificate"]["motion"].get<std::string>().find("with the arm"),
            std::string::npos);
  EXPECT_EQ(report["robot"]["unreachable_count"].get<size_t>(), 0u);
  EXPECT_GE(report["coverage"]["fraction"].get<double>(), 0.995);
  EXPECT_TRUE(fs::exists(out / "PANEL_UT.LS"));
}

TEST(CliBadInput, CoverageOptionsOutOfRange) {
  const Fixture f = make_fixture("coverage_bad");
  expect_bad_input(run(f.flags + " --set 'plan.coverage.min_coverage=150 %'", f.dir),
                   "plan.coverage.min_coverage", f.out);
  expect_bad_input(run(f.flags + " --set 'plan.coverage.min_coverage=99.5 percent'", f.dir),
                   "plan.coverage.min_coverage", f.out);
  expect_bad_input(run(f.flags + " --set plan.coverage.footprint=0", f.dir),
                   "plan.coverage.footprint", f.out);
  expect_bad_input(run(f.flags + " --set 'plan.coverage.ellipse=[2 mm, 0]'", f.dir),
                   "plan.coverage.ellipse[1]", f.out);
  expect_bad_input(run(f.flags + " --set 'plan.coverage.footprint=2 mm' --set "
                                 "'plan.coverage.ellipse=[2 mm, 3 mm]'",
                       f.dir),
                   "plan.coverage: give footprint or ellipse, not both", f.out);
  expect_bad_input(run(f.flags + " --set plan.method=spiral", f.dir), "plan.method", f.out);
  expect_bad_input(run(f.flags + " --set 'plan.approaches[0].region=[[0, 0], [1, 1]]'", f.dir),
                   "plan.approaches[0].region", f.out);
  expect_bad_input(run(f.flags + " --set 'plan.approaches[0].edge_margin=1.5 m'", f.dir),
                   "plan.approaches[0].edge_margin", f.out);
  // Coverage is measured on the mesh: a gantry raster has none to reach.
  expect_bad_input(run(f.flags + " --mode gantry --set 'plan.coverage.min_coverage=99 %'", f.dir),
                   "plan.coverage.min_coverage", f.out);
}

// A plate whose file holds a degenerate face and a duplicate (removed on
// reading, so the mesh's face numbers are not the file's): faces named by
// the file's numbers, in a list or a file, and a region mesh in mm, each
// keep the plan on the faces they name.
struct FaceFixture {
  Fixture f;
  nde5d::Mesh file_mesh;  ///< as written, degenerate and duplicate face included
  std::vector<int> left;  ///< file faces with their centroid at x < 0
};

FaceFixture make_face_fixture(const std::string& name) {
  FaceFixture ff{make_fixture(name), nde5d::fixtures::plane(2.0, 2.0, 8, 8), {}};
  nde5d::Mesh& m = ff.file_mesh;
  m.triangles.insert(m.triangles.begin(), Eigen::Vector3i(0, 0, 1));  // degenerate
  for (size_t i = 1; i < m.triangles.size(); ++i) {  // duplicate a face at x < 0, at index 5
    const Eigen::Vector3i t = m.triangles[i];
    if ((m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]).x() < 0.0) {
      m.triangles.insert(m.triangles.begin() + 5, Eigen::Vector3i(t[1], t[2], t[0]));
      break;
    }
  }
  m.vertex_normals.clear();
  nde5d::io::write_mesh_ply(m, ff.f.mesh);
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const Eigen::Vector3i t = m.triangles[i];
    const double x = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]).x() / 3.0;
    if (x < 0.0 && i != 0) ff.left.push_back(static_cast<int>(i));
  }
  return ff;
}

void expect_on_the_left(const Result& r, const Fixture& f, size_t region_faces) {
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(read(f.out / "report.json"));
  EXPECT_EQ(report["approaches"][0]["region_faces"].get<size_t>(), region_faces);
  EXPECT_GT(report["approaches"][0]["outside_region"].get<long>(), 0);
  const nde5d::Toolpath path =
      nde5d::io::toolpath_from_csv(read(f.out / "toolpath.csv"), "toolpath.csv");
  ASSERT_FALSE(path.waypoints.empty());
  for (const nde5d::Waypoint& w : path.waypoints)
    EXPECT_LE(w.T_world_tool.translation().x(), 1e-9) << w.T_world_tool.translation().transpose();
  EXPECT_EQ(report["coverage"]["region_faces"].get<size_t>(), region_faces);
}

TEST(Cli, AFaceSetByTheFilesNumbersKeepsThePlanOnIt) {
  const FaceFixture ff = make_face_fixture("faces");
  // 64 of the plate's 128 triangles lie at x < 0; the duplicate is one of them.
  ASSERT_EQ(ff.left.size(), 65u);
  std::string list;
  for (const int i : ff.left) list += (list.empty() ? "" : ", ") + std::to_string(i);
  expect_on_the_left(run(ff.f.flags + " --set 'plan.approaches[0].faces=[" + list + "]'", ff.f.dir),
                     ff.f, 64);
  // The same faces in a file: ranges, commas, comments.
  std::string text = "# faces at x < 0\n";
  for (size_t i = 0; i < ff.left.size(); ++i) {
    const bool starts = i == 0 || ff.left[i] != ff.left[i - 1] + 1;
    const bool ends = i + 1 == ff.left.size() || ff.left[i + 1] != ff.left[i] + 1;
    if (starts) text += std::to_string(ff.left[i]);
    if (ends) text += (starts ? "" : "-" + std::to_string(ff.left[i])) + ",\n";
  }
  write(ff.f.dir / "left.txt", text);
  fs::remove_all(ff.f.out);
  expect_on_the_left(
      run(ff.f.flags + " --set plan.approaches[0].faces=" + (ff.f.dir / "left.txt").string(),
          ff.f.dir),
      ff.f, 64);
}

TEST(Cli, ARegionMeshKeepsThePlanOnThePartsFacesUnderIt) {
  const FaceFixture ff = make_face_fixture("region_mesh");
  // The left half cut from the plate, in mm and 0.4 mm above it.
  nde5d::Mesh patch;
  patch.vertices = ff.file_mesh.vertices;
  for (Eigen::Vector3d& v : patch.vertices) v = 1000.0 * (v + Eigen::Vector3d(0, 0, 0.0004));
  for (const int i : ff.left) patch.triangles.push_back(ff.file_mesh.triangles[i]);
  nde5d::io::write_mesh_ply(patch, ff.f.dir / "left.stl.ply");
  expect_on_the_left(run(ff.f.flags + " --set 'plan.approaches[0].region_mesh={path: " +
                             (ff.f.dir / "left.stl.ply").string() + ", units: mm}'",
                         ff.f.dir),
                     ff.f, 64);
}

TEST(CliBadInput, FaceRegions) {
  const FaceFixture ff = make_face_fixture("faces_bad");
  const Fixture& f = ff.f;
  const std::string faces = " --set plan.approaches[0].faces=";
  // {file, its text, the error}
  const std::array<std::array<const char*, 3>, 4> files = {{
      {"bad.txt", "1-4\n# fine so far\n7, 12x\n", "bad.txt: line 3: '12x' is not a face number"},
      {"past.txt", "3 500\n",
       "past.txt: line 1: face 500 is past the mesh file's last triangle (129)"},
      {"back.txt", "9-3\n", "back.txt: line 1: the range '9-3' runs backwards"},
      {"none.txt", "# nothing\n", "none.txt: lists no face"},
  }};
  for (const auto& [name, text, error] : files) {
    write(f.dir / name, text);
    expect_bad_input(run(f.flags + faces + (f.dir / name).string(), f.dir), error, f.out);
  }
  expect_bad_input(run(f.flags + faces + (f.dir / "missing.txt").string(), f.dir), "missing.txt",
                   f.out);
  expect_bad_input(run(f.flags + " --set 'plan.approaches[0].faces=[1, -1]'", f.dir),
                   "plan.approaches[0].faces[1]", f.out);
  expect_bad_input(run(f.flags + " --set 'plan.approaches[0].faces=[0]'", f.dir),
                   "plan.approaches[0].faces: every face listed was degenerate", f.out);
  expect_bad_input(run(f.flags + " --set 'plan.approaches[0].faces=[2, 130]'", f.dir),
                   "plan.approaches[0].faces[1]: face 130 is past", f.out);
  // A region mesh far from the part, or not there, or with faces.
  nde5d::Mesh away = nde5d::fixtures::plane(0.5, 0.5, 1, 1);
  for (Eigen::Vector3d& v : away.vertices) v.z() += 0.01;
  nde5d::io::write_mesh_ply(away, f.dir / "away.ply");
  const std::string region = " --set 'plan.approaches[0].region_mesh={path: ";
  expect_bad_input(
      run(f.flags + region + (f.dir / "away.ply").string() + "}'", f.dir),
      "plan.approaches[0].region_mesh: no face of the part has its centroid within 1 mm", f.out);
  expect_bad_input(run(f.flags + region + (f.dir / "gone.ply").string() + "}'", f.dir),
                   "gone.ply: no such file", f.out);
  expect_bad_input(
      run(f.flags + region + (f.dir / "away.ply").string() + ", tolerance: 0}'", f.dir),
      "plan.approaches[0].region_mesh.tolerance", f.out);
  expect_bad_input(
      run(f.flags + region + (f.dir / "away.ply").string() + ", units: furlong}'", f.dir),
      "plan.approaches[0].region_mesh.units", f.out);
  expect_bad_input(run(f.flags + region + (f.dir / "away.ply").string() +
                           "}' --set 'plan.approaches[0].faces=[1]'",
                       f.dir),
                   "give at most one of faces and region_mesh", f.out);
  expect_bad_input(run(f.flags + " --mode gantry --set 'plan.approaches[0].faces=[1]'", f.dir),
                   "plan.approaches[0].faces: a gantry approach has no mesh", f.out);
}

// Output folders: a later command replaces exactly the last one's files,
// and refuses a folder that is not nde5d's.
TEST(CliOutputs, ALaterCommandLeavesNoStaleFileAndKeepsTheUsers) {
  const Fixture f = make_fixture("stale");
  ASSERT_EQ(run(f.flags, f.dir).exit_code, 0);
  ASSERT_TRUE(fs::exists(f.out / "certificate.json"));
  write(f.out / "notes.txt", "probe 5 MHz");
  // `order` writes a path, no certificate: the plan's certificate of the old
  // path must not stay beside the new one.
  const Result r = run(
      "order --toolpath " + (f.out / "toolpath.csv").string() + " --out " + f.out.string(), f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(f.out / "certificate.json"));
  EXPECT_FALSE(fs::exists(f.out / "coverage.ply"));
  EXPECT_EQ(read(f.out / "notes.txt"), "probe 5 MHz");
  const auto report = nlohmann::json::parse(read(f.out / "report.json"));
  EXPECT_EQ(report["manifest"], nlohmann::json({"report.json", "toolpath.csv", "toolpath.npy"}));
}

TEST(CliBadInput, AnOutputFolderThatIsNotNde5ds) {
  const Fixture f = make_fixture("foreign");
  fs::create_directories(f.out);
  write(f.out / "thesis.tex", "chapter 4");
  const Result r = run(f.flags, f.dir);
  nde5d::fixtures::record_bad_input(r);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(f.out.string() + ": is not empty and holds no nde5d outputs"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(f.out / "toolpath.csv"));
  ASSERT_EQ(run(f.flags + " --force", f.dir).exit_code, 0);
  EXPECT_TRUE(fs::exists(f.out / "toolpath.csv"));
  EXPECT_EQ(read(f.out / "thesis.tex"), "chapter 4");
}

// Two plans of different grids and files (a raycast plan writes
// coverage.ply, a gantry raster none) into one folder, each killed (SIGKILL)
// at a random moment of its run, 100 times: the folder always holds one of
// the two whole (every file its manifest lists, no other file of nde5d's,
// the toolpath its report counts), never a mix, and the user's file survives.
TEST(CliOutputs, AKilledRunLeavesThePreviousOutputsOrTheNewOnes) {
  const Fixture f = make_fixture("kill");
  const std::array<std::string, 2> flags = {
      f.flags, f.flags + " --mode gantry --set 'plan.approaches[0].resolution=[7, 9]'"};
  ASSERT_EQ(run(flags[0], f.dir).exit_code, 0);
  write(f.out / "notes.txt", "probe 5 MHz");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run(flags[1], f.dir).exit_code, 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> when(0.0, 1.3 * seconds);
  std::set<size_t> seen;
  int finished = 0;
  for (int i = 0; i < 100; ++i) {
    const std::string cmd =
        "exec " + std::string(NDE5D_CLI) + " " + flags[i % 2] + " >/dev/null 2>&1";
    const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
    std::this_thread::sleep_for(std::chrono::duration<double>(when(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    finished += WIFEXITED(status) ? 1 : 0;

    SCOPED_TRACE(i);
    const auto report = nlohmann::json::parse(read(f.out / "report.json"));
    std::set<std::string> files = {"notes.txt"};
    for (const auto& name : report["manifest"]) files.insert(name.get<std::string>());
    std::set<std::string> present;
    for (const auto& e : fs::directory_iterator(f.out))
      present.insert(e.path().filename().string());
    ASSERT_EQ(present, files);
    const size_t waypoints = report["waypoints"].get<size_t>();
    ASSERT_TRUE(waypoints == 330 || waypoints == 63) << waypoints;
    ASSERT_EQ(fs::exists(f.out / "coverage.ply"), waypoints == 330);
    const std::string csv = read(f.out / "toolpath.csv");
    ASSERT_EQ(static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')), waypoints + 1);
    ASSERT_EQ(nde5d::io::read_toolpath(f.out / "toolpath.npy").waypoints.size(), waypoints);
    ASSERT_EQ(read(f.out / "notes.txt"), "probe 5 MHz");
    seen.insert(waypoints);
  }
  // The kills fell both before and after commits.
  EXPECT_EQ(seen.size(), 2u);
  EXPECT_GT(finished, 0);
  EXPECT_LT(finished, 100);
  // A run after them clears every killed run's staging folder.
  ASSERT_EQ(run(flags[0], f.dir).exit_code, 0);
  for (const auto& e : fs::directory_iterator(f.dir))
    EXPECT_EQ(e.path().filename().string().find("out."), std::string::npos) << e.path();
}

// A job estimated above --max-memory is refused before any work; so is a
// budget that is not one.
TEST(CliBadInput, AJobOverTheMemoryBudget) {
  const Fixture f = make_fixture("memory");
  expect_bad_input(run(f.flags + " --max-memory 1kB", f.dir), "more than --max-memory 1 kB allows",
                   f.out);
  expect_bad_input(run(f.flags + " --max-memory '8 parsecs'", f.dir), "--max-memory: unknown unit",
                   f.out);
  // A mesh whose header claims 10^9 triangles: refused on its size, not read.
  write(f.mesh,
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1000000000\n"
        "property list uchar int vertex_indices\nend_header\n");
  expect_bad_input(run(f.flags + " --max-memory 16GB", f.dir), "1e+09 triangles of panel.ply",
                   f.out);
  EXPECT_EQ(run(f.flags + " --max-memory 1TB", f.dir).exit_code, 2);  // then read, and refused
}

TEST(CliBadInput, NegativeStandoff) {
  const Fixture f = make_fixture("standoff");
  expect_bad_input(run(f.flags + " --standoff -0.001", f.dir), "plan.standoff", f.out);
}

TEST(CliBadInput, ZeroResolution) {
  const Fixture f = make_fixture("zerores");
  expect_bad_input(run(f.flags + " --resolution 0,30", f.dir), "plan.approaches[0].resolution",
                   f.out);
}

TEST(CliBadInput, BillionRaysRefusedBeforeWork) {
  const Fixture f = make_fixture("billion");
  expect_bad_input(run(f.flags + " --resolution 1000000000,1", f.dir), "at most", f.out);
}

TEST(CliBadInput, MalformedNumberAndUnit) {
  const Fixture f = make_fixture("number");
  expect_bad_input(run(f.flags + " --standoff 5furlongs", f.dir), "plan.standoff", f.out);
  expect_bad_input(run(f.flags + " --units parsec", f.dir), "mesh.units", f.out);
  expect_bad_input(run(f.flags + " --size 2", f.dir), "plan.approaches[0].size", f.out);
}

TEST(CliBadInput, UnknownChoice) {
  const Fixture f = make_fixture("choice");
  expect_bad_input(run(f.flags + " --orientation sideways", f.dir), "plan.orientation", f.out);
  expect_bad_input(run(f.flags + " --order spiral", f.dir), "plan.order", f.out);
}

TEST(CliBadInput, UnknownJobKeyNamesFileAndField) {
  const Fixture f = make_fixture("unknownkey");
  const fs::path job = f.dir / "job.yaml";
  write(job, "mesh: {path: panel.ply}\nplan:\n  standof: 0.005\n  approaches: []\n");
  const Result r = run("plan --job " + job.string() + " --out " + f.out.string(), f.dir);
  expect_bad_input(r, "plan.standof", f.out);
  EXPECT_NE(r.err.find(job.string()), std::string::npos) << r.err;
}

TEST(CliBadInput, MalformedYamlNamesTheLine) {
  const Fixture f = make_fixture("yaml");
  const fs::path job = f.dir / "job.yaml";
  write(job, "mesh: {path: panel.ply}\nplan:\n  approaches: [\n    {origin: [0, 0\n");
  expect_bad_input(run("plan --job " + job.string() + " --out " + f.out.string(), f.dir), "line ",
                   f.out);
}

TEST(CliBadInput, MissingJobFileAndMissingOut) {
  const Fixture f = make_fixture("missing");
  expect_bad_input(
      run("plan --job " + (f.dir / "nope.yaml").string() + " --out " + f.out.string(), f.dir),
      "nope.yaml", f.out);
  expect_bad_input(run("plan --mesh " + f.mesh.string(), f.dir), "--out", f.out);
}

TEST(CliBadInput, RaycastWithoutMesh) {
  const Fixture f = make_fixture("nomeshflag");
  const std::string flags =
      f.flags.substr(0, f.flags.find(" --mesh")) + f.flags.substr(f.flags.find(" --out"));
  expect_bad_input(run(flags, f.dir), "needs a mesh", f.out);
}

// examples/fleet: the task a Slurm array or a Kubernetes Indexed Job runs
// takes the N-th job of its list and writes that job's folder only.
TEST(Examples, AFleetTaskRunsItsOwnJobIntoItsOwnFolder) {
  const fs::path dir = scratch("fleet");
  const fs::path panel = fs::path(NDE5D_SOURCE_DIR) / "examples" / "panel";
  for (const char* part : {"a", "b"}) {
    fs::create_directories(dir / part);
    fs::copy_file(panel / "job.yaml", dir / part / "job.yaml");
    fs::copy_file(panel / "panel.ply", dir / part / "panel.ply");
  }
  write(dir / "jobs.txt", "# two parts\na/job.yaml\n\n" + (dir / "b" / "job.yaml").string() + "\n");
  const fs::path fleet = fs::path(NDE5D_SOURCE_DIR) / "examples" / "fleet";
  const auto task = [&](const std::string& env, const fs::path& script) {
    const std::string command = env + " NDE5D=" + std::string(NDE5D_CLI) + " " + script.string() +
                                " " + (dir / "jobs.txt").string() + " > " +
                                (dir / "task.log").string() + " 2>&1";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  ASSERT_EQ(task("NDE5D_TASK=1", fleet / "run-one-job"), 0) << read(dir / "task.log");
  EXPECT_TRUE(fs::exists(dir / "b" / "out" / "report.json"));
  EXPECT_FALSE(fs::exists(dir / "a" / "out"));
  // The Slurm script is the same task (its #SBATCH lines are comments here).
  ASSERT_EQ(task("SLURM_ARRAY_TASK_ID=0", fleet / "nde5d.sbatch"), 0) << read(dir / "task.log");
  EXPECT_EQ(read(dir / "a" / "out" / "toolpath.npy"), read(dir / "b" / "out" / "toolpath.npy"));
  EXPECT_EQ(task("NDE5D_TASK=2", fleet / "run-one-job"), 2);
  EXPECT_NE(read(dir / "task.log").find("task 2, but"), std::string::npos)
      << read(dir / "task.log");
  EXPECT_EQ(task("", fleet / "run-one-job"), 2);
}

TEST(Examples, EveryShippedJobRuns) {
  const fs::path dir = scratch("examples");
  int jobs = 0;
  for (const auto& e : fs::directory_iterator(fs::path(NDE5D_SOURCE_DIR) / "examples")) {
    if (!fs::exists(e.path() / "job.yaml")) continue;
    ++jobs;
    const fs::path out = dir / e.path().filename();
    const Result r = run(
        "run " + (e.path() / "job.yaml").string() + " --report none --out " + out.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << e.path() << ": " << r.err;
    const auto report = nlohmann::json::parse(read(out / "report.json"));
    EXPECT_GT(report["waypoints"].get<int>(), 0) << e.path();
    // A job that links its path must certify it clean, and a robot reach it all.
    if (report.contains("link")) {
      EXPECT_EQ(report["certificate"]["violation_count"], 0) << e.path();
    }
    if (report.contains("robot")) {
      EXPECT_EQ(report["robot"]["unreachable_count"], 0) << e.path();
    }
  }
  EXPECT_GE(jobs, 1);
}

}  // namespace

namespace {

TEST(CliOrder, ReordersAPlannedToolpathAndReportsCandidates) {
  const Fixture f = make_fixture("order");
  ASSERT_EQ(run(f.flags, f.dir).exit_code, 0);
  const fs::path out = f.dir / "ordered";
  const Result r = run(
      "order --toolpath " + (f.out / "toolpath.csv").string() + " --time 0.2 --out " + out.string(),
      f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report["waypoints"], 330);
  ASSERT_GE(report["order"]["candidates"].size(), 2u);
  EXPECT_EQ(report["order"]["candidates"][0]["method"], "zigzag");
  // The flat panel's zig-zag is optimal among row paths; nothing may beat it by cheating.
  EXPECT_LE(report["order"]["cost"].get<double>(), 24.0 + 1e-9);
  EXPECT_GE(report["order"]["cost"].get<double>(), 22.0);
}

TEST(CliOrderBadInput, MalformedToolpathAndOptions) {
  const Fixture f = make_fixture("orderbad");
  const fs::path csv = f.dir / "bad.csv";
  write(csv, "index,kind\n0,surface\n");
  expect_bad_input(run("order --toolpath " + csv.string() + " --out " + f.out.string(), f.dir),
                   "bad.csv", f.out);
  ASSERT_EQ(run(f.flags, f.dir).exit_code, 0);
  const std::string good = (f.out / "toolpath.csv").string();
  const fs::path out = f.dir / "o";
  expect_bad_input(
      run("order --toolpath " + good + " --method christofides --out " + out.string(), f.dir),
      "order.method", out);
  expect_bad_input(run("order --toolpath " + good + " --method exact --out " + out.string(), f.dir),
                   "exact", out);
  expect_bad_input(run("order --toolpath " + good + " --time -1 --out " + out.string(), f.dir),
                   "order.time_limit", out);
  expect_bad_input(run("order --toolpath " + good + " --weight time --out " + out.string(), f.dir),
                   "order.weight", out);
  expect_bad_input(run("order --out " + out.string(), f.dir), "order.toolpath", out);
}

}  // namespace

namespace {

// A box-shaped part on a table, seen by a virtual D435 from three poses;
// written out as a capture folder the way a real cell would.
nde5d::Mesh part_on_table(bool with_part) {
  nde5d::Mesh scene = nde5d::fixtures::plane(1.2, 1.2, 6, 6);
  if (!with_part) return scene;
  const nde5d::Mesh box = nde5d::fixtures::box({-0.15, -0.1, 0.0}, {0.15, 0.1, 0.05});
  const int offset = static_cast<int>(scene.vertices.size());
  scene.vertices.insert(scene.vertices.end(), box.vertices.begin(), box.vertices.end());
  for (const auto& t : box.triangles)
    scene.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  nde5d::compute_vertex_normals(scene);
  return scene;
}

void write_capture(const fs::path& dir, const nde5d::Mesh& scene) {
  fs::create_directories(dir);
  const nde5d::raycast::Scene rays(scene);
  const nde5d::depth::CameraModel camera = nde5d::depth::d435_848x480();
  std::string yaml =
      "intrinsics: {width: 848, height: 480, fx: 424.2, fy: 424.2, cx: 423.4, cy: 240}\n"
      "depth_scale: 1000\nframes:\n";
  const auto views = nde5d::depth::ellipsoid_views({0, 0, 0.02}, {0.45, 0.45, 0.6}, 3, 1.0);
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string name = "depth_" + std::to_string(i) + ".png";
    nde5d::io::write_depth_png(
        nde5d::depth::render_depth(rays, scene, camera, views[i], static_cast<unsigned>(i + 11)),
        dir / name);
    const Eigen::Quaterniond q(views[i].linear());
    const Eigen::Vector3d t = views[i].translation();
    yaml += "  - depth: " + name + "\n    T_world_camera: {xyz: [" + std::to_string(t.x()) + ", " +
            std::to_string(t.y()) + ", " + std::to_string(t.z()) + "], quat_wxyz: [" +
            std::to_string(q.w()) + ", " + std::to_string(q.x()) + ", " + std::to_string(q.y()) +
            ", " + std::to_string(q.z()) + "]}\n";
  }
  write(dir / "capture.yaml", yaml);
}

TEST(CliReconstruct, PartOnATableBecomesAMeshThatPlans) {
  const fs::path dir = scratch("reconstruct");
  write_capture(dir / "capture", part_on_table(true));
  write_capture(dir / "empty", part_on_table(false));
  nde5d::io::write_mesh_ply(nde5d::fixtures::box({-0.15, -0.1, 0.0}, {0.15, 0.1, 0.05}),
                            dir / "truth.ply");
  write(dir / "job.yaml", R"(reconstruct:
  capture: capture
  reference: truth.ply
  filters: {threshold: [0.2, 2.0], spatial: {alpha: 0.5, delta: 20, iterations: 2}}
  clean:
    empty_scene: empty
    empty_scene_epsilon: 8 mm
    clusters: {eps: 1 cm, min_points: 20, keep: 1}
    outliers: {neighbours: 20, std_ratio: 2.0}
  surface: {voxel: 4 mm, normal_radius: 15 mm, poisson_depth: 8, max_distance: 8 mm}
)");
  const fs::path out = dir / "out";
  const Result r =
      run("reconstruct --job " + (dir / "job.yaml").string() + " --out " + out.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report["views_used"], 3);
  EXPECT_GT(report["mesh"]["triangles"].get<int>(), 500);
  // Table and vice-like background gone: the mesh is the part, within a few mm.
  EXPECT_LT(report["accuracy"]["accuracy"]["p95_m"].get<double>(), 0.005);
  EXPECT_LT(report["accuracy"]["accuracy"]["mean_m"].get<double>(), 0.002);
  EXPECT_TRUE(fs::exists(out / "cloud.ply"));
  // The reconstruction is a mesh the planner takes as it is.
  const Result p = run("plan --mesh " + (out / "mesh.ply").string() +
                           " --origin 0,0,0.5 --look-at 0,0,0 --size 0.25,0.15 --step 0.01,0.01 "
                           "--standoff 0.003 --out " +
                           (dir / "plan").string(),
                       dir);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto plan = nlohmann::json::parse(read(dir / "plan" / "report.json"));
  EXPECT_GT(plan["hits"].get<int>(), 0.95 * plan["rays"].get<int>());
  // Its view draws the reconstructed part and the three posed cameras.
  ASSERT_EQ(run("view " + out.string(), dir).exit_code, 0);
  const std::string page = read(out / "scene.html");
  const std::string open = "<script id=\"nde5d-data\" type=\"application/json\">";
  const size_t a = page.find(open) + open.size();
  const auto data = nlohmann::json::parse(page.substr(a, page.find("</script>", a) - a));
  EXPECT_EQ(data["cameras"]["count"], 3);
  EXPECT_EQ(data["part"]["count"], report["mesh"]["triangles"]);
}

TEST(CliRun, ReconstructsThenPlansOnTheReconstructionIntoOneFolder) {
  const fs::path dir = scratch("runchain");
  write_capture(dir / "capture", part_on_table(true));
  write(dir / "job.yaml", R"(reconstruct:
  capture: capture
  filters: {threshold: [0.2, 2.0]}
  clean: {crop: {min: [-0.2, -0.15, 0.01], max: [0.2, 0.15, 0.2]}}
  surface: {voxel: 5 mm, normal_radius: 15 mm, poisson_depth: 7, max_distance: 8 mm}
plan:
  approaches:
    - {origin: [0, 0, 0.5], look_at: [0, 0, 0], size: [0.2, 0.1], step: [20 mm, 10 mm]}
  standoff: 5 mm
)");
  const fs::path out = dir / "out";
  const Result r =
      run("run " + (dir / "job.yaml").string() + " --report none --out " + out.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"mesh.ply", "cloud.ply", "toolpath.csv", "toolpath.npy", "report.json"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report["reconstruct"]["views_used"], 3);
  EXPECT_EQ(report["hits"], report["rays"]);  // every ray lands on the reconstructed box top
  EXPECT_GT(report["waypoints"].get<int>(), 40);
  for (const char* stage : {"load_and_filter", "surface", "raycast", "write"})
    EXPECT_TRUE(report["timings"].contains(stage)) << stage;
  // The box top is 50 mm up: the plan sits at the 5 mm standoff above it.
  const nde5d::Toolpath path = nde5d::io::toolpath_from_csv(read(out / "toolpath.csv"), "csv");
  ASSERT_EQ(path.waypoints.size(), report["waypoints"].get<size_t>());
  for (const nde5d::Waypoint& w : path.waypoints) ASSERT_NEAR(w.position().z(), 0.055, 0.003);
  EXPECT_FALSE(report["stages"]["reconstruct"]["reused"].get<bool>());
  // Run again: the capture and its options are unchanged, so the
  // reconstruction and the plan on it are reused (mesh.ply and toolpath.csv as written).
  ASSERT_EQ(run("run " + (dir / "job.yaml").string() + " --report none --out " + out.string(), dir)
                .exit_code,
            0);
  const auto again = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_TRUE(again["stages"]["reconstruct"]["reused"].get<bool>());
  EXPECT_FALSE(again["timings"].contains("surface"));  // not recomputed
  EXPECT_EQ(again["reconstruct"], report["reconstruct"]);
  EXPECT_EQ(again["hits"], again["rays"]);
  EXPECT_EQ(again["waypoints"], report["waypoints"]);
  // A frame changed: reconstructed again.
  fs::path frame;
  for (const auto& e : fs::recursive_directory_iterator(dir / "capture"))
    if (e.path().extension() == ".png" && frame.empty()) frame = e.path();
  ASSERT_FALSE(frame.empty());
  std::ofstream(frame, std::ios::app | std::ios::binary) << '\0';  // trailing bytes change its hash
  ASSERT_EQ(run("run " + (dir / "job.yaml").string() + " --report none --out " + out.string(), dir)
                .exit_code,
            0);
  EXPECT_FALSE(nlohmann::json::parse(read(out / "report.json"))["stages"]["reconstruct"]["reused"]
                   .get<bool>());
}

// A folder run into again keeps files of stages the last run left out: the
// view draws what this run's report says ran, not every file it finds.
TEST(CliView, LeftoverFilesOfAnEarlierRunAreNotDrawn) {
  const Fixture f = make_fixture("view_leftovers");
  ASSERT_EQ(run(f.flags, f.dir).exit_code, 0);
  write(f.out / "joints.csv", "index,kind,segment,row,reachable\n0,surface,0,0,1\n");  // 1 row
  write(f.out / "nde_points.ply", "ply\nformat ascii 1.0\nend_header\n");
  const Result r = run("view " + f.out.string(), f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = read(f.out / "scene.html");
  const std::string open = "<script id=\"nde5d-data\" type=\"application/json\">";
  const size_t a = page.find(open) + open.size();
  const auto data = nlohmann::json::parse(page.substr(a, page.find("</script>", a) - a));
  EXPECT_TRUE(data.contains("toolpath"));
  EXPECT_FALSE(data["toolpath"].contains("reachable"));
  EXPECT_FALSE(data.contains("nde_points"));
}

TEST(CliRunBadInput, NothingToRunOrNothingToPlanOn) {
  const fs::path dir = scratch("runbad");
  const fs::path out = dir / "out";
  write(dir / "empty.yaml", "mesh: {path: x.ply}\n");
  expect_bad_input(run("run " + (dir / "empty.yaml").string() + " --out " + out.string(), dir),
                   "nothing to run", out);
  write(dir / "nomesh.yaml",
        "plan:\n  approaches:\n    - {origin: [0, 0, 1], look_at: [0, 0, 0], size: [1, 1], "
        "resolution: [3, 3]}\n");
  expect_bad_input(run("run " + (dir / "nomesh.yaml").string() + " --out " + out.string(), dir),
                   "a raycast approach needs a mesh", out);
}

TEST(CliReconstructBadInput, MissingFieldsAndFiles) {
  const fs::path dir = scratch("reconstructbad");
  const fs::path out = dir / "out";
  expect_bad_input(run("reconstruct --out " + out.string(), dir), "reconstruct.capture", out);
  fs::create_directories(dir / "cap");
  write(dir / "cap" / "capture.yaml",
        "intrinsics: {width: 848, height: 480, fx: 424.2, cx: 423.4, cy: 240}\nframes:\n  - depth: "
        "d.png\n");
  expect_bad_input(
      run("reconstruct --capture " + (dir / "cap").string() + " --out " + out.string(), dir), "fy",
      out);
  write(dir / "cap" / "capture.yaml",
        "intrinsics: {width: 848, height: 480, fx: 424.2, fy: 424.2, cx: 423.4, cy: 240}\n"
        "frames:\n  - depth: missing.png\n");
  expect_bad_input(
      run("reconstruct --capture " + (dir / "cap").string() + " --out " + out.string(), dir),
      "missing.png", out);
  write(dir / "cap" / "d.png", "not a png at all");
  write(dir / "cap" / "capture.yaml",
        "intrinsics: {width: 848, height: 480, fx: 424.2, fy: 424.2, cx: 423.4, cy: 240}\n"
        "frames:\n  - depth: d.png\n");
  expect_bad_input(
      run("reconstruct --capture " + (dir / "cap").string() + " --out " + out.string(), dir),
      "d.png", out);
  expect_bad_input(run("reconstruct --capture " + (dir / "cap").string() +
                           " --poisson-depth 40 --out " + out.string(),
                       dir),
                   "poisson_depth", out);
  // A workspace box that holds none of the part: an empty cloud, said clearly.
  write_capture(dir / "real", part_on_table(true));
  expect_bad_input(
      run("reconstruct --capture " + (dir / "real").string() +
              " --set 'reconstruct.clean.crop={min: [5, 5, 5], max: [6, 6, 6]}' --out " +
              out.string(),
          dir),
      "no points left", out);
  // Colour frames that cannot be read, or are not registered to the depth.
  const std::string yaml = read(dir / "real" / "capture.yaml");
  const std::string with_color = yaml.substr(0, yaml.find("depth_0.png") + 11) +
                                 "\n    color: color.png" +
                                 yaml.substr(yaml.find("depth_0.png") + 11);
  write(dir / "real" / "capture.yaml", with_color);
  write(dir / "real" / "color.png", "garbage");
  expect_bad_input(
      run("reconstruct --capture " + (dir / "real").string() + " --out " + out.string(), dir),
      "color.png: not a PNG or JPEG", out);
  nde5d::io::write_color_png({100, 100, std::vector<std::uint8_t>(30000, 50)},
                             dir / "real" / "color.png");
  expect_bad_input(
      run("reconstruct --capture " + (dir / "real").string() + " --out " + out.string(), dir),
      "not registered", out);
}

}  // namespace

namespace {

// report.json's `options`, saved as a job file, reproduces the run: the
// command rerun from it (with only --out changed) writes the same bytes.
void expect_reruns_identically(const std::string& command, const std::string& first_args,
                               const fs::path& dir, const fs::path& out,
                               const std::vector<std::string>& files, int exit_code = 0) {
  const Result first = run(command + " " + first_args + " --out " + out.string(), dir);
  ASSERT_EQ(first.exit_code, exit_code) << first.err;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  ASSERT_TRUE(report.contains("options"));
  const fs::path job = dir / (command + "_rerun.yaml");
  write(job, report["options"].dump(2));  // JSON is YAML
  const fs::path again = dir / (command + "_rerun");
  // (`run` without its report page: the pictures take seconds, and
  // tests/viz checks them)
  const std::string rerun_args =
      command == "run" ? job.string() + " --report none" : "--job " + job.string();
  const Result second = run(command + " " + rerun_args + " --out " + again.string(), dir);
  ASSERT_EQ(second.exit_code, exit_code) << second.err;
  for (const std::string& file : files)
    EXPECT_EQ(read(out / file), read(again / file)) << command << ": " << file << " differs";
  auto options_again = nlohmann::json::parse(read(again / "report.json"))["options"];
  EXPECT_EQ(report["options"], options_again) << command << ": the options echo changed";
}

TEST(CliRerun, PlanFromItsReportsOptions) {
  const Fixture f = make_fixture("rerun_plan");
  // make_fixture's flags end in the approach; drop its --out for the helper's.
  const std::string flags = "--mesh " + f.mesh.string() +
                            " --origin 0,0,1 --look-at 0,0,0 --up 0,1,0 --size 2,2 "
                            "--resolution 11,30 --standoff '5 mm' --crease-angle '40 deg'";
  expect_reruns_identically("plan", flags, f.dir, f.out,
                            {"toolpath.csv", "toolpath.npy", "certificate.json"});
}

TEST(CliRerun, OrderFromItsReportsOptions) {
  const Fixture f = make_fixture("rerun_order");
  ASSERT_EQ(run(f.flags, f.dir).exit_code, 0);
  // A kick budget, not a time budget, so that both runs search the same.
  expect_reruns_identically(
      "order",
      "--toolpath " + (f.out / "toolpath.csv").string() + " --max-kicks 40 --time 60 --seed 7",
      f.dir, f.dir / "ordered", {"toolpath.csv", "toolpath.npy"});
}

TEST(CliRerun, ReconstructFromItsReportsOptions) {
  const fs::path dir = scratch("rerun_reconstruct");
  write_capture(dir / "capture", part_on_table(true));
  write(dir / "job.yaml", R"(reconstruct:
  capture: capture
  filters: {threshold: [0.2, 2.0], spatial: {alpha: 0.5}}
  clean: {crop: {min: [-0.2, -0.15, 0.01], max: [0.2, 0.15, 0.2]}, outliers: {neighbours: 10}}
  surface: {voxel: 5 mm, normal_radius: 15 mm, poisson_depth: 7, max_distance: 8 mm}
)");
  // Poisson runs on one thread: Open3D 0.16.1's threaded solver sums in another
  // order from run to run, and the trim then keeps a triangle more or less.
  expect_reruns_identically("reconstruct", "--job " + (dir / "job.yaml").string(), dir, dir / "out",
                            {"cloud.ply", "mesh.ply"});
}

const fs::path kCellJob = fs::path(NDE5D_SOURCE_DIR) / "examples" / "cell" / "job.yaml";

TEST(CliRerun, RunOfTheCellExampleFromItsReportsOptions) {
  const fs::path dir = scratch("rerun_run");
  expect_reruns_identically("run", kCellJob.string(), dir, dir / "out",
                            {"toolpath.csv", "toolpath.npy", "certificate.json", "joints.csv"});
}

// check, solve and post read the cell job's sections and a toolpath it planned.
TEST(CliRerun, CheckSolveAndPostFromTheirReportsOptions) {
  const fs::path dir = scratch("rerun_cell");
  const Result planned =
      run("run " + kCellJob.string() + " --report none --out " + (dir / "cell").string(), dir);
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  const std::string inputs =
      "--job " + kCellJob.string() + " --toolpath " + (dir / "cell" / "toolpath.csv").string();
  expect_reruns_identically("check", inputs + " --clearance '4 mm'", dir, dir / "check",
                            {"certificate.json"});
  expect_reruns_identically("solve", inputs + " --wrist-margin '12 deg'", dir, dir / "solve",
                            {"joints.csv", "solve.json"});
  expect_reruns_identically("post", inputs + " --format kuka-krl --speed '40 mm/s'", dir,
                            dir / "post", {"PANEL_UT.src", "PANEL_UT.dat"});
}

}  // namespace

namespace {

// A plane, a raster over part of it, and a simulated scan with a clock
// offset: the files a user has after a scan.
struct ScanFiles {
  fs::path dir, job;
};

ScanFiles simulated_scan(const std::string& name) {
  ScanFiles s;
  s.dir = scratch(name);
  nde5d::io::write_mesh_ply(nde5d::fixtures::plane(0.2, 0.2, 20, 20), s.dir / "plate.ply");
  s.job = s.dir / "job.yaml";
  write(s.job,
        "mesh: {path: plate.ply}\n"
        "plan:\n"
        "  approaches: [{origin: [0, 0, 0.3], look_at: [0, 0, 0], up: [0, 1, 0],\n"
        "                size: [0.04, 0.04], step: [2 mm, 1 mm]}]\n"
        "  standoff: 5 mm\n"
        "toolpath: plan/toolpath.csv\n"
        "simulate:\n"
        "  clock_offset: 23 ms\n"
        "  defects: [{type: flat_bottom_hole, at: [0.005, -0.004, 0], diameter: 6 mm}]\n"
        "fuse: {poses: sim/poses.csv, readings: sim/readings.csv, clock_offset: estimate}\n");
  const Result plan =
      run("plan --job " + s.job.string() + " --out " + (s.dir / "plan").string(), s.dir);
  EXPECT_EQ(plan.exit_code, 0) << plan.err;
  const Result sim =
      run("simulate --job " + s.job.string() + " --out " + (s.dir / "sim").string(), s.dir);
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  return s;
}

TEST(CliNde, SimulatesThenFusesAndEveryReadingIsCounted) {
  const ScanFiles s = simulated_scan("nde_good");
  const fs::path out = s.dir / "fused";
  const Result r = run("fuse --job " + s.job.string() + " --out " + out.string(), s.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  const auto& nde = report["nde"];
  size_t aside = 0;
  for (const auto& [reason, count] : nde["set_aside"].items()) aside += count.get<size_t>();
  EXPECT_EQ(nde["readings_in"].get<size_t>(), nde["imaged"].get<size_t>() + aside);
  EXPECT_NEAR(nde["clock_offset_s"].get<double>(), 0.023, 0.001);
  EXPECT_EQ(nde["clock"]["method"], "trigger");
  for (const char* f : {"nde_points.ply", "nde_mesh.ply", "cscan.png", "cscan.npy"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto truth = nlohmann::json::parse(read(s.dir / "sim" / "truth.json"));
  EXPECT_EQ(truth["defects"].size(), 1u);
  expect_reruns_identically("fuse", "--job " + s.job.string(), s.dir, s.dir / "fused_again",
                            {"nde_points.ply", "nde_mesh.ply", "cscan.png", "cscan.npy"});
}

// The logs are read whole, so a fusion above --max-memory is refused before
// they are, naming the log.
TEST(CliBadInput, AFusionOverTheMemoryBudget) {
  const ScanFiles s = simulated_scan("nde_memory");
  const fs::path out = s.dir / "fused";
  expect_bad_input(
      run("fuse --job " + s.job.string() + " --max-memory 100kB --out " + out.string(), s.dir),
      "rows of readings.csv", out);
}

// Every reading set aside (the probe's standoff given wrong) is no error,
// but it is said: on the terminal and in report.json's warnings.
TEST(CliNde, AFusionThatImagesNothingSaysSo) {
  const ScanFiles s = simulated_scan("nde_nothing");
  const fs::path out = s.dir / "fused";
  const Result r =
      run("fuse --job " + s.job.string() + " --standoff '50 mm' --out " + out.string(), s.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no reading was imaged"), std::string::npos) << r.err;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report["nde"]["imaged"], 0);
  ASSERT_EQ(report["warnings"].size(), 1u);
  EXPECT_NE(report["warnings"][0].get<std::string>().find("set aside"), std::string::npos);
}

// nde5d fuse draws the points as it places them (no drift to take out) or
// from its scratch file (with a drift); either way nde_points.ply holds the
// image nde::fuse makes of the same logs in memory.
TEST(CliNde, ThePointFileIsTheImageFusedInMemory) {
  const ScanFiles s = simulated_scan("nde_points_file");
  const nde5d::Mesh mesh = nde5d::io::read_mesh(s.dir / "plate.ply");
  const nde5d::raycast::Scene scene(mesh);
  const nde5d::Toolpath path =
      nde5d::io::toolpath_from_csv(read(s.dir / "plan" / "toolpath.csv"), "toolpath.csv");
  const nde5d::nde::PoseLog poses =
      nde5d::nde::parse_pose_log(read(s.dir / "sim" / "poses.csv"), "p");
  const nde5d::nde::Readings readings =
      nde5d::nde::parse_readings(read(s.dir / "sim" / "readings.csv"), "r");
  auto body = [](const std::string& ply) { return ply.substr(ply.find("end_header\n") + 11); };
  for (const char* detrend : {"none", "row_median"}) {
    const fs::path out = s.dir / (std::string("fused_") + detrend);
    const Result r =
        run("fuse --job " + s.job.string() +
                " --clock-offset '23 ms' --set fuse.detrend=" + detrend + " --out " + out.string(),
            s.dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto report = nlohmann::json::parse(read(out / "report.json"))["nde"];
    nde5d::nde::FuseOptions o;
    o.clock_offset_s = 0.023;
    o.detrend = std::string(detrend) == "none" ? nde5d::nde::Detrend::none
                                               : nde5d::nde::Detrend::row_median;
    const nde5d::nde::NdeImage img = nde5d::nde::fuse(mesh, scene, poses, readings, &path, o);
    const nde5d::nde::ValueRange range{report["value_range"]["low"].get<double>(),
                                       report["value_range"]["high"].get<double>()};
    const std::string file = read(out / "nde_points.ply");
    EXPECT_NE(file.find("element vertex " + std::to_string(img.points.size()) + "\n"),
              std::string::npos)
        << detrend;
    const std::string got = body(file), want = body(nde5d::nde::nde_points_ply(img, {}, range));
    ASSERT_EQ(got.size(), want.size()) << detrend;
    const size_t record = nde5d::nde::nde_points_record_bytes(img.channels.size(), false);
    size_t differ = 0, first = 0;
    for (size_t k = 0; k < got.size(); ++k)
      if (got[k] != want[k] && differ++ == 0) first = k;
    EXPECT_EQ(differ, 0u) << detrend << ": from record " << first / record << ", byte "
                          << first % record;
  }
}

// The scan example through `nde5d run`: planned, solved, simulated over its
// three defects and fused into the NDE image, in one folder.
TEST(CliRun, TheScanExampleRunsFromPlanToTheNdeImage) {
  const fs::path job = fs::path(NDE5D_SOURCE_DIR) / "examples" / "scan" / "job.yaml";
  const fs::path dir = scratch("run_scan");
  const fs::path out = dir / "out";
  const Result r = run("run " + job.string() + " --report none --out " + out.string() +
                           " --log-json " + (dir / "progress.jsonl").string(),
                       dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // --log-json: one JSON object per progress event, every stage among them.
  std::set<std::string> steps;
  std::istringstream events(read(dir / "progress.jsonl"));
  for (std::string line; std::getline(events, line);) {
    const auto e = nlohmann::json::parse(line);
    steps.insert(e["step"].get<std::string>());
    EXPECT_LE(e["done"].get<size_t>(), e["total"].get<size_t>());
  }
  for (const char* step : {"raycast", "solve", "simulate", "fuse", "write"})
    EXPECT_TRUE(steps.count(step)) << step;
  for (const char* f : {"toolpath.csv", "joints.csv", "poses.csv", "readings.csv", "truth.json",
                        "nde_points.ply", "nde_mesh.ply", "cscan.png", "cscan.npy", "scan.nde"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report["simulate"]["defects"], 3);
  const auto& nde = report["nde"];
  size_t aside = 0;
  for (const auto& [reason, count] : nde["set_aside"].items()) aside += count.get<size_t>();
  EXPECT_EQ(nde["readings_in"].get<size_t>(), report["simulate"]["readings"].get<size_t>());
  EXPECT_EQ(nde["readings_in"].get<size_t>(), nde["imaged"].get<size_t>() + aside);
  EXPECT_NEAR(nde["clock_offset_s"].get<double>(), 0.037, 0.001);
  EXPECT_TRUE(report["timings"].contains("simulate") && report["timings"].contains("fuse"));
  expect_reruns_identically("run", job.string(), dir, dir / "again",
                            {"toolpath.csv", "readings.csv", "nde_points.ply", "cscan.npy"});
  // Into the same folder again: every stage is reused, to the same bytes;
  // --from STAGE makes that stage and the later ones again; a changed
  // option makes its stage and the ones that take from it again.
  auto reused_after = [&](const std::string& flags) {
    const Result again =
        run("run " + job.string() + " --report none --out " + out.string() + flags, dir);
    EXPECT_EQ(again.exit_code, 0) << again.err;
    const auto stages = nlohmann::json::parse(read(out / "report.json"))["stages"];
    std::string reused;
    for (const auto& [stage, record] : stages.items())
      if (record["reused"].get<bool>()) reused += (reused.empty() ? "" : " ") + stage;
    return reused;
  };
  const std::string points = read(out / "nde_points.ply"), joints = read(out / "joints.csv");
  EXPECT_EQ(reused_after(""), "fuse plan simulate solve");
  EXPECT_EQ(read(out / "nde_points.ply"), points);
  EXPECT_EQ(read(out / "joints.csv"), joints);
  EXPECT_EQ(reused_after(" --from fuse"), "plan simulate solve");
  EXPECT_EQ(read(out / "nde_points.ply"), points);
  EXPECT_EQ(reused_after(" --set simulate.clock_offset=30ms"), "plan solve");
  EXPECT_EQ(reused_after(" --from simulate --set simulate.clock_offset=30ms"), "plan solve");
  EXPECT_EQ(reused_after(" --from solve"), "plan");
  EXPECT_EQ(read(out / "joints.csv"), joints);  // solved again on the path as toolpath.csv holds it
  EXPECT_EQ(reused_after(" --set robot.scan_speed=40mm/s"), "plan");
  EXPECT_EQ(reused_after(" --set plan.standoff=6mm"), "");
  EXPECT_EQ(reused_after(""), "");  // the options are the job's again: planned again
  // A program is reused with its joint solution; another format is posted
  // (and so solved) again.
  EXPECT_EQ(reused_after(" --set post.format=fanuc-ls"), "fuse plan simulate");
  EXPECT_EQ(reused_after(" --set post.format=fanuc-ls"), "fuse plan post simulate solve");
  EXPECT_EQ(reused_after(" --set post.format=kuka-krl"), "fuse plan simulate");
  EXPECT_TRUE(fs::exists(out / "NDE_SCAN.src"));
  // The chain can start at a planned path: a real scan's logs (here the
  // simulation's) fused on the given toolpath give the same image.
  write(
      dir / "logs_job.yaml",
      "mesh: {path: " + (fs::path(NDE5D_SOURCE_DIR) / "examples" / "panel" / "panel.ply").string() +
          "}\ntoolpath: " + (out / "toolpath.csv").string() + "\nfuse: {poses: " +
          (out / "poses.csv").string() + ", readings: " + (out / "readings.csv").string() +
          ", value: ec_amp, clock_offset: estimate}\n");
  const fs::path from_logs = dir / "from_logs";
  const Result logs =
      run("run " + (dir / "logs_job.yaml").string() + " --report none --out " + from_logs.string(),
          dir);
  ASSERT_EQ(logs.exit_code, 0) << logs.err;
  EXPECT_EQ(read(from_logs / "nde_points.ply"), read(out / "nde_points.ply"));
  EXPECT_TRUE(fs::exists(from_logs / "toolpath.csv"));  // drawn by its scene
  write(dir / "both.yaml", read(job) + "toolpath: " + (out / "toolpath.csv").string() + "\n");
  expect_bad_input(
      run("run " + (dir / "both.yaml").string() + " --out " + (dir / "x").string(), dir),
      "toolpath: nde5d run plans a path (plan:) or takes one (toolpath:), not both", dir / "x");
  write(dir / "nomesh.yaml", "toolpath: " + (out / "toolpath.csv").string() +
                                 "\nfuse: {poses: p.csv, readings: r.csv}\n");
  expect_bad_input(
      run("run " + (dir / "nomesh.yaml").string() + " --out " + (dir / "x").string(), dir),
      "mesh.path", dir / "x");
  // With simulate:, the logs are the simulation's: a job naming others is refused.
  write(dir / "logs.yaml", read(job) + "  poses: poses.csv\n");
  expect_bad_input(
      run("run " + (dir / "logs.yaml").string() + " --out " + (dir / "x").string(), dir),
      "fuse.poses", dir / "x");
}

// An eddy-current array through the job file: simulated with its coils,
// fused with each coil placed on the probe face.
TEST(CliNde, AnArrayProbeIsImagedElementByElement) {
  const ScanFiles s = simulated_scan("nde_array");
  std::string job = read(s.job);
  job.replace(
      job.find("fuse: {"), std::string::npos,
      "fuse:\n  poses: sim/poses.csv\n  readings: sim/readings.csv\n  clock_offset: estimate\n");
  write(s.job, job +
                   "  array:\n"
                   "    subtract_mean: true\n"
                   "    elements:\n"
                   "      - {channel: ec_0, at: [0, -1.5 mm, 0]}\n"
                   "      - {channel: ec_1, at: [0, -0.5 mm, 0]}\n"
                   "      - {channel: ec_2, at: [0, 0.5 mm, 0]}\n"
                   "      - {channel: ec_3, at: [0, 1.5 mm, 0]}\n");
  const fs::path sim = s.dir / "sim_array";
  ASSERT_EQ(run("simulate --job " + s.job.string() + " --out " + sim.string() +
                    " --set 'simulate.array={elements: 4, pitch: 1 mm}'",
                s.dir)
                .exit_code,
            0);
  const std::string logs =
      " --poses " + (sim / "poses.csv").string() + " --readings " + (sim / "readings.csv").string();
  const fs::path out = s.dir / "fused_array";
  const Result r = run("fuse --job " + s.job.string() + logs + " --out " + out.string(), s.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report["nde"]["array"]["elements"], 4);
  size_t aside = 0;
  for (const auto& [reason, count] : report["nde"]["set_aside"].items())
    aside += count.get<size_t>();
  EXPECT_EQ(report["nde"]["readings_in"].get<size_t>(),
            report["nde"]["imaged"].get<size_t>() + aside);
  EXPECT_NEAR(report["nde"]["cscans"][0]["du_m"].get<double>(), 0.001, 1e-9);
  EXPECT_NE(read(out / "nde_points.ply").find("property int element\n"), std::string::npos);
  // A coil whose channel the readings lack is refused by its field.
  write(s.dir / "bad.yaml", read(s.job) + "      - {channel: ec_9, at: [0, 2.5 mm, 0]}\n");
  expect_bad_input(
      run("fuse --job " + (s.dir / "bad.yaml").string() + logs + " --out " + (s.dir / "x").string(),
          s.dir),
      "fuse.array.elements[4].channel", s.dir / "x");
}

// With a robot: section the simulator times every move by the arm's
// kinematics: slower joints make a longer scan.
TEST(CliNde, TheSimulatorTimesMovesByTheRobot) {
  const fs::path dir = scratch("nde_kinematic");
  const fs::path job = fs::path(NDE5D_SOURCE_DIR) / "examples" / "scan" / "job.yaml";
  ASSERT_EQ(run("plan --job " + job.string() + " --out " + (dir / "plan").string(), dir).exit_code,
            0);
  auto duration = [&](const std::string& scale) {
    const fs::path out = dir / ("sim_" + scale);
    const Result r = run("simulate --job " + job.string() + " --toolpath " +
                             (dir / "plan" / "toolpath.csv").string() + " --out " + out.string() +
                             " --set robot.joint_speed_scale=" + scale,
                         dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto report = nlohmann::json::parse(read(out / "report.json"));
    EXPECT_EQ(report["simulate"]["timing"]["model"], "kinematic");
    EXPECT_EQ(report["simulate"]["timing"]["moves_at_tcp_speed"], 0);
    return report["simulate"]["duration_s"].get<double>();
  };
  const double fast = duration("1.0"), slow = duration("0.05");
  EXPECT_GT(slow, fast + 1.0) << fast << " s at full joint speed";
}

TEST(CliNdeBadInput, EachKindOfBadLogExits2NamingFileAndLine) {
  const ScanFiles s = simulated_scan("nde_bad");
  const fs::path out = s.dir / "out";
  const std::string poses = read(s.dir / "sim" / "poses.csv");
  auto fuse = [&](const std::string& extra) {
    return run("fuse --job " + s.job.string() + " --out " + out.string() + " " + extra, s.dir);
  };
  // A missing column.
  write(s.dir / "no_qz.csv", "t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n");
  expect_bad_input(fuse("--poses " + (s.dir / "no_qz.csv").string()), "no_qz.csv: line 1", out);
  // Unsorted times: the third data row goes back in time.
  std::string unsorted = poses;
  size_t at = 0;
  for (int k = 0; k < 3; ++k) at = unsorted.find('\n', at) + 1;
  unsorted.insert(at, "0.0001,0,0,0,1,0,0,0\n");
  write(s.dir / "unsorted.csv", unsorted);
  expect_bad_input(fuse("--poses " + (s.dir / "unsorted.csv").string()), "unsorted.csv: line 4",
                   out);
  // Logs that do not overlap in time.
  expect_bad_input(fuse("--clock-offset 1000"), "do not overlap", out);
  // A channel the readings do not have: named as the flag that set it.
  expect_bad_input(fuse("--value nope"), "--value", out);
  // A missing file.
  expect_bad_input(fuse("--readings " + (s.dir / "missing.csv").string()), "missing.csv", out);
  // A defect far from the part.
  const Result far = run("simulate --job " + s.job.string() + " --out " + out.string() +
                             " --set 'simulate.defects[0].at=[0, 0, 1]'",
                         s.dir);
  expect_bad_input(far, "simulate.defects[0].at", out);
}

}  // namespace

namespace {

// A file named by a flag is found from where the command runs; the job
// file's own paths are found beside it.
TEST(CliPaths, FlagPathsAreFromTheWorkingDirectoryJobPathsFromTheJob) {
  const ScanFiles s = simulated_scan("nde_paths");
  fs::create_directories(s.dir / "jobs");
  write(s.dir / "jobs" / "fuse.yaml",
        "mesh: {path: ../plate.ply}\nfuse: {poses: p, readings: r}\n");
  const std::string cmd = "cd " + s.dir.string() + " && " + NDE5D_CLI +
                          " fuse --job jobs/fuse.yaml --toolpath plan/toolpath.csv"
                          " --poses sim/poses.csv --readings sim/readings.csv --out fused"
                          " --clock-offset '23 ms' 2>" +
                          (s.dir / "err.txt").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << read(s.dir / "err.txt");
  EXPECT_TRUE(fs::exists(s.dir / "fused" / "nde_points.ply"));
}

}  // namespace

namespace {

TEST(CliNde, AScansSimulatedAndGatedGiveTheHoleDepth) {
  const fs::path dir = scratch("nde_ascans");
  nde5d::io::write_mesh_ply(nde5d::fixtures::plane(0.2, 0.2, 20, 20), dir / "plate.ply");
  write(dir / "job.yaml",
        "mesh: {path: plate.ply}\n"
        "plan:\n"
        "  approaches: [{origin: [0, 0, 0.3], look_at: [0, 0, 0], up: [0, 1, 0],\n"
        "                size: [0.03, 0.03], step: [2 mm, 1 mm]}]\n"
        "  standoff: 5 mm\n"
        "toolpath: plan/toolpath.csv\n"
        "simulate:\n"
        "  reading_rate: 250 Hz\n"
        "  ascans: {samples: 768}\n"
        "  defects: [{type: flat_bottom_hole, at: [0.004, 0.002, 0], diameter: 8 mm, depth: 1.5 "
        "mm}]\n"
        "fuse:\n"
        "  poses: sim/poses.csv\n"
        "  value: defect_amp\n"
        "  ascans:\n"
        "    data: sim/ascans.npy\n"
        "    times: sim/ascan_t.csv\n"
        "    sample_rate: 100 MHz\n"
        "    delay: 4 us\n"
        "    velocity: 2950 m/s\n"
        "    gates:\n"
        "      - {name: front, start: 4 us, width: 5 us, threshold: 30}\n"
        "      - {name: defect, follow: front, start: 0.3 us, width: 2 us, threshold: 10}\n");
  const std::string job = (dir / "job.yaml").string();
  ASSERT_EQ(run("plan --job " + job + " --out " + (dir / "plan").string(), dir).exit_code, 0);
  const Result sim = run("simulate --job " + job + " --out " + (dir / "sim").string(), dir);
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const Result fused = run("fuse --job " + job + " --out " + (dir / "image").string(), dir);
  ASSERT_EQ(fused.exit_code, 0) << fused.err;
  const auto report = nlohmann::json::parse(read(dir / "image" / "report.json"));
  EXPECT_EQ(report["nde"]["value"], "defect_amp");
  EXPECT_EQ(report["nde"]["volume"]["depth_channel"], "defect_depth");
  EXPECT_GT(report["nde"]["volume"]["points"].get<int>(), 10);
  EXPECT_TRUE(fs::exists(dir / "image" / "nde_volume.ply"));
  EXPECT_TRUE(fs::exists(dir / "image" / "scan.nde"));
  EXPECT_EQ(report["nde"]["nde_file"]["ascans"],
            "one per C-scan cell: the reading nearest its centre");
  const auto channels = report["nde"]["channels"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(channels.begin(), channels.end(), "defect_depth"), channels.end());
  // An A-scan file cut short is refused naming it.
  const std::string npy = read(dir / "sim" / "ascans.npy");
  write(dir / "sim" / "ascans.npy", npy.substr(0, npy.size() - 100));
  expect_bad_input(run("fuse --job " + job + " --out " + (dir / "bad").string(), dir),
                   "ascans.npy: the header says", dir / "bad");
}

}  // namespace
