// `nde5d solve`: joint solutions, reachability and scan time of a toolpath
// for one robot. Writes joints.csv and solve.json, both or neither.

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "cell_flags.hpp"
#include "commands.hpp"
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
  CellFlags cell;
  std::string scan_speed = "0.05", wrist_margin = "10 deg", joint_margin = "2 deg";
  std::string tool_z_range = "180 deg", tool_z_step = "5 deg";
  bool is_tool_z_fixed = false;
  double joint_speed_scale = 1.0;
};

void run_solve(const SolveFlags& f) {
  // Flags first, so a bad flag is reported even when a file is bad too.
  if (f.toolpath.empty()) throw OptionError("--toolpath", "required");
  if (f.out.empty()) throw OptionError("--out", "required");
  const kin::CellFrames cell = f.cell.frames();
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
  static constexpr FieldToFlag kFields[] = {
      {"robot.wrist_margin", "--wrist-margin"}, {"robot.joint_margin", "--joint-margin"},
      {"robot.tool_z.range", "--tool-z-range"}, {"robot.tool_z.step", "--tool-z-step"},
      {"robot.scan_speed", "--scan-speed"},     {"robot.joint_speed_scale", "--joint-speed-scale"}};
  with_flag_names(kFields, [&] {
    so.validate();
    to.validate();
  });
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
  add_cell_flags(*cmd, f->cell);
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
