#pragma once
// Private to pipeline: one decoder per job-file section, each in its own
// file, sharing the readers of yaml_fields.hpp.

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "nde5d/pipeline/reconstruct_stage.hpp"

namespace nde5d::pipeline {

/// The `reconstruct:` section; relative paths resolve against `base_dir`.
ReconstructJob decode_reconstruct(const YAML::Node& section, const std::filesystem::path& base_dir);

}  // namespace nde5d::pipeline
