#pragma once
// Flags that are job-file fields: each one becomes a dotted override of the
// job tree, so `--standoff 5mm` and `plan: {standoff: 5 mm}` are one thing.

#include <CLI/CLI.hpp>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/pipeline/job.hpp"

namespace nde5d::cli {

struct FieldFlag {
  const char* flag;                        ///< "--standoff"
  const char* path;                        ///< "plan.standoff"
  enum Kind { value, list, toggle } kind;  ///< list: "1,2" -> [1,2]; toggle: no value, sets true
  const char* help;
};

struct JobFlags {
  std::string job;                                          ///< --job FILE (may be empty)
  std::string out;                                          ///< --out DIR
  std::vector<std::pair<std::string, std::string>> fields;  ///< path, value ("" = not given)
  std::vector<std::string> sets;                            ///< --set path=value

  /// The overrides in the order the job decoder applies them. Throws OptionError.
  [[nodiscard]] std::vector<pipeline::Override> overrides() const;
  [[nodiscard]] std::optional<std::filesystem::path> job_file() const;
};

/// A progress display on stderr when stderr is a terminal and messages are
/// not silenced (--quiet); nullptr otherwise (pipes, files, CI logs).
std::unique_ptr<Progress> terminal_progress();

/// Adds --job (unless `has_job` is false), --out, every field flag and --set to `cmd`.
void add_job_flags(CLI::App& cmd, const std::shared_ptr<JobFlags>& flags,
                   std::span<const FieldFlag> fields, bool has_job = true);

}  // namespace nde5d::cli
