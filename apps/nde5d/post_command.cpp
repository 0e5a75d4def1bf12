// `nde5d post`: a robot program for a toolpath. Solves the joints with kin
// (one configuration per segment, as `nde5d solve`), then writes the program
// in one format; every file of it or none.

#include <spdlog/spdlog.h>

#include <array>
#include <memory>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "nde5d/core/angles.hpp"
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
  std::string base_xyz = "0,0,0", base_rpy = "0,0,0", tool_xyz = "0,0,0", tool_rpy = "0,0,0";
  std::string speed = "0.05", approach_speed = "0.1", transit_speed = "0.25";
  double joint_speed = 0.2;
  int digital_output = 1, user_frame = 1, tool_frame = 1, fanuc_max_lines = 9999;
};

// "a,b,c" through `parse` (units::parse_length or parse_angle), each value
// named by `flag` in errors.
template <typename Parse>
Eigen::Vector3d triple(const std::string& text, const std::string& flag, Parse parse) {
  Eigen::Vector3d v;
  std::string_view rest = text;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = rest.find(',');
    if ((i < 2) == (comma == std::string_view::npos))
      throw OptionError(flag, "expected three comma-separated values, got '" + text + "'");
    v[i] = parse(rest.substr(0, comma), flag);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
  }
  return v;
}

// Position (bare = m) and roll, pitch, yaw about the fixed axes (bare = rad).
Pose frame(const std::string& xyz, const std::string& rpy, const std::string& flag) {
  Pose T = Pose::Identity();
  T.translation() = triple(xyz, flag + "-xyz", units::parse_length);
  T.linear() = angles::from_fanuc_wpr(triple(rpy, flag + "-rpy", units::parse_angle));
  return T;
}

// "0.05", "0.05 m/s" or "50 mm/s", in m/s.
double speed(std::string_view text, const std::string& flag) {
  if (text.ends_with("/s")) text.remove_suffix(2);
  return units::parse_length(text, flag);
}

// Fields of PostOptions and CellFrames that have a flag here, so that their
// errors name the flag the user typed.
constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kFlagOfField = {{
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
    {"robot.base.xyz", "--base-xyz"},
    {"robot.base.rpy", "--base-rpy"},
    {"robot.tool.xyz", "--tool-xyz"},
    {"robot.tool.rpy", "--tool-rpy"},
}};

// Runs `check`, renaming a job-file field in its OptionError to the flag.
template <typename Check>
void as_flags(Check check) {
  try {
    check();
  } catch (const OptionError& e) {
    const std::string_view what = e.what();
    for (const auto& [field, flag] : kFlagOfField)
      if (what.starts_with(field) && what.substr(field.size(), 2) == ": ")
        throw OptionError(std::string(flag), std::string(what.substr(field.size() + 2)));
    throw;
  }
}

post::PostOptions post_options(const PostFlags& f) {
  post::PostOptions o;
  o.format = post::format_from_string(f.format, "--format");
  o.program_name = f.program;
  o.speed_mps = speed(f.speed, "--speed");
  o.approach_speed_mps = speed(f.approach_speed, "--approach-speed");
  o.transit_speed_mps = speed(f.transit_speed, "--transit-speed");
  o.joint_speed_ratio = f.joint_speed;
  o.digital_output = f.digital_output;
  o.user_frame = f.user_frame;
  o.tool_frame = f.tool_frame;
  o.fanuc_max_lines = f.fanuc_max_lines;
  as_flags([&o] { o.validate(); });
  return o;
}

void run_post(const PostFlags& f) {
  // Every flag is checked before a file is read.
  post::PostOptions options = post_options(f);
  kin::CellFrames cell;
  cell.T_world_base = frame(f.base_xyz, f.base_rpy, "--base");
  cell.T_flange_tool = frame(f.tool_xyz, f.tool_rpy, "--tool");
  as_flags([&cell] { cell.validate(); });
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
  cmd->add_option("--base-xyz", f->base_xyz, "Robot base_link in the part's frame: x,y,z")
      ->capture_default_str();
  cmd->add_option("--base-rpy", f->base_rpy, "... and roll,pitch,yaw about fixed x,y,z")
      ->capture_default_str();
  cmd->add_option("--tool-xyz", f->tool_xyz, "Probe TCP on the flange (tool0): x,y,z")
      ->capture_default_str();
  cmd->add_option("--tool-rpy", f->tool_rpy, "... and roll,pitch,yaw")->capture_default_str();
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
