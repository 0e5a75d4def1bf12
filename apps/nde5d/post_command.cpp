// `nde5d post`: a robot program for a toolpath. Solves the joints with kin
// (one configuration per segment, as `nde5d solve`), then writes the program
// in one format; every file of it or none.

#include <spdlog/spdlog.h>

#include <memory>
#include <string>
#include <string_view>

#include "cell_flags.hpp"
#include "commands.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/post/from_path.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::cli {

namespace {

struct PostFlags {
  std::string toolpath, robot = "arcmate100ib", format = "fanuc-ls", out;
  std::string program = "NDE_SCAN";
  CellFlags cell;
  std::string speed = "0.05", approach_speed = "0.1", transit_speed = "0.25";
  double joint_speed = 0.2;
  int digital_output = 1, user_frame = 1, tool_frame = 1, fanuc_max_lines = 9999;
};

// Fields of PostOptions that have a flag here, so that their errors name
// the flag the user typed.
constexpr FieldToFlag kFlagOfField[] = {
    {"post.program", "--program"},
    {"post.format", "--format"},
    {"post.speed", "--speed"},
    {"post.approach_speed", "--approach-speed"},
    {"post.transit_speed", "--transit-speed"},
    {"post.joint_speed", "--joint-speed"},
    {"post.digital_output", "--digital-output"},
    {"post.user_frame", "--user-frame"},
    {"post.tool_frame", "--tool-frame"},
    {"post.fanuc_max_lines", "--fanuc-max-lines"},
};

post::PostOptions post_options(const PostFlags& f) {
  post::PostOptions o;
  o.format = post::format_from_string(f.format, "--format");
  o.program_name = f.program;
  o.speed_mps = units::parse_speed(f.speed, "--speed");
  o.approach_speed_mps = units::parse_speed(f.approach_speed, "--approach-speed");
  o.transit_speed_mps = units::parse_speed(f.transit_speed, "--transit-speed");
  o.joint_speed_ratio = f.joint_speed;
  o.digital_output = f.digital_output;
  o.user_frame = f.user_frame;
  o.tool_frame = f.tool_frame;
  o.fanuc_max_lines = f.fanuc_max_lines;
  with_flag_names(kFlagOfField, [&o] { o.validate(); });
  return o;
}

void run_post(const PostFlags& f) {
  // Every flag is checked before a file is read.
  post::PostOptions options = post_options(f);
  const kin::CellFrames cell = f.cell.frames();
  const kin::RobotModel robot = kin::load_robot(f.robot);
  const Toolpath path = io::toolpath_from_csv(io::read_text_file(f.toolpath), f.toolpath);
  const kin::PathSolution solution = kin::solve_path(robot, cell, path, {});
  const post::Program program = post::program_from_solution(path, solution, robot);
  if (!solution.near_singular.empty() || !solution.near_limit.empty())
    spdlog::warn(
        "{} waypoints near the wrist singularity, {} near a joint limit (nde5d solve lists them)",
        solution.near_singular.size(), solution.near_limit.size());
  post::set_cell_frames(options, robot, cell);
  const post::ProgramFiles files = post::write_program(program, options);
  io::StagedOutput out(f.out);
  std::string names;
  for (const auto& [name, text] : files) {
    out.stage(name, text);
    names += (names.empty() ? "" : ", ") + name;
  }
  out.commit();
  spdlog::info("{}: {} targets for {} ({} turned about the tool z); wrote {} into {}",
               post::to_string(options.format), program.targets.size(), robot.name,
               solution.tool_z_turned, names, f.out);
}

}  // namespace

void add_post_command(CLI::App& app, Action& action) {
  auto f = std::make_shared<PostFlags>();
  CLI::App* cmd = app.add_subcommand("post", "Robot program for a toolpath (joints solved by kin)");
  cmd->add_option("--toolpath", f->toolpath, "toolpath.csv (T_world_tool per waypoint)")
      ->required();
  cmd->add_option("--robot", f->robot, "Preset (arcmate100ib, irb2400, kr6r700sixx) or robot YAML")
      ->capture_default_str();
  cmd->add_option("--format", f->format,
                  "fanuc-ls | kuka-krl | abb-rapid | urscript | robodk | csv")
      ->capture_default_str();
  cmd->add_option("--out", f->out, "Output folder for the program's files")->required();
  cmd->add_option("--program", f->program, "Program name (each vendor's identifier rules)")
      ->capture_default_str();
  add_cell_flags(*cmd, f->cell);
  cmd->add_option("--speed", f->speed, "TCP speed on surface rows: m/s or '50 mm/s'")
      ->capture_default_str();
  cmd->add_option("--approach-speed", f->approach_speed, "Approach and retract speed")
      ->capture_default_str();
  cmd->add_option("--transit-speed", f->transit_speed, "Transit and home TCP speed")
      ->capture_default_str();
  cmd->add_option("--joint-speed", f->joint_speed, "Fraction (0,1] of joint speed for joint moves")
      ->capture_default_str();
  cmd->add_option("--digital-output", f->digital_output,
                  "Output on while a surface row is scanned; -1 for none")
      ->capture_default_str();
  cmd->add_option("--user-frame", f->user_frame, "User frame (base) number on the controller")
      ->capture_default_str();
  cmd->add_option("--tool-frame", f->tool_frame, "Tool frame number on the controller")
      ->capture_default_str();
  cmd->add_option("--fanuc-max-lines", f->fanuc_max_lines, "TP lines per Fanuc program")
      ->capture_default_str();
  cmd->callback([f, &action] { action = [f] { run_post(*f); }; });
}

}  // namespace nde5d::cli
