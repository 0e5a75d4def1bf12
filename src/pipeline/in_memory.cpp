#include "nde5d/pipeline/in_memory.hpp"

#include "certificate_json.hpp"
#include "job_schema.hpp"
#include "job_tree.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/value.hpp"
#include "nde5d/pipeline/solve_report.hpp"
#include "report.hpp"
#include "solve_json.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

// One section's text as the tree a job file's section would be.
Value section_tree(const std::string& text, const std::string& section) {
  Value v = text.empty() ? Value::map() : parse_yaml(text, section + " options");
  if (v.is_null()) return Value::map();
  if (!v.is_map())
    throw OptionError(section, "expected a mapping of options, got '" + to_flow_text(v) + "'");
  return v;
}

}  // namespace

PlanJob plan_section(const std::string& text, bool has_mesh) {
  PlanJob job;
  plan_section_schema().decode_into(section_tree(text, "plan"), job, "plan", {});
  plan::validate(job.plan, has_mesh);
  return job;
}

order::OrderOptions order_section(const std::string& text) {
  const Value v = section_tree(text, "order");
  if (v.has("toolpath"))
    throw OptionError("order.toolpath", "is nde5d order's input file; pass the toolpath itself");
  return order_section_schema().decode(v, "order", {}).options;
}

MotionJob motion_section(const std::string& text, double standoff_m) {
  MotionJob motion;
  motion.link.safety.standoff_m = standoff_m;
  motion_section_schema().decode_into(section_tree(text, "motion"), motion, "motion", {});
  return motion;
}

RobotJob robot_section(const std::string& text) {
  RobotJob robot = robot_section_schema().decode(section_tree(text, "robot"), "robot", {});
  load_robot_model(robot);
  return robot;
}

post::PostOptions post_section(const std::string& text) {
  return post_section_schema().decode(section_tree(text, "post"), "post", {});
}

ReconstructJob reconstruct_section(const std::string& text) {
  const Value v = section_tree(text, "reconstruct");
  if (!v.has("capture"))
    throw OptionError("reconstruct.capture", "is required (a folder with capture.yaml)");
  return reconstruct_section_schema().decode(v, "reconstruct", {});
}

PathResult plan_path(const PlanJob& job, std::optional<Mesh> mesh, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = nlohmann::json::object();
  PlanOutcome outcome = plan_part(job, std::move(mesh), {}, timings, report, false);
  report["timings"] = timings.finish();
  return {std::move(outcome.summary.path), report.dump()};
}

PathResult plan_path(const PlanJob& job, const motion::Cell& cell, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = nlohmann::json::object();
  PlanOutcome outcome = plan_in_cell(job, cell, timings, report);
  report["timings"] = timings.finish();
  return {std::move(outcome.summary.path), report.dump()};
}

PathResult order_path(Toolpath path, const order::OrderOptions& options, Progress* progress) {
  if (options.weight == order::Weight::time)
    throw OptionError("order.weight",
                      "time needs the job's robot: section; run the job with `nde5d run`");
  Timings timings(progress);
  timings.start("order");
  order::OrderReport order_report;
  PathResult out{order::organize(std::move(path), options, &order_report), ""};
  timings.finish();
  const PathLength length = path_length(out.path);
  const nlohmann::json report = {{"order", order_report_json(order_report)},
                                 {"waypoints", out.path.waypoints.size()},
                                 {"path_length_m",
                                  {{"surface", length.surface_m},
                                   {"transit", length.transit_m},
                                   {"total", length.total_m()}}}};
  out.report = report.dump();
  return out;
}

PathResult link_path(const Toolpath& path, const motion::Cell& cell,
                     const motion::LinkOptions& link, Progress* progress) {
  Timings timings(progress);
  timings.start("link");
  nlohmann::json report = nlohmann::json::object();
  Toolpath linked = link_rows(path, cell, link, report);
  report["timings"] = timings.finish();
  return {std::move(linked), report.dump()};
}

CheckResult check_motion(const Toolpath& path, const motion::Cell& cell,
                         const motion::SafetyOptions& safety, const RobotJob* robot,
                         const post::PostOptions* post, const kin::PathSolution* solution,
                         Progress* progress) {
  Timings timings(progress);
  std::optional<motion::CommandedPath> commanded;
  if (robot) {
    kin::PathSolution solved;
    if (!solution) {
      timings.start("solve");
      solved = kin::solve_path(robot->robot, robot->cell, path, robot->solve);
      solution = &solved;
    }
    commanded = commanded_path(*robot, post ? *post : post::PostOptions{}, path, *solution, safety);
  }
  CheckResult out;
  timings.start("check");
  out.certificate = motion::check_path(path, cell, safety, commanded ? &*commanded : nullptr);
  timings.finish();
  out.json = certificate_json(out.certificate, safety).dump(2) + "\n";
  return out;
}

SolveResult solve_robot_path(const Toolpath& path, const RobotJob& robot, Progress* progress) {
  Timings timings(progress);
  timings.start("solve");
  SolveResult out;
  out.solution = kin::solve_path(robot.robot, robot.cell, path, robot.solve);
  out.time = kin::estimate_time(robot.robot, path, out.solution, robot.timing);
  out.solve_json = solve_json(path, robot.robot, out.solution, out.time).dump(2) + "\n";
  out.joints_csv = joints_csv(path, robot.robot, out.solution);
  timings.finish();
  return out;
}

post::ProgramFiles post_program(const Toolpath& path, const RobotJob& robot,
                                const post::PostOptions& post, const kin::PathSolution* solution,
                                Progress* progress) {
  Timings timings(progress);
  kin::PathSolution solved;
  if (!solution) {
    timings.start("solve");
    solved = kin::solve_path(robot.robot, robot.cell, path, robot.solve);
    solution = &solved;
  }
  timings.start("post");
  post::ProgramFiles files = write_robot_program(path, *solution, robot, post);
  timings.finish();
  return files;
}

ReconstructResult reconstruct_capture(const ReconstructJob& job, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = nlohmann::json::object();
  ReconstructOutcome outcome = reconstruct_part(job, timings, report);
  report["timings"] = timings.finish();
  return {std::move(outcome.summary.mesh), std::move(outcome.cloud), report.dump()};
}

}  // namespace nde5d::pipeline
