// `nde5d solve`: joint solutions, reachability and scan time of a toolpath
// for one robot. Writes joints.csv, solve.json and report.json, all or none.

#include <spdlog/spdlog.h>

#include <iterator>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/pipeline/robot_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kTimingFields[] = {
    {"--scan-speed", "robot.scan_speed", FieldFlag::value},
    {"--joint-speed-scale", "robot.joint_speed_scale", FieldFlag::value},
};

void run_solve(const JobFlags& f) {
  f.check_out();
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
  std::vector<FieldFlag> fields(std::begin(kRobotPathFields), std::end(kRobotPathFields));
  fields.insert(fields.end(), std::begin(kTimingFields), std::end(kTimingFields));
  add_job_flags(*cmd, flags, fields);
  cmd->callback([flags, &action] { action = [flags] { run_solve(*flags); }; });
}

}  // namespace nde5d::cli
