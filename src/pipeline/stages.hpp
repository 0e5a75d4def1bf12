#pragma once
// Private to pipeline: each stage as a computation that adds its part to a
// report, separate from writing files, so `nde5d plan`, `nde5d reconstruct`
// and `nde5d run` (the whole chain into one folder) share one code path.

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>

#include "nde5d/io/staged_output.hpp"
#include "nde5d/order/cost.hpp"
#include "nde5d/pipeline/plan_stage.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "report.hpp"

namespace nde5d::pipeline {

/// Builds the organizer's time weight over a path (from a robot model).
using TimeWeight = std::function<order::Cost::Function(const Toolpath&)>;

struct PlanOutcome {
  PlanSummary summary;
  std::optional<Mesh> mesh;  ///< the part planned on (absent for gantry-only jobs)
};

/// Plans on `mesh` (or the job's mesh file when not given), orders rows and
/// organizes, adding counts, lengths and the order's candidates to `report`.
PlanOutcome plan_part(const PlanJob& job, std::optional<Mesh> mesh, const TimeWeight& time_weight,
                      Timings& timings, nlohmann::json& report);

/// toolpath.csv and toolpath.json.
void stage_toolpath(io::StagedOutput& out, const Toolpath& path);

struct ReconstructOutcome {
  ReconstructSummary summary;
  PointCloud cloud;  ///< cleaned and merged, world frame
};

/// The reconstruction chain, adding per-view and per-step counts to `report`.
ReconstructOutcome reconstruct_part(const ReconstructJob& job, Timings& timings,
                                    nlohmann::json& report);

/// mesh.ply and cloud.ply.
void stage_reconstruction(io::StagedOutput& out, const ReconstructOutcome& r);

}  // namespace nde5d::pipeline
