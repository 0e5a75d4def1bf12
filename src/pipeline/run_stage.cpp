#include "nde5d/pipeline/run_stage.hpp"

#include "job_schema.hpp"
#include "nde5d/post/from_path.hpp"
#include "solve_json.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

RunSummary run_job(const Job& job, const std::filesystem::path& out_dir, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = {
      {"command", "run"}, {"software", software()}, {"options", to_json(encode_job(job))}};
  RunSummary summary;
  std::optional<ReconstructOutcome> reconstruction;
  if (job.reconstruct) {
    nlohmann::json section = nlohmann::json::object();
    reconstruction = reconstruct_part(*job.reconstruct, timings, section);
    report["reconstruct"] = std::move(section);
    summary.reconstruct = reconstruction->summary;
  }
  std::optional<PlanOutcome> planned;
  if (job.plan) {
    // A job with its own mesh plans on that; otherwise on the reconstruction.
    std::optional<Mesh> mesh;
    if (!job.plan->mesh && reconstruction) mesh = reconstruction->summary.mesh;
    // With a robot, `order.weight: time` weighs moves by the arm's travel time.
    TimeWeight time_weight;
    if (job.robot)
      time_weight = [&r = *job.robot](const Toolpath& rows) {
        return kin::time_weight(r.robot, r.cell, rows, r.solve, r.timing);
      };
    planned = plan_part(*job.plan, std::move(mesh), time_weight, timings, report);
    summary.plan = planned->summary;
  }

  std::optional<kin::PathSolution> solution;
  if (job.robot && planned) {
    timings.start("solve");
    const RobotJob& r = *job.robot;
    const Toolpath& path = planned->summary.path;
    solution = kin::solve_path(r.robot, r.cell, path, r.solve);
    const kin::ScanTime time = kin::estimate_time(r.robot, path, *solution, r.timing);
    report["robot"] = solve_json(path, r.robot, *solution, time);
    report["robot"]["model"] = r.model;
    summary.robot = true;
    summary.scan_time_s = time.total_s();
    summary.unreachable = solution->unreachable.size();
  }

  post::ProgramFiles program;
  if (job.post && solution) {
    timings.start("post");
    program = write_robot_program(planned->summary.path, *solution, *job.robot, *job.post);
    report["post"] = program_report(*job.post, program);
  }

  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    if (reconstruction) stage_reconstruction(out, *reconstruction);
    if (planned) stage_toolpath(out, *planned);
    if (solution)
      out.stage("joints.csv", joints_csv(planned->summary.path, job.robot->robot, *solution));
    for (const auto& [name, text] : program) out.stage(name, text);
  });
  return summary;
}

post::ProgramFiles write_robot_program(const Toolpath& path, const kin::PathSolution& solution,
                                       const RobotJob& robot, post::PostOptions options) {
  post::set_cell_frames(options, robot.robot, robot.cell);
  return post::write_program(post::program_from_solution(path, solution, robot.robot), options);
}

nlohmann::json program_report(const post::PostOptions& options, const post::ProgramFiles& files) {
  nlohmann::json out = {{"format", post::to_string(options.format)},
                        {"program", options.program_name},
                        {"files", nlohmann::json::array()}};
  for (const auto& [name, text] : files) out["files"].push_back(name);
  return out;
}

}  // namespace nde5d::pipeline
