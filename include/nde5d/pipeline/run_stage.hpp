#pragma once
// `nde5d run JOB`: every stage the job file has a section for, chained, into
// one output folder with one report.json (ARCHITECTURE.md, "The job file").

#include <filesystem>
#include <optional>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/plan_stage.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"

namespace nde5d::pipeline {

/// The sections of a job file, each optional, at least one present. Without
/// `mesh:`, the plan runs on the reconstructed mesh.
struct Job {
  std::optional<ReconstructJob> reconstruct;
  std::optional<PlanJob> plan;  ///< `plan:` with `mesh:` and `order:`
};

/// Reads every section of the job file (and overrides). Throws like
/// load_plan_job; OptionError "job" when it has neither `reconstruct:` nor
/// `plan:`, and a raycast approach with neither a mesh nor a reconstruction
/// to plan on is refused.
Job load_job(const std::optional<std::filesystem::path>& job_file,
             const std::vector<Override>& overrides);

struct RunSummary {
  std::optional<ReconstructSummary> reconstruct;
  std::optional<PlanSummary> plan;
};

/// Runs the chain and writes every stage's files (mesh.ply, cloud.ply,
/// toolpath.csv, toolpath.json) and one report.json (the plan's fields at
/// the top, the reconstruction under "reconstruct") into `out_dir`, all or
/// none. Throws like the stages.
RunSummary run_job(const Job& job, const std::filesystem::path& out_dir,
                   Progress* progress = nullptr);

}  // namespace nde5d::pipeline
