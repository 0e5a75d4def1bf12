#pragma once
// `nde5d plan`: mesh in, ordered surface toolpath and report out.

#include <filesystem>
#include <string>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/pipeline/job.hpp"

namespace nde5d::pipeline {

struct PlanSummary {
  Toolpath path;
  PathLength length;
  long rays = 0;
  long hits = 0;
  long misses = 0;
  long back_faces = 0;
  bool is_linked = false;   ///< linking moves were added (motion: section)
  bool is_checked = false;  ///< the path was certified (it has a part mesh)
  size_t violations = 0;    ///< of the certificate
  /// Share of the region the readings cover (measured with a mesh of the part).
  std::optional<double> coverage;
  std::optional<double> min_coverage;  ///< plan.coverage.min_coverage
  std::vector<std::string> warnings;   ///< report.json's, for the command to print
  /// The job asked for min_coverage and the plan does not reach it (exit 3).
  [[nodiscard]] bool is_coverage_short() const {
    return coverage && min_coverage && *coverage < *min_coverage;
  }
};

/// Reads the mesh (if the job has one), plans, orders, links and certifies,
/// and writes the toolpath files of `job.files` (toolpath.npy, toolpath.csv
/// for a path a person opens), `certificate.json` (with a mesh),
/// `coverage.ply` (with a mesh) and `report.json` into `out_dir`, all or
/// none (io::StagedOutput), reporting each stage (load, bvh, raycast, order,
/// write) to `progress`. Throws FileError / OptionError for bad input.
PlanSummary run_plan(const PlanJob& job, const std::filesystem::path& out_dir,
                     Progress* progress = nullptr);

}  // namespace nde5d::pipeline
