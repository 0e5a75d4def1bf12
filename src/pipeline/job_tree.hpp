#pragma once
// Private to pipeline: the job file as an option tree, shared by every
// command's loader.

#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include "nde5d/core/schema.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/run_stage.hpp"

namespace nde5d::pipeline {

/// The job file's tree (an empty map without one) with the overrides
/// applied, and the folder its relative paths resolve against. Callers take
/// references to its parts rather than a structured binding: clang before 16
/// cannot capture a binding in the decoder lambdas, and the sanitizer, fuzz
/// and clang-tidy runs use Debian 12's clang 14.
struct JobTree {
  Value root;
  schema::Context ctx;
};

/// Reads the job file and applies the overrides. Unknown sections are
/// refused. Throws FileError for a missing or malformed file.
JobTree load_tree(const std::optional<std::filesystem::path>& job_file,
                  const std::vector<Override>& overrides);

/// Runs a decoder, naming the job file in any option error it raises.
template <typename F>
auto decode_naming_file(const std::optional<std::filesystem::path>& job_file, F&& decoder) {
  try {
    return decoder();
  } catch (const OptionError& e) {
    if (!job_file || !e.file().empty()) throw;
    throw e.in_file(job_file->string());
  }
}

/// The `toolpath:` input of check, solve and post (required), resolved
/// against the job's folder.
std::filesystem::path decode_toolpath(const Value& root, const schema::Context& ctx);

/// Loads the robot model the section names (a preset or a file): the first
/// input file a robot job reads, after every option is checked.
void load_robot_model(RobotJob& job);

}  // namespace nde5d::pipeline
