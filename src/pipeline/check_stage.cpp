#include "nde5d/pipeline/check_stage.hpp"

#include "certificate_json.hpp"
#include "job_schema.hpp"
#include "job_tree.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/kin/controller.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/motion/cell.hpp"
#include "nde5d/motion/commanded.hpp"
#include "nde5d/pipeline/solve_report.hpp"
#include "nde5d/post/program.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace fs = std::filesystem;

namespace {

// A program read back as a path: each target's pose (from its joints where
// the file gives only those), its kind (surface where the acquisition
// output is on in the move into or out of it, else transit for a joint
// move, retract for a linear one out of a surface target and approach for
// any other linear one), its joints, and the move type and zone the
// program commands there.
struct ProgramPath {
  Toolpath path;
  std::vector<std::optional<kin::Joints>> joints;
  std::vector<motion::KindMotion> motion;
};

ProgramPath read_program_path(const fs::path& file, const RobotJob& robot,
                              const post::PostOptions& post) {
  const std::string name = file.stem().string();
  post::ProgramFiles files;
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_regular_file(file)) throw FileError(file.string(), "no such program file");
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string().rfind(name, 0) == 0)
      files[e.path().filename().string()] = io::read_text_file(e.path());
  const std::vector<post::ReadTarget> targets = post::read_program(files, post.format, name);
  if (targets.empty()) throw FileError(file.string(), "the program has no targets");
  ProgramPath out;
  int run = -1, col = 0;
  for (size_t i = 0; i < targets.size(); ++i) {
    const post::ReadTarget& t = targets[i];
    Waypoint w;
    std::optional<kin::Joints> q;
    if (t.joints_rad) q = kin::from_controller(robot.robot, *t.joints_rad);
    if (t.T_user_tool)
      w.T_world_tool = *t.T_user_tool;  // nde5d posts in the part's frame as user frame
    else
      w.T_world_tool = kin::world_tool_pose(robot.robot, robot.cell, *q);
    if (!w.T_world_tool.translation().allFinite())
      throw FileError(file.string(), "target " + std::to_string(i + 1) + " is not a finite pose");
    const bool scans = t.is_output_on || (i + 1 < targets.size() && targets[i + 1].is_output_on);
    if (scans) {
      if (i == 0 || out.path.waypoints.back().kind != WaypointKind::surface) {
        ++run;
        col = 0;
      }
      w.kind = WaypointKind::surface;
      w.row = run;
      w.col = col++;
    } else {
      // A linear move out of a row's last target is its retract (a contact
      // move, as the linker made it); other linear moves approach.
      const bool leaves_row =
          !out.path.waypoints.empty() && out.path.waypoints.back().kind == WaypointKind::surface;
      w.kind = t.move == motion::MoveType::joint ? WaypointKind::transit
               : leaves_row                      ? WaypointKind::retract
                                                 : WaypointKind::approach;
    }
    out.path.waypoints.push_back(w);
    out.joints.push_back(q);
    out.motion.push_back({t.move, t.blend_m, t.fanuc_cnt});
  }
  return out;
}

}  // namespace

CheckJob load_check_job(const std::optional<fs::path>& job_file,
                        const std::vector<Override>& overrides) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  CheckJob job = decode_naming_file(job_file, [&] {
    CheckJob job;
    if (const Value* program = root.find("program_file")) {
      const fs::path p = schema::scalar_text(*program, "program_file");
      job.program = p.is_relative() ? ctx.base_dir / p : p;
      if (root.find("toolpath"))
        throw OptionError("program_file", "check a toolpath: or a program_file:, not both");
    } else {
      job.toolpath = decode_toolpath(root, ctx);
    }
    const Value* m = root.find("mesh");
    if (!m) throw OptionError("mesh.path", "is required (the part)");
    job.mesh = mesh_source_schema().decode(*m, "mesh", ctx);
    job.obstacles = decode_obstacles(root, ctx);
    // The standoff is the plan's; the rest of a plan: section is not check's business.
    if (const Value* plan = root.find("plan"); plan && plan->is_map())
      if (const Value* s = plan->find("standoff")) {
        job.motion.link.safety.standoff_m =
            units::parse_length(schema::scalar_text(*s, "plan.standoff"), "plan.standoff");
        schema::Range::at_least(0).check(job.motion.link.safety.standoff_m, "plan.standoff");
      }
    if (const Value* motion = root.find("motion"))
      motion_section_schema().decode_into(*motion, job.motion, "motion", ctx);
    else
      motion::validate(job.motion.link.safety);
    if (const Value* r = root.find("robot"))
      job.robot = robot_section_schema().decode(*r, "robot", ctx);
    if (const Value* o = root.find("post"))
      job.post = post_section_schema().decode(*o, "post", ctx);
    if (job.program && (!job.robot || !job.post))
      throw OptionError("program_file", "needs a robot: section and post.format (what reads it)");
    if (const Value* j = root.find("joints")) {
      const fs::path p = schema::scalar_text(*j, "joints");
      job.joints = p.is_relative() ? ctx.base_dir / p : p;
      if (!job.robot) throw OptionError("joints", "needs a robot: section (the arm they move)");
    }
    return job;
  });
  if (job.robot) decode_naming_file(job_file, [&] { load_robot_model(*job.robot); });
  return job;
}

motion::Certificate run_check(const CheckJob& job, const std::optional<fs::path>& out_dir,
                              Progress* progress) {
  Timings timings(progress);
  Value options = Value::map();
  if (job.program)
    options.set("program_file", Value::text(job.program->string()));
  else
    options.set("toolpath", Value::text(job.toolpath.string()));
  options.set("mesh", mesh_source_schema().encode(job.mesh));
  if (!job.obstacles.empty()) options.set("obstacles", encode_obstacles(job.obstacles));
  Value plan = Value::map();
  plan.set("standoff", Value::number(job.motion.link.safety.standoff_m));
  options.set("plan", std::move(plan));
  options.set("motion", motion_section_schema().encode(job.motion));
  nlohmann::json report = {
      {"command", "check"}, {"software", software()}, {"options", to_json(options)}};

  timings.start("load");
  std::optional<ProgramPath> program;
  if (job.program) {
    program = read_program_path(*job.program, *job.robot, *job.post);
    report["inputs"]["program"] = describe_input(*job.program);
  }
  const Toolpath path = program ? program->path : io::read_toolpath(job.toolpath);
  if (!program) report["inputs"]["toolpath"] = describe_input(job.toolpath);
  Mesh part = io::read_mesh(job.mesh.path, {units::length_scale(job.mesh.units)});
  report["inputs"]["mesh"] = describe_input(job.mesh.path);
  std::vector<motion::NamedMesh> obstacles;
  for (const MeshSource& o : job.obstacles) {
    obstacles.push_back(
        {o.path.filename().string(), io::read_mesh(o.path, {units::length_scale(o.units)})});
    report["inputs"]["obstacles"].push_back(describe_input(o.path));
  }
  timings.start("cell");
  const motion::Cell cell(std::move(part), std::move(obstacles));
  timings.start("check");
  const motion::SafetyOptions& safety = job.motion.link.safety;
  std::optional<motion::CommandedPath> commanded;
  if (job.robot) {
    const RobotJob& r = *job.robot;
    kin::PathSolution solution;
    if (job.joints) {  // the path as solved before
      solution = read_joints_csv(io::read_text_file(*job.joints), job.joints->string(), path);
      report["inputs"]["joints"] = describe_input(*job.joints);
    } else {
      timings.start("solve");
      solution = kin::solve_path(r.robot, r.cell, path, r.solve);
    }
    if (program)  // the joints the program gives
      for (size_t i = 0; i < path.waypoints.size(); ++i)
        if (program->joints[i]) {
          solution.waypoints[i].q = *program->joints[i];
          solution.waypoints[i].is_reachable = true;
        }
    commanded =
        commanded_path(r, job.post ? *job.post : post::PostOptions{}, path, solution, safety);
    if (program)  // and the moves and zones it commands, not the table's
      commanded->moves =
          motion::commanded_moves(path, program->motion, post::zone_rule(job.post->format));
    options.set("robot", robot_section_schema().encode(r));
    if (job.post) options.set("post", post_section_schema().encode(*job.post));
    report["options"] = to_json(options);
    timings.start("check");
  }
  motion::Certificate certificate =
      motion::check_path(path, cell, safety, commanded ? &*commanded : nullptr);
  if (out_dir) {
    const nlohmann::ordered_json file = certificate_json(certificate, safety);
    nlohmann::json summary = file;
    summary.erase("violations");  // all of them are in certificate.json
    summary["violation_count"] = certificate.violations.size();
    report["certificate"] = std::move(summary);
    write_outputs(*out_dir, report, timings, [&](io::StagedOutput& out) {
      out.stage("certificate.json", file.dump(2) + "\n");
    });
  }
  return certificate;
}

}  // namespace nde5d::pipeline
