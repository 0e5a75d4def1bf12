#pragma once
// "No partial output, never stale": a command's files are staged in a
// folder beside the output folder, and the staged folder then takes the
// output folder's place in one atomic step (renameat2 RENAME_EXCHANGE), so
// at every instant, a kill included, the folder holds either the previous
// run's complete outputs or this run's. The files the last run wrote are
// listed in report.json's `manifest`; a file nde5d did not write (not in
// the manifest) is carried over untouched (docs/formats.md, "Output folders").

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace nde5d::io {

/// What a commit does with the outputs already in the folder.
enum class OutputMode {
  replace,  ///< they become exactly the staged files (a command's run)
  add,      ///< the staged files join them (nde5d view, the report page)
};

class StagedOutput {
 public:
  /// `dir` is created on commit if it does not exist.
  explicit StagedOutput(std::filesystem::path dir, OutputMode mode = OutputMode::replace);
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;
  /// Removes every staged file that was not committed.
  ~StagedOutput();

  /// Writes `content` to a temporary file that will become `dir/name`.
  /// Throws FileError if it cannot be written.
  void stage(const std::string& name, const std::string& content);

  /// The path of a file that will become `dir/name`, for the caller to
  /// write itself (an output too large to hold in memory); commit syncs it.
  std::filesystem::path stage_path(const std::string& name);

  /// Where the staged `dir/name` is until commit (for a later stage to
  /// read). Throws std::logic_error if nothing was staged under `name`.
  [[nodiscard]] std::filesystem::path staged(const std::string& name) const;
  /// The path of a scratch file in the staging folder: never committed,
  /// removed with it.
  std::filesystem::path scratch_path(const std::string& name);

  /// The folder's outputs once committed, sorted, with `report` (the file
  /// that will hold this list, staged last): the staged names, and in add
  /// mode the previous manifest's too.
  [[nodiscard]] std::vector<std::string> manifest(const std::string& report = "report.json") const;

  /// Makes the folder hold the staged files, every file of the user's (not
  /// in the previous manifest) and, in add mode, the previous outputs not
  /// staged again, in one atomic exchange; then removes the previous folder
  /// (files the user added meanwhile are moved over first). Every staged file
  /// and the folders are synced first. Throws FileError, leaving the
  /// folder as it was, if a staged name is a file of the user's in a folder
  /// that has a manifest (only a folder without one, which the CLI refuses
  /// without --force, has its same-named files replaced), or on an I/O failure.
  void commit();

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path staging_;
  OutputMode mode_;
  std::optional<std::vector<std::string>> previous_;
  void create_staging();
  std::vector<std::string> names_;
  bool committed_ = false;
};

/// The files the last nde5d command wrote into `dir` (report.json's
/// `manifest`), or nullopt when there is no report.json or it has none.
std::optional<std::vector<std::string>> read_manifest(const std::filesystem::path& dir);

/// Refuses an output folder nde5d may not write into: a path that is not
/// a folder, or a non-empty folder with no manifest (not an nde5d output
/// folder, or one of a version before manifests) unless `force`. Throws
/// FileError naming `dir`. Also puts back an output folder a killed commit
/// left renamed aside (only when the exchange had to fall back on two renames).
void check_output_folder(const std::filesystem::path& dir, bool force);

}  // namespace nde5d::io
