#pragma once
// "No partial output": a command's files are staged under temporary names and
// renamed into place only when every one of them has been written.

#include <filesystem>
#include <string>
#include <vector>

namespace nde5d::io {

class StagedOutput {
 public:
  /// `dir` is created on commit if it does not exist.
  explicit StagedOutput(std::filesystem::path dir);
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;
  /// Removes every staged file that was not committed.
  ~StagedOutput();

  /// Writes `content` to a temporary file that will become `dir/name`.
  /// Throws FileError if it cannot be written.
  void stage(const std::string& name, const std::string& content);

  /// The path of a file that will become `dir/name`, for the caller to
  /// write itself (an output too large to hold in memory).
  std::filesystem::path stage_path(const std::string& name);

  /// Where the staged `dir/name` is until commit (for a later stage to
  /// read). Throws std::logic_error if nothing was staged under `name`.
  [[nodiscard]] std::filesystem::path staged(const std::string& name) const;
  /// The path of a scratch file in the staging folder: never committed,
  /// removed with it.
  std::filesystem::path scratch_path(const std::string& name);

  /// Renames every staged file into place. Throws FileError on failure.
  void commit();

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path staging_;
  void create_staging();
  std::vector<std::string> names_;
  bool committed_ = false;
};

}  // namespace nde5d::io
