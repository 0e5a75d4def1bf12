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

/// A flag that sets one job-file field; its help, unit and default come
/// from that field's schema.
struct FieldFlag {
  const char* flag;  ///< "--standoff"
  const char* path;  ///< "plan.standoff"
  /// list: "1,2" -> [1,2]; toggle: no value, sets true; toggle_off: sets false.
  enum Kind { value, list, toggle, toggle_off } kind;
};

/// The toolpath, the robot and where it stands, and how its path is solved:
/// the flags `nde5d solve` and `nde5d post` share.
inline constexpr FieldFlag kRobotPathFields[] = {
    {"--toolpath", "toolpath", FieldFlag::value},
    {"--robot", "robot.model", FieldFlag::value},
    {"--base-xyz", "robot.base.xyz", FieldFlag::list},
    {"--base-rpy", "robot.base.rpy", FieldFlag::list},
    {"--tool-xyz", "robot.tool.xyz", FieldFlag::list},
    {"--tool-rpy", "robot.tool.rpy", FieldFlag::list},
    {"--wrist-margin", "robot.wrist_margin", FieldFlag::value},
    {"--joint-margin", "robot.joint_margin", FieldFlag::value},
    {"--tool-z-fixed", "robot.tool_z.free", FieldFlag::toggle_off},
    {"--tool-z-range", "robot.tool_z.range", FieldFlag::value},
    {"--tool-z-step", "robot.tool_z.step", FieldFlag::value},
};

struct JobFlags {
  std::string job;                                          ///< --job FILE (may be empty)
  std::string out;                                          ///< --out DIR
  std::vector<std::pair<std::string, std::string>> fields;  ///< path, value ("" = not given)
  std::vector<std::string> sets;                            ///< --set path=value
  /// The command's own defaults (path, value), used where the job and the
  /// flags leave the field unset.
  std::vector<std::pair<std::string, std::string>> defaults;
  /// Overrides a command builds from flags that are not one field each
  /// (`nde5d check --workspace-box`), applied before --set, and the flag
  /// that set each field (field, flag).
  std::vector<pipeline::Override> extra;
  std::vector<std::pair<std::string, std::string>> extra_flags;
  bool force = false;               ///< --force: write into a folder that is not nde5d's
  std::string max_memory = "80 %";  ///< plan and run --max-memory: refuse jobs estimated above it
  bool no_view = false;             ///< nde5d run --no-view
  std::string report = "md";        ///< nde5d run --report md|html|none
  std::string from;                 ///< nde5d run --from STAGE

  /// Refuses --out before any work (io::check_output_folder): a non-empty
  /// folder holding no nde5d outputs, unless --force. Throws FileError.
  void check_out() const;

  /// The overrides in the order the job decoder applies them. Throws OptionError.
  [[nodiscard]] std::vector<pipeline::Override> overrides() const;
  /// Runs `load`; an OptionError naming a field set by a flag is thrown
  /// again naming the flag the user typed.
  template <typename F>
  auto naming_flags(F&& load) const {
    try {
      return load();
    } catch (const OptionError& e) {
      rename(e);
      throw;
    }
  }
  /// (job-file field, flag) of each field flag, filled by add_job_flags.
  std::vector<std::pair<std::string, std::string>> flag_of_field;
  [[nodiscard]] std::optional<std::filesystem::path> job_file() const;

 private:
  void rename(const OptionError& e) const;
};

/// A progress display on stderr when stderr is a terminal and messages are
/// not silenced (--quiet); nullptr otherwise (pipes, files, CI logs).
std::unique_ptr<Progress> terminal_progress();
/// Every progress event from now on also goes to `file`, one JSON line each
/// (`nde5d --log-json FILE`). Throws FileError if it cannot be opened.
void log_progress_json(const std::string& file);

/// --max-memory, for the commands that estimate their memory (plan, run).
void add_max_memory_flag(CLI::App& cmd, const std::shared_ptr<JobFlags>& flags);

/// Adds --job (unless `has_job` is false), --out (required unless
/// `is_out_required` is false), --force, every field flag and --set to `cmd`.
void add_job_flags(CLI::App& cmd, const std::shared_ptr<JobFlags>& flags,
                   std::span<const FieldFlag> fields, bool has_job = true,
                   bool is_out_required = true);

}  // namespace nde5d::cli
