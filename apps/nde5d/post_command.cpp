// `nde5d post`: a robot program for a toolpath. Solves the joints with the
// job's robot options (as `nde5d solve`), then writes the program in one
// format and report.json; every file of it or none.

#include <spdlog/spdlog.h>

#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/pipeline/robot_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kPostFields[] = {
    {"--format", "post.format", FieldFlag::value},
    {"--program", "post.program", FieldFlag::value},
    {"--speed", "post.speed", FieldFlag::value},
    {"--approach-speed", "post.approach_speed", FieldFlag::value},
    {"--transit-speed", "post.transit_speed", FieldFlag::value},
    {"--joint-speed", "post.joint_speed", FieldFlag::value},
    {"--digital-output", "post.digital_output", FieldFlag::value},
    {"--user-frame", "post.user_frame", FieldFlag::value},
    {"--tool-frame", "post.tool_frame", FieldFlag::value},
    {"--fanuc-max-lines", "post.fanuc_max_lines", FieldFlag::value},
};

void run_post(const JobFlags& f) {
  f.check_out();
  const pipeline::RobotPathJob job =
      f.naming_flags([&] { return pipeline::load_post_job(f.job_file(), f.overrides()); });
  const pipeline::RobotPathSummary s = pipeline::run_post(job, f.out, terminal_progress().get());
  if (s.near_singular > 0 || s.near_limit > 0)
    spdlog::warn(
        "{} waypoints near the wrist singularity, {} near a joint limit (nde5d solve lists them)",
        s.near_singular, s.near_limit);
  std::string names;
  for (const std::string& n : s.files) names += (names.empty() ? "" : ", ") + n;
  spdlog::info("{}: {} targets for {} ({} turned about the tool z); wrote {} into {}",
               enum_name(job.post.format), s.waypoints, s.robot, s.tool_z_turned, names, f.out);
}

}  // namespace

void add_post_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  flags->defaults = {{"robot.model", "arcmate100ib"}};
  CLI::App* cmd = app.add_subcommand("post", "Robot program for a toolpath (joints solved by kin)");
  std::vector<FieldFlag> fields(std::begin(kRobotPathFields), std::end(kRobotPathFields));
  fields.insert(fields.end(), std::begin(kPostFields), std::end(kPostFields));
  add_job_flags(*cmd, flags, fields);
  cmd->callback([flags, &action] { action = [flags] { run_post(*flags); }; });
}

}  // namespace nde5d::cli
