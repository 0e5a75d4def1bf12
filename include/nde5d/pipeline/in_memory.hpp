#pragma once
// The stages on values in memory (docs/python.md): what a program that holds
// the mesh and the path itself calls, the Python module first.
//
// Options are one job-file section's, given as YAML or JSON text and decoded
// by that section's schema, so an option means here what it means in a job
// file and a bad one is the same OptionError naming the dotted field. Each
// stage is the computation its command runs between reading its inputs and
// writing its files, so its result is the command's; reports are
// report.json's fields for the stage, as JSON text.

#include <optional>
#include <string>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/progress.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/timing.hpp"
#include "nde5d/motion/cell.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/pipeline/robot_job.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::pipeline {

// ---- one section's options ------------------------------------------------
// `text` is a YAML or JSON mapping ("" is all defaults).

/// `plan:` alone, for a plan on a mesh in memory (`has_mesh`; approaches'
/// `faces` number its triangles) or on gantry approaches only.
PlanJob plan_section(const std::string& text, bool has_mesh);
/// `order:` (its `toolpath` key is `nde5d order`'s input and is refused).
order::OrderOptions order_section(const std::string& text);
/// `motion:`, with the plan's standoff (plan.standoff, not a motion key).
MotionJob motion_section(const std::string& text, double standoff_m);
/// `robot:`, its model loaded: FileError for a model file that cannot be read.
RobotJob robot_section(const std::string& text);
/// `post:`.
post::PostOptions post_section(const std::string& text);
/// `reconstruct:` (`capture` is required, as in a job file).
ReconstructJob reconstruct_section(const std::string& text);

// ---- the stages -------------------------------------------------------------
// Each reports its steps to `progress` (the CLI's progress lines).

struct PathResult {
  Toolpath path;
  std::string report;  ///< JSON: report.json's fields for the stage
};

/// `nde5d plan` on `mesh` (none: gantry approaches only): the grid planned,
/// its rows in plan.order, and its coverage of the part measured; neither
/// organized, linked nor certified (order_path, link_path, check_motion).
PathResult plan_path(const PlanJob& job, std::optional<Mesh> mesh, Progress* progress = nullptr);

/// The same on the part of a cell already built (its scene is the
/// planner's too): one scene for the plan, the linker and the certificate.
PathResult plan_path(const PlanJob& job, const motion::Cell& cell, Progress* progress = nullptr);

/// `nde5d order`'s organizer. order.weight: time needs a robot to time the
/// moves, which only `nde5d run` has, and is refused as there.
PathResult order_path(Toolpath path, const order::OrderOptions& options,
                      Progress* progress = nullptr);

/// The linker of a job's motion: section: home, lead, retract and transit
/// moves around the cell's part and obstacles.
PathResult link_path(const Toolpath& path, const motion::Cell& cell,
                     const motion::LinkOptions& link, Progress* progress = nullptr);

struct CheckResult {
  motion::Certificate certificate;
  std::string json;  ///< certificate.json's text
};

/// `nde5d check`: the path as straight moves of the probe or, with a robot,
/// the motion its program commands (`post` as the job's post: section,
/// post's defaults without one), the arm included. `solution` is the path's
/// joints (as joints.csv gives them); without one the path is solved here.
CheckResult check_motion(const Toolpath& path, const motion::Cell& cell,
                         const motion::SafetyOptions& safety, const RobotJob* robot = nullptr,
                         const post::PostOptions* post = nullptr,
                         const kin::PathSolution* solution = nullptr, Progress* progress = nullptr);

struct SolveResult {
  kin::PathSolution solution;
  kin::ScanTime time;
  std::string solve_json;  ///< solve.json's text
  std::string joints_csv;  ///< joints.csv's text
};

/// `nde5d solve`: one configuration per segment, and the scan time.
SolveResult solve_robot_path(const Toolpath& path, const RobotJob& robot,
                             Progress* progress = nullptr);

/// `nde5d post`: the program's files, from `solution` or (without one) the
/// path solved as `nde5d post` solves it. Throws InputError naming the
/// first unreachable waypoint.
post::ProgramFiles post_program(const Toolpath& path, const RobotJob& robot,
                                const post::PostOptions& post,
                                const kin::PathSolution* solution = nullptr,
                                Progress* progress = nullptr);

struct ReconstructResult {
  Mesh mesh;
  PointCloud cloud;    ///< cleaned and merged, world frame
  std::string report;  ///< JSON
};

/// `nde5d reconstruct` of the job's capture folder.
ReconstructResult reconstruct_capture(const ReconstructJob& job, Progress* progress = nullptr);

}  // namespace nde5d::pipeline
