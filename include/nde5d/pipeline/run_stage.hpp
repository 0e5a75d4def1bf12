#pragma once
// `nde5d run JOB`: every stage the job file has a section for, chained, into
// one output folder with one report.json (docs/architecture.md, "The job file and report.json").

#include <filesystem>
#include <optional>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/progress.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/nde_stage.hpp"
#include "nde5d/pipeline/plan_stage.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/pipeline/robot_job.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::pipeline {

/// The sections of a job file, each optional, at least one of reconstruct
/// and plan present. Without `mesh:`, the plan runs on the reconstructed
/// mesh; `post:` needs `robot:`.
struct Job {
  std::optional<ReconstructJob> reconstruct;
  std::optional<PlanJob> plan;  ///< `plan:` with `mesh:` and `order:`
  std::optional<RobotJob> robot;
  std::optional<post::PostOptions> post;
  /// `simulate:` scans the planned path (its mesh and toolpath set by run).
  std::optional<SimulateJob> simulate;
  /// `fuse:` images the simulated scan, or with no `simulate:` the logs it
  /// names, on the planned path.
  std::optional<FuseJob> fuse;
  /// `toolpath:` instead of planning: the chain starts at that path (with
  /// `mesh:`, the part it was planned on, to simulate and fuse on).
  std::optional<std::filesystem::path> toolpath;
  std::optional<MeshSource> mesh;
  ToolpathFiles files;  ///< `output:` (also plan->files)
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
  bool robot = false;        ///< the path was solved for a robot
  double scan_time_s = 0.0;  ///< with a robot: the estimated scan time
  size_t unreachable = 0;    ///< with a robot: waypoints it cannot reach
  std::optional<SimulateSummary> simulate;
  std::optional<FuseSummary> fuse;
  std::vector<std::string> warnings;  ///< report.json's, for the command to print
};

/// The chain's stages, in order (`nde5d run --from STAGE`).
enum class RunStage { reconstruct, plan, solve, post, simulate, fuse, view };

struct RunControl {
  /// Rerun from this stage on: earlier stages whose key is unchanged are
  /// reused (solve only together with post, whose program needs its joint
  /// solution). Unset: every unchanged stage is reused.
  std::optional<RunStage> from;
};

/// Runs the chain and writes every stage's files (mesh.ply, cloud.ply,
/// the toolpath files of `output:`, joints.csv, the robot program) and one
/// report.json (the plan's fields at the top, the other stages under
/// "reconstruct", "robot", "post") into `out_dir`, all or none. Throws like
/// the stages; a program with an unreachable waypoint is InputError.
/// report.json's `stages` records each reusable stage's key, whether it
/// was reused, its files and its report section, for the next run in the
/// same folder.
RunSummary run_job(const Job& job, const std::filesystem::path& out_dir,
                   Progress* progress = nullptr, const RunControl& control = {});

}  // namespace nde5d::pipeline

template <>
struct nde5d::EnumNames<nde5d::pipeline::RunStage> {
  static constexpr std::array<std::pair<nde5d::pipeline::RunStage, std::string_view>, 7> names{
      {{nde5d::pipeline::RunStage::reconstruct, "reconstruct"},
       {nde5d::pipeline::RunStage::plan, "plan"},
       {nde5d::pipeline::RunStage::solve, "solve"},
       {nde5d::pipeline::RunStage::post, "post"},
       {nde5d::pipeline::RunStage::simulate, "simulate"},
       {nde5d::pipeline::RunStage::fuse, "fuse"},
       {nde5d::pipeline::RunStage::view, "view"}}};
};
