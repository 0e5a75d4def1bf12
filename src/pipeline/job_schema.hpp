#pragma once
// Private to pipeline: the job file's sections as schemas, built from the
// modules' own tables (nde5d/<module>/options_schema.hpp), and the two
// edges of the option tree: the Value a job decodes from, and the JSON
// report.json echoes it as.

#include <nlohmann/json.hpp>

#include "nde5d/core/schema.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/nde_stage.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"

namespace nde5d::pipeline {

/// `mesh:` and each entry of `obstacles:`.
const schema::Schema<MeshSource>& mesh_source_schema();
/// `obstacles:`, a list of meshes (none when the job has no such section).
std::vector<MeshSource> decode_obstacles(const Value& root, const schema::Context& ctx);
Value encode_obstacles(const std::vector<MeshSource>& obstacles);
/// `plan:`: PlanOptions and the row order.
const schema::Schema<PlanJob>& plan_section_schema();
/// `order:`: OrderOptions and, for `nde5d order`, the toolpath.
const schema::Schema<OrderJob>& order_section_schema();
/// `output:`: the toolpath files beside toolpath.npy.
const schema::Schema<ToolpathFiles>& output_section_schema();
/// `motion:`: link and LinkOptions.
const schema::Schema<MotionJob>& motion_section_schema();
/// `robot:`: the model, the cell's frames, path solving and timing.
const schema::Schema<RobotJob>& robot_section_schema();
/// `post:`.
const schema::Schema<post::PostOptions>& post_section_schema();
/// `fuse:` (nde5d fuse).
const schema::Schema<FuseJob>& fuse_section_schema();
/// `simulate:` (nde5d simulate).
const schema::Schema<nde::SimulateOptions>& simulate_section_schema();
/// `reconstruct:`.
const schema::Schema<ReconstructJob>& reconstruct_section_schema();

/// Every section as the job file writes it, for report.json's `options`:
/// saved as YAML, it is a job that reproduces the run.
Value encode_job(const Job& job);
Value encode_plan_job(const PlanJob& job);

/// The option tree as JSON: typed numbers and booleans, text as strings.
nlohmann::json to_json(const Value& v);

}  // namespace nde5d::pipeline
