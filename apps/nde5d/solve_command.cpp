// `nde5d solve`: joint solutions, reachability and scan time of a toolpath
// for one robot. Writes joints.csv, solve.json and report.json, all or none.

#include <spdlog/spdlog.h>

#include <memory>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/pipeline/robot_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kSolveFields[] = {
    {"--toolpath", "toolpath", FieldFlag::value},
    {"--robot", "robot.model", FieldFlag::value},
    {"--base-xyz", "robot.base.xyz", FieldFlag::list},
    {"--base-rpy", "robot.base.rpy", FieldFlag::list},
    {"--tool-xyz", "robot.tool.xyz", FieldFlag::list},
    {"--tool-rpy", "robot.tool.rpy", FieldFlag::list},
    {"--scan-speed", "robot.scan_speed", FieldFlag::value},
    {"--joint-speed-scale", "robot.joint_speed_scale", FieldFlag::value},
    {"--wrist-margin", "robot.wrist_margin", FieldFlag::value},
    {"--joint-margin", "robot.joint_margin", FieldFlag::value},
    {"--tool-z-fixed", "robot.tool_z.free", FieldFlag::toggle_off},
    {"--tool-z-range", "robot.tool_z.range", FieldFlag::value},
    {"--tool-z-step", "robot.tool_z.step", FieldFlag::value},
};

void run_solve(const JobFlags& f) {
  const pipeline::RobotPathJob job =
      f.naming_flags([&] { return pipeline::load_solve_job(f.job_file(), f.overrides()); });
  const pipeline::RobotPathSummary s = pipeline::run_solve(job, f.out, terminal_progress().get());
  spdlog::info("{}: {} of {} waypoints reachable ({} surface unreachable), {} turned about tool z",
               s.robot, s.waypoints - s.unreachable, s.waypoints, s.unreachable_surface,
               s.tool_z_turned);
  spdlog::info(
      "scan time {:.1f} s (scanning {:.1f} s, moves {:.1f} s); wrote {}/joints.csv, solve.json, "
      "report.json",
      s.scan_time_s, s.scan_s, s.move_s, f.out);
}

}  // namespace

void add_solve_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  flags->defaults = {{"robot.model", "arcmate100ib"}};
  CLI::App* cmd = app.add_subcommand(
      "solve", "Joint solutions, reachability and scan time of a toolpath for one robot");
  add_job_flags(*cmd, flags, kSolveFields);
  cmd->callback([flags, &action] { action = [flags] { run_solve(*flags); }; });
}

}  // namespace nde5d::cli
