#pragma once
// `nde5d solve` and `nde5d post`: a toolpath already planned, the job's
// robot: section (and post:), and the same solve `nde5d run` does.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/run_stage.hpp"

namespace nde5d::pipeline {

/// The sections `nde5d solve` and `nde5d post` read.
struct RobotPathJob {
  std::filesystem::path toolpath;  ///< `toolpath:`, the toolpath (.npy or .csv) to solve
  RobotJob robot;                  ///< `robot:` (its model loaded)
  post::PostOptions post;          ///< `post:` (nde5d post only)
};

/// Reads `toolpath:` and `robot:` (other sections are ignored, so one job
/// file serves every command) and loads the robot model once every option
/// has been checked. Throws like load_plan_job; `toolpath` and
/// `robot.model` are required.
RobotPathJob load_solve_job(const std::optional<std::filesystem::path>& job_file,
                            const std::vector<Override>& overrides);

/// The same with `post:` too.
RobotPathJob load_post_job(const std::optional<std::filesystem::path>& job_file,
                           const std::vector<Override>& overrides);

struct RobotPathSummary {
  std::string robot;  ///< the model's name
  size_t waypoints = 0;
  size_t unreachable = 0;
  size_t unreachable_surface = 0;
  size_t tool_z_turned = 0;
  size_t near_singular = 0;
  size_t near_limit = 0;
  double scan_time_s = 0.0, scan_s = 0.0, move_s = 0.0;
  std::vector<std::string> files;  ///< what was written, report.json last
};

/// Solves the toolpath (one configuration per segment) and writes
/// joints.csv, solve.json and report.json into `out_dir`, all or none.
/// Throws FileError for a bad toolpath file.
RobotPathSummary run_solve(const RobotPathJob& job, const std::filesystem::path& out_dir,
                           Progress* progress = nullptr);

/// Solves the toolpath with the job's robot options, as run_solve does, and
/// writes the program's files and report.json, all or none. A waypoint the
/// robot cannot reach is InputError naming it, and nothing is written.
RobotPathSummary run_post(const RobotPathJob& job, const std::filesystem::path& out_dir,
                          Progress* progress = nullptr);

}  // namespace nde5d::pipeline
