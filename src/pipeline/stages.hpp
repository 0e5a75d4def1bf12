#pragma once
// Private to pipeline: each stage as a computation that adds its part to a
// report, separate from writing files, so `nde5d plan`, `nde5d reconstruct`
// and `nde5d run` (the whole chain into one folder) share one code path.

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>

#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/motion/arm.hpp"
#include "nde5d/motion/cell.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/motion/safety.hpp"
#include "nde5d/order/cost.hpp"
#include "nde5d/pipeline/plan_stage.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"
#include "nde5d/post/program.hpp"
#include "report.hpp"

namespace nde5d::pipeline {

/// Builds the organizer's time weight over a path (from a robot model).
using TimeWeight = std::function<order::Cost::Function(const Toolpath&)>;

struct PlanOutcome {
  PlanSummary summary;
  std::string certificate_json;  ///< the path's certificate (empty without a mesh)
  /// For coverage.ply, written when staged (a 10M-face region is 630 MB):
  /// the part and each face's covered share (< 0 outside the region).
  std::optional<Mesh> coverage_part;
  std::vector<float> face_coverage;
};

/// Plans on `mesh` (or the job's mesh file when not given), orders rows,
/// organizes, links (with a motion: section) and, with `certify`, certifies
/// the path as straight moves of the probe against the part and the
/// obstacles, adding counts, lengths, the order's candidates, the linking
/// moves and the certificate's summary to `report`. (With a robot, the run
/// certifies the commanded motion after solving instead, and so without
/// `certify` a transit no Cartesian alternative clears is left to the
/// solve's joint-space planner: LinkOptions::defer_blocked_transits.)
PlanOutcome plan_part(const PlanJob& job, std::optional<Mesh> mesh, const TimeWeight& time_weight,
                      Timings& timings, nlohmann::json& report, bool certify = true);

/// plan_part on the part of a cell already built, whose scene the planner
/// casts on: planned, rows ordered and coverage measured (neither organized,
/// linked nor certified).
PlanOutcome plan_in_cell(const PlanJob& job, const motion::Cell& cell, Timings& timings,
                         nlohmann::json& report);

/// Links the path around the cell, adding report.json's `link` (and a
/// warning for waypoints the probe does not fit at) to `report`.
Toolpath link_rows(const Toolpath& path, const motion::Cell& cell, const motion::LinkOptions& link,
                   nlohmann::json& report);

/// Whether an approach numbers faces of the mesh file (so read_mesh must
/// keep MeshReport::face_in_file).
bool needs_face_origins(const plan::PlanOptions& options);

/// Sets each approach's face_mask from its faces (listed or in a file,
/// numbered as the file's triangles; `read` is the mesh file's report, null
/// for a reconstructed mesh) or its region mesh (read here). Throws
/// InputError naming the field, file or line: a face past the file's last,
/// a bad faces file, a region mesh no face of the part lies near.
void resolve_face_regions(plan::PlanOptions& options, const Mesh& part, const io::MeshReport* read);

/// The part and the job's obstacles (read), each with its scene.
motion::Cell part_cell(const PlanJob& job, Mesh part, Timings& timings,
                       std::optional<raycast::Scene> part_scene = std::nullopt);

/// A certificate of the job's path: certificate.json's text into
/// `outcome`, its verdict into the summary, its summary (without the
/// violations) into report.json's `certificate`.
void record_certificate(const motion::Certificate& certificate, const PlanJob& job,
                        PlanOutcome& outcome, nlohmann::json& report);

/// The safety rules the job's path is certified with: motion.* or, without
/// a motion: section, the default probe at plan.standoff.
motion::SafetyOptions safety_of(const PlanJob& job);

/// toolpath.npy, with toolpath.csv and toolpath.json as `files` asks,
/// certificate.json (when `with_certificate` and there is one) and
/// coverage.ply (when there is one).
void stage_toolpath(io::StagedOutput& out, const PlanOutcome& planned, const ToolpathFiles& files,
                    bool with_certificate = true);

/// Stages the toolpath files `files.names` gives (toolpath.npy always).
void stage_toolpath_files(io::StagedOutput& out, const Toolpath& path, const ToolpathFiles& files);

struct ReconstructOutcome {
  ReconstructSummary summary;
  PointCloud cloud;  ///< cleaned and merged, world frame
};

/// The reconstruction chain, adding per-view and per-step counts to `report`.
ReconstructOutcome reconstruct_part(const ReconstructJob& job, Timings& timings,
                                    nlohmann::json& report);

/// mesh.ply and cloud.ply.
void stage_reconstruction(io::StagedOutput& out, const ReconstructOutcome& r);

/// The robot program of a solved path, in the cell's user and tool frames.
/// Throws InputError naming the first unreachable waypoint.
post::ProgramFiles write_robot_program(const Toolpath& path, const kin::PathSolution& solution,
                                       const RobotJob& robot, post::PostOptions options);

/// The arm the certificate checks: the collision_urdf's meshes, or capsules
/// from the kinematics. Throws OptionError naming robot.collision_urdf (a
/// chain that is not the model's) or robot.allowed_collisions (an unknown
/// link), FileError for a mesh that cannot be read.
motion::ArmModel certified_arm(const RobotJob& robot, const motion::ProbeModel& probe);

/// What the program will command along the solved path: the arm standing in
/// the cell (capsules from its kinematics), the joints, and post's motion
/// table with the zones its format allows.
motion::CommandedPath commanded_path(const RobotJob& robot, const post::PostOptions& post,
                                     const Toolpath& path, const kin::PathSolution& solution,
                                     const motion::SafetyOptions& safety);

/// report.json's `post`: format, program name, files.
nlohmann::json program_report(const post::PostOptions& options, const post::ProgramFiles& files);

/// Writes into `out_dir` the files `stage` adds and then report.json with
/// the timings (the "write" stage included): all of them or none.
void write_outputs(const std::filesystem::path& out_dir, nlohmann::json& report, Timings& timings,
                   const std::function<void(io::StagedOutput&)>& stage);

}  // namespace nde5d::pipeline
