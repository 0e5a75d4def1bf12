#include "nde5d/pipeline/run_stage.hpp"

#include <fstream>
#include <map>

#include "job_schema.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/post/from_path.hpp"
#include "solve_json.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

namespace fs = std::filesystem;

// A stage run into `from` (a scratch folder of the run's staging) gives its
// files but report.json to the run's output (`staged`: name -> staged path);
// its report is returned.
nlohmann::json adopt(const fs::path& from, const std::vector<std::string>& files,
                     io::StagedOutput& out, std::map<std::string, fs::path>& staged) {
  for (const std::string& name : files)
    if (name != "report.json") {
      staged[name] = out.stage_path(name);
      fs::rename(from / name, staged[name]);
    }
  return nlohmann::json::parse(io::read_text_file(from / "report.json"));
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!(f << text) || !f.flush()) throw FileError(path.string(), "write failed");
}

// simulate -> fuse on the planned path, each run as its command runs it, in
// scratch folders whose files join the run's (all or none, as the rest).
void scan_stages(const Job& job, const PlanOutcome& planned, io::StagedOutput& out,
                 nlohmann::json& report, Timings& timings, Progress* progress,
                 RunSummary& summary) {
  if (!planned.mesh)
    throw OptionError(job.simulate ? "simulate" : "fuse",
                      "needs the part's mesh (mesh: or reconstruct:)");
  const fs::path work = out.scratch_path("scan");
  fs::create_directories(work);
  MeshSource mesh;
  if (job.plan->mesh) {
    mesh = *job.plan->mesh;
  } else {  // the reconstruction's
    mesh.path = work / "part.ply";
    io::write_mesh_ply(*planned.mesh, mesh.path);
  }
  const fs::path toolpath = work / "toolpath.csv";
  write_text(toolpath, io::toolpath_to_csv(planned.summary.path));
  std::map<std::string, fs::path> staged;
  std::optional<SimulateSummary> simulated;
  if (job.simulate) {
    timings.start("simulate");
    SimulateJob s = *job.simulate;
    s.mesh = mesh;
    s.toolpath = toolpath;
    s.robot = job.robot;
    simulated = run_simulate(s, work / "simulate", progress);
    report["simulate"] = adopt(work / "simulate", simulated->files, out, staged)["simulate"];
    summary.simulate = simulated;
  }
  if (job.fuse) {
    timings.start("fuse");
    FuseJob f = *job.fuse;
    f.mesh = mesh;
    f.toolpath = toolpath;
    f.robot = job.robot;
    if (simulated) {  // the logs just staged
      f.poses = staged.at("poses.csv");
      if (f.ascans) {
        f.ascans->data = staged.at("ascans.npy");
        f.ascans->times = staged.at("ascan_t.csv");
      } else {
        f.readings = staged.at("readings.csv");
      }
    }
    const FuseSummary fused = run_fuse(f, work / "fuse", progress);
    report["nde"] = adopt(work / "fuse", fused.files, out, staged)["nde"];
    summary.fuse = fused;
  }
}

}  // namespace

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
    // The scan stages simulate and fuse on the part after planning.
    planned = plan_part(*job.plan, std::move(mesh), time_weight, timings, report,
                        job.simulate || job.fuse);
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
    if (job.simulate || job.fuse)
      scan_stages(job, *planned, out, report, timings, progress, summary);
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
