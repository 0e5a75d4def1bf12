#pragma once
// Private to pipeline: one decoder per job-file section, each in its own
// file, sharing the readers of yaml_fields.hpp.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::pipeline {

/// The `reconstruct:` section; relative paths resolve against `base_dir`.
ReconstructJob decode_reconstruct(const YAML::Node& section, const std::filesystem::path& base_dir);
/// The decoded section in SI units, for report.json.
nlohmann::json to_json(const ReconstructJob& job);

/// The `obstacles:` list of meshes, relative paths against `base_dir`.
std::vector<MeshSource> decode_obstacles(const YAML::Node& section,
                                         const std::filesystem::path& base_dir);

/// The `motion:` section; `standoff_m` is the plan's.
MotionJob decode_motion(const YAML::Node& section, double standoff_m);

/// The `robot:` section: the model (a preset name, or a robot YAML file
/// relative to `base_dir`), the cell's frames, path-solving and timing options.
RobotJob decode_robot(const YAML::Node& section, const std::filesystem::path& base_dir);

/// The `post:` section; the user and tool frames come from `robot:` at run time.
post::PostOptions decode_post(const YAML::Node& section);

}  // namespace nde5d::pipeline
