// `nde5d solve`: joint solutions, reachability and scan time of a toolpath
// for one robot. Writes joints.csv and solve.json, both or neither.

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "nde5d/core/angles.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/kin/timing.hpp"
#include "nde5d/pipeline/solve_report.hpp"

namespace nde5d::cli {

namespace {

struct SolveFlags {
  std::string toolpath, robot = "arcmate100ib", out;
  std::string base_xyz = "0,0,0", base_rpy = "0,0,0", tool_xyz = "0,0,0", tool_rpy = "0,0,0";
  std::string scan_speed = "0.05", wrist_margin = "10 deg", joint_margin = "2 deg";
  std::string tool_z_range = "180 deg", tool_z_step = "5 deg";
  bool is_tool_z_fixed = false;
  double joint_speed_scale = 1.0;
};

std::vector<std::string> split3(const std::string& text, const std::string& flag) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.size() != 3)
    throw OptionError(flag, "expected three comma-separated values, got '" + text + "'");
  return parts;
}

// xyz (lengths, bare = m) and roll-pitch-yaw about fixed x, y, z (angles,
// bare = rad): R = Rz(yaw) Ry(pitch) Rx(roll), as URDF <origin rpy> and Fanuc WPR.
Pose parse_pose(const std::string& xyz, const std::string& rpy, const std::string& flag) {
  const auto p = split3(xyz, flag + "-xyz"), r = split3(rpy, flag + "-rpy");
  Eigen::Vector3d t, a;
  for (int i = 0; i < 3; ++i) {
    t[i] = units::parse_length(p[i], flag + "-xyz");
    a[i] = units::parse_angle(r[i], flag + "-rpy");
  }
  Pose T = Pose::Identity();
  T.translation() = t;
  T.linear() = angles::from_fanuc_wpr(a);
  return T;
}

void run_solve(const SolveFlags& f) {
  // Flags first, so a bad flag is reported even when a file is bad too.
  if (f.toolpath.empty()) throw OptionError("--toolpath", "required");
  if (f.out.empty()) throw OptionError("--out", "required");
  kin::CellFrames cell;
  cell.T_world_base = parse_pose(f.base_xyz, f.base_rpy, "--base");
  cell.T_flange_tool = parse_pose(f.tool_xyz, f.tool_rpy, "--tool");
  kin::PathSolveOptions so;
  so.wrist_margin_rad = units::parse_angle(f.wrist_margin, "--wrist-margin");
  so.joint_margin_rad = units::parse_angle(f.joint_margin, "--joint-margin");
  so.is_tool_z_free = !f.is_tool_z_fixed;
  so.tool_z_range_rad = units::parse_angle(f.tool_z_range, "--tool-z-range");
  so.tool_z_step_rad = units::parse_angle(f.tool_z_step, "--tool-z-step");
  kin::TimingOptions to;
  to.scan_speed_mps = units::parse_speed(f.scan_speed, "--scan-speed");
  to.joint_speed_scale = f.joint_speed_scale;
  // The options name their job-file fields; a flag names itself.
  const std::pair<std::string, std::string> flag_of[] = {
      {"robot.wrist_margin", "--wrist-margin"}, {"robot.joint_margin", "--joint-margin"},
      {"robot.tool_z.range", "--tool-z-range"}, {"robot.tool_z.step", "--tool-z-step"},
      {"robot.scan_speed", "--scan-speed"},     {"robot.joint_speed_scale", "--joint-speed-scale"},
      {"robot.base.xyz", "--base-xyz"},         {"robot.base.rpy", "--base-rpy"},
      {"robot.tool.xyz", "--tool-xyz"},         {"robot.tool.rpy", "--tool-rpy"}};
  try {
    so.validate();
    to.validate();
    cell.validate();
  } catch (const OptionError& e) {
    std::string what = e.what();
    for (const auto& [field, flag] : flag_of)
      if (what.rfind(field + ":", 0) == 0) throw OptionError(flag, what.substr(field.size() + 2));
    throw;
  }
  const kin::RobotModel robot = kin::load_robot(f.robot);
  const Toolpath path = io::toolpath_from_csv(io::read_text_file(f.toolpath), f.toolpath);

  const kin::PathSolution s = kin::solve_path(robot, cell, path, so);
  const kin::ScanTime t = kin::estimate_time(robot, path, s, to);
  io::StagedOutput out(f.out);
  out.stage("joints.csv", pipeline::joints_csv(path, robot, s));
  out.stage("solve.json", pipeline::solve_report_text(path, robot, s, t, so, to));
  out.commit();
  spdlog::info("{}: {} of {} waypoints reachable ({} surface unreachable), {} turned about tool z",
               robot.name, path.waypoints.size() - s.unreachable.size(), path.waypoints.size(),
               s.unreachable_surface, s.tool_z_turned);
  spdlog::info(
      "scan time {:.1f} s (scanning {:.1f} s, moves {:.1f} s); wrote {}/joints.csv, solve.json",
      t.total_s(), t.scan_s, t.move_s, f.out);
}

}  // namespace

void add_solve_command(CLI::App& app, Action& action) {
  auto f = std::make_shared<SolveFlags>();
  CLI::App* cmd = app.add_subcommand(
      "solve", "Joint solutions, reachability and scan time of a toolpath for one robot");
  cmd->add_option("--toolpath", f->toolpath, "toolpath.csv (T_world_tool per waypoint)")
      ->required();
  cmd->add_option("--robot", f->robot,
                  "Preset (arcmate100ib, m6ib, irb2400, kr6r700sixx) or robot YAML")
      ->capture_default_str();
  cmd->add_option("--out", f->out, "Output folder for joints.csv and solve.json")->required();
  cmd->add_option("--base-xyz", f->base_xyz,
                  "Robot base_link in the part's frame: x,y,z (m or '500 mm')")
      ->capture_default_str();
  cmd->add_option("--base-rpy", f->base_rpy,
                  "... and roll,pitch,yaw about fixed x,y,z (rad or 'deg')")
      ->capture_default_str();
  cmd->add_option("--tool-xyz", f->tool_xyz, "Probe TCP on the flange (tool0): x,y,z")
      ->capture_default_str();
  cmd->add_option("--tool-rpy", f->tool_rpy, "... and roll,pitch,yaw")->capture_default_str();
  cmd->add_option("--scan-speed", f->scan_speed, "TCP speed along rows: m/s or '50 mm/s'")
      ->capture_default_str();
  cmd->add_option("--joint-speed-scale", f->joint_speed_scale,
                  "Fraction (0,1] of joint speeds for moves")
      ->capture_default_str();
  cmd->add_option("--wrist-margin", f->wrist_margin, "Near-singular below this |J5|")
      ->capture_default_str();
  cmd->add_option("--joint-margin", f->joint_margin, "Near a limit below this")
      ->capture_default_str();
  cmd->add_flag("--tool-z-fixed", f->is_tool_z_fixed, "The probe may not turn about its axis");
  cmd->add_option("--tool-z-range", f->tool_z_range, "Largest turn about the probe axis either way")
      ->capture_default_str();
  cmd->add_option("--tool-z-step", f->tool_z_step, "Step of that search")->capture_default_str();
  cmd->callback([f, &action] { action = [f] { run_solve(*f); }; });
}

}  // namespace nde5d::cli
