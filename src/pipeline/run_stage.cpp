#include "nde5d/pipeline/run_stage.hpp"

#include "job_sections.hpp"
#include "options_json.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

RunSummary run_job(const Job& job, const std::filesystem::path& out_dir, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = {{"command", "run"}, {"software", software()}};
  RunSummary summary;
  std::optional<ReconstructOutcome> reconstruction;
  if (job.reconstruct) {
    nlohmann::json section = {{"options", to_json(*job.reconstruct)}};
    reconstruction = reconstruct_part(*job.reconstruct, timings, section);
    report["reconstruct"] = std::move(section);
    summary.reconstruct = reconstruction->summary;
  }
  std::optional<PlanOutcome> planned;
  if (job.plan) {
    report["options"] = to_json(*job.plan);
    // A job with its own mesh plans on that; otherwise on the reconstruction.
    std::optional<Mesh> mesh;
    if (!job.plan->mesh && reconstruction) mesh = reconstruction->summary.mesh;
    planned = plan_part(*job.plan, std::move(mesh), {}, timings, report);
    summary.plan = planned->summary;
  }

  timings.start("write");
  io::StagedOutput out(out_dir);
  if (reconstruction) stage_reconstruction(out, *reconstruction);
  if (planned) stage_toolpath(out, planned->summary.path);
  report["timings"] = timings.finish();
  out.stage("report.json", report.dump(2) + "\n");
  out.commit();
  return summary;
}

}  // namespace nde5d::pipeline
