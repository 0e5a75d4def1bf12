#pragma once
// `nde5d run JOB`: every stage the job file has a section for, chained, into
// one output folder with one report.json (docs/architecture.md, "The job file and report.json").

#include <filesystem>
#include <optional>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/robot.hpp"
#include "nde5d/kin/timing.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/plan_stage.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::pipeline {

/// The `robot:` section: the arm, where it stands, what it holds.
struct RobotJob {
  std::string model;  ///< as written: a preset name or a robot YAML file
  kin::RobotModel robot;
  kin::CellFrames cell;  ///< base in the part's frame, probe TCP on the flange
  kin::PathSolveOptions solve;
  kin::TimingOptions timing;
};

/// The sections of a job file, each optional, at least one of reconstruct
/// and plan present. Without `mesh:`, the plan runs on the reconstructed
/// mesh; `post:` needs `robot:`.
struct Job {
  std::optional<ReconstructJob> reconstruct;
  std::optional<PlanJob> plan;  ///< `plan:` with `mesh:` and `order:`
  std::optional<RobotJob> robot;
  std::optional<post::PostOptions> post;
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
};

/// Runs the chain and writes every stage's files (mesh.ply, cloud.ply,
/// toolpath.csv, toolpath.json, joints.csv, the robot program) and one
/// report.json (the plan's fields at the top, the other stages under
/// "reconstruct", "robot", "post") into `out_dir`, all or none. Throws like
/// the stages; a program with an unreachable waypoint is InputError.
RunSummary run_job(const Job& job, const std::filesystem::path& out_dir,
                   Progress* progress = nullptr);

}  // namespace nde5d::pipeline
