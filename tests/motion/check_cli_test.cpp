// `nde5d check`: exit 0 and a certificate on a clean path, exit 3 with the
// certificate on violations, exit 2 and nothing written on bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixtures/cell.hpp"
#include "fixtures/cli.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/motion/link.hpp"

namespace {

namespace fs = std::filesystem;
using namespace nde5d;

using Result = fixtures::CliResult;

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

Result run(const std::string& args, const fs::path& dir) { return fixtures::run_cli(args, dir); }

// The cell's meshes and a linked (clean) and an unlinked (violating) path.
struct Files {
  fs::path dir, panel, table, vice, clean, unlinked, out;
  std::string flags(const fs::path& toolpath) const {
    return "check --toolpath " + toolpath.string() + " --mesh " + panel.string() + " --obstacle " +
           table.string() + " --obstacle " + vice.string() +
           " --probe-radius '5 mm' --probe-length 0.1 --clearance '5 mm' --standoff '5 mm'" +
           " --workspace-box -0.5,-0.5,-0.01,0.5,0.5,0.4 --out " + out.string();
  }
};

const Files& files() {
  static const Files f = [] {
    Files f;
    // One folder per process: CTest runs this suite's tests in parallel.
    f.dir = fs::path(::testing::TempDir()) / ("nde5d_check_cli_" + std::to_string(::getpid()));
    fs::remove_all(f.dir);
    fs::create_directories(f.dir);
    const fixtures::RobotCell rc = fixtures::robot_cell();
    f.panel = f.dir / "panel.ply";
    f.table = f.dir / "table.ply";
    f.vice = f.dir / "vice.ply";
    io::write_mesh_ply(rc.panel, f.panel);
    io::write_mesh_ply(rc.table, f.table);
    io::write_mesh_ply(rc.vice, f.vice);
    motion::LinkOptions o;
    o.safety.probe = {0.005, 0.1, 0.0};
    o.safety.standoff_m = 0.005;
    o.T_world_home = fixtures::tool_down({0.0, 0.35, 0.1});
    const Toolpath scan = fixtures::cell_scan(rc, 0.005);
    const motion::Cell cell(rc.panel, {{"table", rc.table}, {"vice", rc.vice}});
    f.clean = f.dir / "clean.csv";
    f.unlinked = f.dir / "unlinked.csv";
    write(f.clean, io::toolpath_to_csv(motion::link_toolpath(scan, cell, o).path));
    write(f.unlinked, io::toolpath_to_csv(scan));
    f.out = f.dir / "out";
    return f;
  }();
  return f;
}

void expect_bad_input(const Result& r, const std::string& needle) {
  fixtures::record_bad_input(r);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(files().out)) << "partial output";
}

TEST(CheckCli, CleanPathExitsZeroWithACertificate) {
  const Files& f = files();
  fs::remove_all(f.out);
  const Result r = run(f.flags(f.clean), f.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read(f.out / "certificate.json"));
  EXPECT_EQ(j["ok"], true);
  EXPECT_GT(j["on_surface"].get<int>(), 0);
  EXPECT_NE(r.err.find("min clearance"), std::string::npos) << r.err;
}

TEST(CheckCli, ViolationsExitThreeWithTheCertificateWritten) {
  const Files& f = files();
  fs::remove_all(f.out);
  const Result r = run(f.flags(f.unlinked), f.dir);
  ASSERT_EQ(r.exit_code, 3) << r.err;
  const auto j = nlohmann::json::parse(read(f.out / "certificate.json"));
  EXPECT_EQ(j["ok"], false);
  EXPECT_GT(j["violations"].size(), 0u);
  EXPECT_NE(r.err.find("violations"), std::string::npos) << r.err;
}

TEST(CheckCli, BadInputExitsTwoAndWritesNothing) {
  const Files& f = files();
  fs::remove_all(f.out);
  const std::string good = f.flags(f.clean);
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  expect_bad_input(run(replaced(f.panel.string(), (f.dir / "missing.ply").string()), f.dir),
                   "missing.ply");
  expect_bad_input(run(replaced("--probe-radius '5 mm'", "--probe-radius -1"), f.dir),
                   "--probe-radius");
  expect_bad_input(run(replaced("--probe-radius '5 mm'", "--probe-radius '5 parsecs'"), f.dir),
                   "--probe-radius");
  expect_bad_input(run(replaced("--probe-length 0.1", "--probe-length 0"), f.dir),
                   "--probe-length");
  expect_bad_input(run(replaced("--clearance '5 mm'", "--clearance -2mm"), f.dir), "--clearance");
  expect_bad_input(run(replaced("-0.5,-0.5,-0.01,0.5,0.5,0.4", "1,2,3"), f.dir), "--workspace-box");
  expect_bad_input(run(replaced("-0.5,-0.5,-0.01,0.5,0.5,0.4", "1,1,1,0,0,0"), f.dir),
                   "--workspace-box");
  const fs::path bad_csv = f.dir / "bad.csv";
  write(bad_csv, "index,kind\n0,surface\n");
  expect_bad_input(run(f.flags(bad_csv), f.dir), "bad.csv");
  // A finite coordinate far beyond any cell: refused by line, not sampled.
  const fs::path far_csv = f.dir / "far.csv";
  write(far_csv,
        "index,kind,segment,row,col,x,y,z,qw,qx,qy,qz,nx,ny,nz,u,v,face\n"
        "0,transit,0,0,0,0,0,0.2,0,1,0,0,0,0,0,0,0,-1\n"
        "1,transit,0,0,0,1e300,0,0.2,0,1,0,0,0,0,0,0,0,-1\n");
  expect_bad_input(run(f.flags(far_csv), f.dir), "far.csv:3: field 'x'");
  expect_bad_input(run(replaced(f.vice.string(), (f.dir / "nope.stl").string()), f.dir),
                   "nope.stl");
}

}  // namespace

namespace {

// With a robot, check certifies the motion the program commands, with the
// arm; given the path's joints.csv it certifies those joints, with the same
// verdict as solving the path itself. A joints.csv of another path is bad
// input.
TEST(CheckCli, WithARobotTheCommandedMotionIsCertifiedWithTheArm) {
  const Files& f = files();
  const std::string robot =
      " --robot arcmate100ib --base-xyz -0.9,0,-0.1 --tool-xyz 0,0,0.1 --format kuka-krl";
  const fs::path solved = f.dir / "solved", with_joints = f.dir / "with_joints";
  fs::remove_all(f.out);
  const Result r = run(f.flags(f.clean) + robot, f.dir);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  const auto cert = nlohmann::json::parse(read(f.out / "certificate.json"));
  ASSERT_TRUE(cert.contains("commanded_motion")) << cert.dump(1);
  const auto& commanded = cert["commanded_motion"];
  EXPECT_EQ(commanded["min_clearance_per_link"].size(), 5u);
  EXPECT_EQ(commanded["move"].size(), cert["waypoints"].get<size_t>());
  EXPECT_GT(commanded["joint_moves"].get<int>(), 0);  // the transits

  ASSERT_EQ(run("solve --toolpath " + f.clean.string() +
                    " --robot arcmate100ib --base-xyz -0.9,0,-0.1 --tool-xyz 0,0,0.1 --out " +
                    solved.string(),
                f.dir)
                .exit_code,
            0);
  std::string flags = f.flags(f.clean) + robot + " --joints " + (solved / "joints.csv").string();
  flags.replace(flags.find(f.out.string()), f.out.string().size(), with_joints.string());
  const Result again = run(flags, f.dir);
  EXPECT_EQ(again.exit_code, r.exit_code) << again.err;
  const auto cert2 = nlohmann::json::parse(read(with_joints / "certificate.json"));
  EXPECT_EQ(cert2["ok"], cert["ok"]);
  EXPECT_EQ(cert2["violations_by_kind"], cert["violations_by_kind"]);

  // The program posted from the same path, read back: the same verdict. A
  // target edited 300 mm down into the part is found.
  const fs::path posted = f.dir / "posted", checked = f.dir / "checked";
  ASSERT_EQ(run("post --toolpath " + f.clean.string() +
                    " --robot arcmate100ib --base-xyz -0.9,0,-0.1 --tool-xyz 0,0,0.1"
                    " --format kuka-krl --out " +
                    posted.string(),
                f.dir)
                .exit_code,
            0);
  std::string program_flags = f.flags(f.clean) + robot;
  const std::string given = "--toolpath " + f.clean.string();
  program_flags.replace(program_flags.find(given), given.size(),
                        "--program-file " + (posted / "NDE_SCAN.src").string());
  program_flags.replace(program_flags.find(f.out.string()), f.out.string().size(),
                        checked.string());
  const Result from_program = run(program_flags, f.dir);
  EXPECT_EQ(from_program.exit_code, r.exit_code) << from_program.err;
  const auto cert3 = nlohmann::json::parse(read(checked / "certificate.json"));
  EXPECT_EQ(cert3["waypoints"], cert["waypoints"]);
  EXPECT_EQ(cert3["ok"], cert["ok"]);
  std::string dat = read(posted / "NDE_SCAN.dat");
  const size_t z = dat.find(",Z ", dat.find("XP10="));
  ASSERT_NE(z, std::string::npos) << dat.substr(0, 2000);
  dat.replace(z + 3, dat.find(',', z + 3) - z - 3, "-300.0");
  write(posted / "NDE_SCAN.dat", dat);
  fs::remove_all(checked);
  EXPECT_EQ(run(program_flags, f.dir).exit_code, 3);
  EXPECT_FALSE(nlohmann::json::parse(read(checked / "certificate.json"))["ok"].get<bool>());

  fs::remove_all(f.out);
  expect_bad_input(
      run(f.flags(f.unlinked) + robot + " --joints " + (solved / "joints.csv").string(), f.dir),
      "joints.csv");
}

// A Fanuc program is certified with the zones it commands, not the motion
// table's: three linear moves around the vice's near corner, 20 mm out
// from each face and 80 mm up, certify clean with FINE at the corner;
// edited to CNT100 (half the 150 mm legs cut) the corner runs through the
// vice.
TEST(CheckCli, AProgramsOwnZonesAreCertified) {
  const Files& f = files();
  const fixtures::CellGeometry g;
  const Eigen::Vector3d corner(g.vice_min.x() - 0.02, g.vice_min.y() - 0.02, 0.08);
  Toolpath path;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(corner + Eigen::Vector3d(0.15, 0, 0)), corner,
                                   Eigen::Vector3d(corner + Eigen::Vector3d(0, 0.15, 0))}) {
    Waypoint w;
    w.T_world_tool = fixtures::tool_down(p);
    w.kind = WaypointKind::approach;  // linear, FINE in the default table
    path.waypoints.push_back(w);
  }
  const fs::path csv = f.dir / "corner.csv", posted = f.dir / "corner_posted",
                 checked = f.dir / "corner_checked";
  write(csv, io::toolpath_to_csv(path));
  const std::string robot =
      " --robot arcmate100ib --base-xyz -0.9,0,-0.1 --tool-xyz 0,0,0.1 --format fanuc-ls";
  fs::remove_all(posted);
  ASSERT_EQ(
      run("post --toolpath " + csv.string() + robot + " --out " + posted.string(), f.dir).exit_code,
      0);
  std::string flags = f.flags(csv) + robot;
  const std::string given = "--toolpath " + csv.string();
  flags.replace(flags.find(given), given.size(),
                "--program-file " + (posted / "NDE_SCAN.LS").string());
  flags.replace(flags.find(f.out.string()), f.out.string().size(), checked.string());
  const auto zones = [&] {
    return nlohmann::json::parse(read(checked / "certificate.json"))["commanded_motion"]["zone"];
  };

  fs::remove_all(checked);
  const Result clean = run(flags, f.dir);
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_EQ(zones()[1].get<double>(), 0.0);

  std::string ls = read(posted / "NDE_SCAN.LS");
  const size_t at = ls.find("FINE", ls.find("L P[2]"));
  ASSERT_NE(at, std::string::npos) << ls;
  write(posted / "NDE_SCAN.LS", ls.replace(at, 4, "CNT100"));
  fs::remove_all(checked);
  const Result cut = run(flags, f.dir);
  EXPECT_EQ(cut.exit_code, 3) << cut.err;
  EXPECT_NE(cut.err.find("vice.ply"), std::string::npos) << cut.err;
  EXPECT_NEAR(zones()[1].get<double>(), 0.075, 1e-6);  // half the shorter leg
}

}  // namespace
