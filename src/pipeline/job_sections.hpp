#pragma once
// Private to pipeline: one decoder per job-file section, each in its own
// file, sharing the readers of yaml_fields.hpp.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "nde5d/pipeline/reconstruct_stage.hpp"

namespace nde5d::pipeline {

/// The `reconstruct:` section; relative paths resolve against `base_dir`.
ReconstructJob decode_reconstruct(const YAML::Node& section, const std::filesystem::path& base_dir);
/// The decoded section in SI units, for report.json.
nlohmann::json to_json(const ReconstructJob& job);

}  // namespace nde5d::pipeline
