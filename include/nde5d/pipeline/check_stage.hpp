#pragma once
// `nde5d check`: certifies a toolpath against the part and the obstacles,
// with the probe and rules of the job's motion: section.

#include <filesystem>
#include <optional>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/robot_job.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::pipeline {

/// The sections `nde5d check` reads: `toolpath:`, `mesh:`, `obstacles:`,
/// `motion:` (its safety keys; linking keys are accepted and unused) and
/// `plan.standoff` (other plan keys are ignored).
struct CheckJob {
  std::filesystem::path toolpath;
  MeshSource mesh;
  std::vector<MeshSource> obstacles;
  MotionJob motion;  ///< motion.link.safety is what is checked
  /// `robot:`: the motion the program commands is certified, with the arm
  /// (joint moves in joint space, blends, the links); the post: section's
  /// motion table says how (post's defaults without one).
  std::optional<RobotJob> robot;
  std::optional<post::PostOptions> post;
  /// `joints:` a joints.csv of the path (nde5d solve's); without it the
  /// path is solved here.
  std::optional<std::filesystem::path> joints;
  /// `program_file:` a robot program (instead of `toolpath:`; needs `robot:`
  /// and `post.format`): certified as the file commands it, its targets
  /// and move types read back (post::read_program), the zones from the
  /// motion table. The program's files are the named one and those beside
  /// it that start with its name (Fanuc's NAME_001.LS, KUKA's NAME.dat).
  std::optional<std::filesystem::path> program;
};

/// Throws like load_plan_job; `toolpath` and `mesh.path` are required.
CheckJob load_check_job(const std::optional<std::filesystem::path>& job_file,
                        const std::vector<Override>& overrides);

/// Checks the path. With `out_dir`, writes certificate.json and report.json
/// there, both or neither (also when the path has violations: the caller
/// decides the exit code). Throws FileError for a bad toolpath or mesh.
motion::Certificate run_check(const CheckJob& job,
                              const std::optional<std::filesystem::path>& out_dir,
                              Progress* progress = nullptr);

}  // namespace nde5d::pipeline
