#include "nde5d/io/staged_output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <stdexcept>
#include <system_error>

#include "atomic_write.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/toolpath_io.hpp"

namespace nde5d::io {

namespace fs = std::filesystem;

namespace {

// Staging and aside folders sit beside the output folder (one file system,
// so renames are atomic) and carry the writer's pid, so a later run knows a
// dead run's leftovers from a live one's.
const char* const kStaging = ".tmp-";
const char* const kAside = ".aside-";

std::string sibling(const fs::path& dir, const char* kind) {
  std::random_device rd;
  return dir.filename().string() + kind + std::to_string(::getpid()) + "-" + std::to_string(rd());
}

fs::path parent_of(const fs::path& dir) {
  return dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
}

// The pid in "<name><kind><pid>-<random>", or -1.
long pid_in(const std::string& file, const std::string& prefix) {
  if (!file.starts_with(prefix)) return -1;
  const std::string rest = file.substr(prefix.size());
  const size_t dash = rest.find('-');
  if (dash == 0 || dash == std::string::npos) return -1;
  try {
    return std::stol(rest.substr(0, dash));
  } catch (const std::exception&) {
    return -1;
  }
}

bool is_alive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

void sync_path(const fs::path& p, bool is_dir) {
  const int fd = ::open(p.c_str(), O_RDONLY | (is_dir ? O_DIRECTORY : 0) | O_CLOEXEC);
  if (fd < 0)
    throw FileError(p.string(), std::string("cannot open to sync: ") + std::strerror(errno));
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) throw FileError(p.string(), std::string("cannot sync: ") + std::strerror(errno));
}

// `from` (a file, folder or link of the user's) appears at `to` too: hard
// links where the file system allows, so nothing is copied and the user's
// files are the same files; copies elsewhere.
void link_tree(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  const fs::file_status s = fs::symlink_status(from, ec);
  if (ec) throw FileError(from.string(), "cannot carry over: " + ec.message());
  if (fs::is_symlink(s)) {
    fs::copy_symlink(from, to, ec);
  } else if (fs::is_directory(s)) {
    fs::create_directory(to, ec);
    if (!ec)
      for (const fs::directory_entry& e : fs::directory_iterator(from))
        link_tree(e.path(), to / e.path().filename());
  } else {
    fs::create_hard_link(from, to, ec);
    if (ec) fs::copy_file(from, to, ec);
  }
  if (ec) throw FileError(from.string(), "cannot carry over into the new outputs: " + ec.message());
}

// Leftovers of runs into `dir` that were killed: staging folders (staged
// files and links to the user's) are removed; an output folder put aside
// by the two-rename fallback goes back when `dir` is missing.
void recover(const fs::path& dir) {
  const fs::path parent = parent_of(dir);
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return;
  const std::string name = dir.filename().string();
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const std::string file = e.path().filename().string();
    if (const long pid = pid_in(file, name + kStaging); pid >= 0 && !is_alive(pid)) {
      fs::remove_all(e.path(), ec);
    } else if (const long apid = pid_in(file, name + kAside); apid >= 0 && !is_alive(apid)) {
      if (!fs::exists(dir)) {
        fs::rename(e.path(), dir, ec);
      } else {
        fs::remove_all(e.path(), ec);  // the new folder made it into place
      }
    }
  }
}

}  // namespace

std::optional<std::vector<std::string>> read_manifest(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "report.json", ec)) return std::nullopt;
  try {
    const nlohmann::json r = nlohmann::json::parse(read_text_file(dir / "report.json"));
    if (!r.is_object() || !r.contains("manifest") || !r["manifest"].is_array()) return std::nullopt;
    std::vector<std::string> names;
    for (const nlohmann::json& n : r["manifest"]) {
      if (!n.is_string()) return std::nullopt;
      names.push_back(n.get<std::string>());
    }
    return names;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void check_output_folder(const fs::path& dir, bool force) {
  recover(dir);
  std::error_code ec;
  const fs::file_status s = fs::status(dir, ec);
  if (!fs::exists(s)) return;
  if (!fs::is_directory(s)) throw FileError(dir.string(), "is not a folder");
  if (force || fs::is_empty(dir, ec) || read_manifest(dir)) return;
  throw FileError(dir.string(),
                  "is not empty and holds no nde5d outputs (no manifest in report.json): "
                  "choose another --out, or pass --force to write beside its files");
}

StagedOutput::StagedOutput(fs::path dir, OutputMode mode) : dir_(std::move(dir)), mode_(mode) {
  // "out/" is "out"; ".", ".." and "a/.." are named by their absolute path,
  // so the staging folder lands beside the folder, not inside it.
  const std::string last = dir_.filename().string();
  if (last.empty() || last == "." || last == "..") {
    std::error_code ec;
    fs::path whole = fs::absolute(dir_, ec).lexically_normal();
    if (whole.filename().empty()) whole = whole.parent_path();
    dir_ = whole;
  }
  staging_ = parent_of(dir_) / sibling(dir_, kStaging);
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

std::vector<std::string> StagedOutput::manifest(const std::string& report) const {
  std::set<std::string> names(names_.begin(), names_.end());
  names.insert(report);
  if (mode_ == OutputMode::add)
    if (const auto previous = read_manifest(dir_)) names.insert(previous->begin(), previous->end());
  return {names.begin(), names.end()};
}

void StagedOutput::commit() {
  create_staging();
  recover(dir_);
  std::error_code ec;
  const bool exists = fs::exists(dir_, ec);
  if (exists && !fs::is_directory(dir_, ec)) throw FileError(dir_.string(), "is not a folder");
  const std::optional<std::vector<std::string>> previous =
      exists ? read_manifest(dir_) : std::nullopt;
  const std::set<std::string> ours = previous
                                         ? std::set<std::string>(previous->begin(), previous->end())
                                         : std::set<std::string>{};
  const std::set<std::string> staged(names_.begin(), names_.end());
  // Scratch files are not outputs: the folder that takes dir_'s place holds none.
  for (const fs::directory_entry& e : fs::directory_iterator(staging_))
    if (staged.count(e.path().filename().string()) == 0) fs::remove_all(e.path(), ec);

  // What stays: the user's entries, and in add mode the outputs not staged again.
  if (exists) {
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      const bool is_ours = ours.count(name) > 0;
      if (staged.count(name) > 0) {
        if (!is_ours && previous)
          throw FileError(e.path().string(),
                          "is not one of nde5d's outputs (report.json's manifest does not list "
                          "it) and this run writes a file of that name: move it, then run again");
        continue;
      }
      if (is_ours && mode_ == OutputMode::replace) continue;  // the previous run's: gone
      link_tree(e.path(), staging_ / name);
    }
  }
  for (const std::string& name : names_) sync_path(staging_ / name, false);
  sync_path(staging_, true);

  // The exchange: `dir_` is the old folder until this call and the new one after.
  fs::path old;
  if (!exists) {
    fs::rename(staging_, dir_, ec);
    if (ec) throw FileError(dir_.string(), "cannot move the outputs into place: " + ec.message());
  } else if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) ==
             0) {
    old = staging_;
  } else if (errno == EINVAL || errno == ENOSYS || errno == ENOTSUP) {
    // A file system without the exchange: two renames, the old folder kept
    // aside until the new one is in place (check_output_folder puts it back).
    old = parent_of(dir_) / sibling(dir_, kAside);
    fs::rename(dir_, old, ec);
    if (!ec) fs::rename(staging_, dir_, ec);
    if (ec) {
      std::error_code back;
      if (!fs::exists(dir_)) fs::rename(old, dir_, back);
      throw FileError(dir_.string(), "cannot move the outputs into place: " + ec.message());
    }
  } else {
    throw FileError(dir_.string(),
                    std::string("cannot move the outputs into place: ") + std::strerror(errno));
  }
  committed_ = true;
  sync_path(parent_of(dir_), true);
  if (old.empty()) return;
  // A process working in the output folder (`--out .`) follows it to the new one.
  if (fs::equivalent(fs::current_path(ec), old, ec)) fs::current_path(dir_, ec);
  // Files the user put in the folder while this run worked are moved over;
  // then the previous folder (its outputs, and links to the user's files) goes.
  for (const fs::directory_entry& e : fs::directory_iterator(old, ec)) {
    const std::string name = e.path().filename().string();
    if (ours.count(name) == 0 && staged.count(name) == 0 && !fs::exists(dir_ / name))
      fs::rename(e.path(), dir_ / name, ec);
  }
  fs::remove_all(old, ec);
}

}  // namespace nde5d::io
