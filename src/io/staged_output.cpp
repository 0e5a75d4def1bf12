#include "nde5d/io/staged_output.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <system_error>

#include "atomic_write.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d::io {

namespace fs = std::filesystem;

StagedOutput::StagedOutput(fs::path dir) : dir_(std::move(dir)) {
  std::random_device rd;
  staging_ = dir_.parent_path() / (dir_.filename().string() + ".tmp-" + std::to_string(rd()));
  if (dir_.filename().empty()) staging_ = dir_ / (".staging.tmp-" + std::to_string(rd()));
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
}

void StagedOutput::create_staging() {
  std::error_code ec;
  fs::create_directories(staging_, ec);
  if (ec) throw FileError(staging_.string(), "cannot create directory: " + ec.message());
}

fs::path StagedOutput::stage_path(const std::string& name) {
  create_staging();
  names_.push_back(name);
  return staging_ / name;
}

fs::path StagedOutput::staged(const std::string& name) const {
  if (std::find(names_.begin(), names_.end(), name) == names_.end())
    throw std::logic_error("nothing staged as " + name);
  return staging_ / name;
}

fs::path StagedOutput::scratch_path(const std::string& name) {
  create_staging();
  return staging_ / (".scratch-" + name);
}

void StagedOutput::stage(const std::string& name, const std::string& content) {
  create_staging();
  try {
    write_file_atomically(staging_ / name, content);
  } catch (const FileError&) {
    // The staging folder is ours; the user knows the file by its final name.
    throw FileError((dir_ / name).string(), "cannot write");
  }
  names_.push_back(name);
}

void StagedOutput::commit() {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw FileError(dir_.string(), "cannot create output directory: " + ec.message());
  for (const std::string& name : names_) {
    fs::rename(staging_ / name, dir_ / name, ec);
    if (ec) throw FileError((dir_ / name).string(), "cannot move into place: " + ec.message());
  }
  fs::remove_all(staging_, ec);
  committed_ = true;
}

}  // namespace nde5d::io
