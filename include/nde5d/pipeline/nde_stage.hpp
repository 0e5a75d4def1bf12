#pragma once
// `nde5d fuse` and `nde5d simulate` (docs/nde.md): the logs of a scan into
// the NDE image, and logs of a simulated scan of known defects.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/fuse.hpp"
#include "nde5d/nde/image.hpp"
#include "nde5d/nde/simulate.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/robot_job.hpp"

namespace nde5d::pipeline {

/// The sections `nde5d fuse` reads: `mesh:`, `fuse:`, and optionally
/// `toolpath:` (segments, rows, C-scans, transit moves, the estimated
/// clock offset) and `robot:` (for a joint log).
/// `fuse.ascans`: waveforms, their time stamps, and the gates that turn
/// them into readings.
struct AScanInput {
  std::filesystem::path data;   ///< .npy, readings x samples
  std::filesystem::path times;  ///< CSV with a t column, or .npy
  nde::AScanSetup setup;
};

struct FuseJob {
  MeshSource mesh;
  std::filesystem::path poses;                    ///< fuse.poses
  std::optional<std::filesystem::path> readings;  ///< fuse.readings, or:
  std::optional<AScanInput> ascans;               ///< fuse.ascans
  std::optional<std::filesystem::path> toolpath;
  nde::FuseOptions fuse;
  double footprint_m = 0.002;  ///< fuse.footprint: the probe's footprint radius on the surface
  nde::Normalization normalization;
  std::optional<RobotJob> robot;
};

/// Reads the sections (others are ignored) and checks every option before a
/// file is opened. Throws like load_plan_job; `mesh.path`, `fuse.poses` and
/// one of `fuse.readings` and `fuse.ascans` are required.
FuseJob load_fuse_job(const std::optional<std::filesystem::path>& job_file,
                      const std::vector<Override>& overrides);

struct FuseSummary {
  size_t readings_in = 0, imaged = 0, set_aside = 0;
  std::map<std::string, size_t> set_aside_by_reason;  ///< the nonzero ones
  nde::ClockOffset clock;
  nde::ValueRange range;
  size_t cscans = 0;
  std::vector<std::string> files;
};

/// Fuses the logs and writes nde_points.ply, nde_mesh.ply, the C-scans
/// (cscan.png and cscan.npy, or cscan_<segment>.* for several segments; only
/// with a toolpath) and report.json, all or none. Throws FileError for a
/// bad input file, InputError for logs that cannot be fused.
FuseSummary run_fuse(const FuseJob& job, const std::filesystem::path& out_dir,
                     Progress* progress = nullptr);

/// The sections `nde5d simulate` reads: `mesh:`, `toolpath:` and `simulate:`.
struct SimulateJob {
  MeshSource mesh;
  std::filesystem::path toolpath;
  nde::SimulateOptions options;
  /// Set: moves are timed by the robot's kinematics (rows at scan_speed
  /// unless a joint limits them, the rest synchronised joint moves).
  std::optional<RobotJob> robot;
};

SimulateJob load_simulate_job(const std::optional<std::filesystem::path>& job_file,
                              const std::vector<Override>& overrides);

struct SimulateSummary {
  size_t poses = 0, readings = 0, defects = 0;
  double duration_s = 0.0;
  std::vector<std::string> files;
};

/// Simulates the scan and writes poses.csv, readings.csv, truth.json and
/// report.json, all or none.
SimulateSummary run_simulate(const SimulateJob& job, const std::filesystem::path& out_dir,
                             Progress* progress = nullptr);

}  // namespace nde5d::pipeline
