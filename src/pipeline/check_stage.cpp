#include "nde5d/pipeline/check_stage.hpp"

#include "certificate_json.hpp"
#include "job_schema.hpp"
#include "job_tree.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/motion/cell.hpp"
#include "nde5d/pipeline/solve_report.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace fs = std::filesystem;

CheckJob load_check_job(const std::optional<fs::path>& job_file,
                        const std::vector<Override>& overrides) {
  const auto [root, ctx] = load_tree(job_file, overrides);
  CheckJob job = decode_naming_file(job_file, [&] {
    CheckJob job;
    job.toolpath = decode_toolpath(root, ctx);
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
  const Toolpath path =
      io::toolpath_from_csv(io::read_text_file(job.toolpath), job.toolpath.string());
  report["inputs"]["toolpath"] = describe_input(job.toolpath);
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
    commanded =
        commanded_path(r, job.post ? *job.post : post::PostOptions{}, path, solution, safety);
    options.set("robot", robot_section_schema().encode(r));
    if (job.post) options.set("post", post_section_schema().encode(*job.post));
    report["options"] = to_json(options);
    timings.start("check");
  }
  const motion::Certificate certificate =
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
