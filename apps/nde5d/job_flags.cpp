#include "job_flags.hpp"

#include <fstream>
#include <optional>

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <iostream>

#include "nde5d/core/error.hpp"
#include "nde5d/io/staged_output.hpp"

namespace nde5d::cli {

namespace {

// A file named on the command line is where the user's shell is, not beside
// the job file (whose own relative paths resolve against its folder).
std::string from_here(const std::string& field, const std::string& value) {
  const schema::Doc* doc = pipeline::find_option(field);
  if (!doc || doc->kind != "path" || value.empty()) return value;
  return std::filesystem::absolute(value).string();
}

}  // namespace

std::vector<pipeline::Override> JobFlags::overrides() const {
  std::vector<pipeline::Override> out;
  for (const auto& [path, value] : fields)
    if (!value.empty()) out.push_back({path, from_here(path, value)});
  out.insert(out.end(), extra.begin(), extra.end());
  for (const std::string& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw OptionError("--set", "expected path=value, got '" + s + "'");
    out.push_back({s.substr(0, eq), from_here(s.substr(0, eq), s.substr(eq + 1))});
  }
  for (const auto& [path, value] : defaults) out.push_back({path, value, true});
  return out;
}

void JobFlags::rename(const OptionError& e) const {
  // The flag's field itself, or a part of it (`robot.base.xyz[1]`). A flag
  // overrides the job file, so the value at fault is the flag's: the error
  // names the flag and not the file.
  const auto rename_under = [&](const std::string& field, const std::string& flag) {
    if (e.field() == field || e.field().starts_with(field + "[") ||
        e.field().starts_with(field + "."))
      throw OptionError(flag + e.field().substr(field.size()), e.message());
  };
  for (const auto& entry : flag_of_field) {
    const std::string& field = entry.first;  // captured below: not a binding (clang 14)
    const bool was_given = std::any_of(fields.begin(), fields.end(), [&](const auto& f) {
      return f.first == field && !f.second.empty();
    });
    if (was_given) rename_under(field, entry.second);
  }
  for (const auto& [field, flag] : extra_flags) rename_under(field, flag);
}

std::optional<std::filesystem::path> JobFlags::job_file() const {
  return job.empty() ? std::nullopt : std::optional<std::filesystem::path>(job);
}

namespace {

// The flag's help from its field's schema row: what it means, its kind and default.
std::string flag_help(const FieldFlag& f, const JobFlags& flags) {
  const schema::Doc* doc = pipeline::find_option(f.path);
  NDE5D_ASSERT(doc != nullptr);  // every flag is a job-file field
  if (doc->key != f.path) {      // a part of a pose: --base-xyz, --tool-rpy
    const bool is_xyz = std::string_view(f.path).ends_with(".xyz");
    return doc->help + ": " +
           (is_xyz ? "x,y,z (m, or e.g. '500 mm')"
                   : "roll,pitch,yaw about fixed x, y, z (rad, or e.g. '90 deg'), R = Rz Ry Rx");
  }
  if (f.kind == FieldFlag::toggle_off) return "Not: " + doc->help;
  std::string default_text = doc->default_text;
  for (const auto& [path, value] : flags.defaults)
    if (path == f.path) default_text = value;
  std::string help = doc->help;
  if (help.ends_with(" (required)") && !default_text.empty()) help.resize(help.size() - 11);
  return help + " [" + doc->kind + (default_text.empty() ? "" : ", default " + default_text) + "]";
}

}  // namespace

void JobFlags::check_out() const {
  if (!out.empty()) io::check_output_folder(out, force);
}

void add_max_memory_flag(CLI::App& cmd, const std::shared_ptr<JobFlags>& flags) {
  cmd.add_option("--max-memory", flags->max_memory,
                 "Refuse a job estimated to need more memory: 8 GB, 512 MB, or a % of this "
                 "machine's")
      ->capture_default_str();
}

void add_job_flags(CLI::App& cmd, const std::shared_ptr<JobFlags>& flags,
                   std::span<const FieldFlag> fields, bool has_job, bool is_out_required) {
  if (has_job)
    cmd.add_option("--job", flags->job, "Job file (YAML); flags override its fields")
        ->check(CLI::ExistingFile);
  CLI::Option* out = cmd.add_option("--out", flags->out, "Output folder");
  if (is_out_required) out->required();
  cmd.add_flag("--force", flags->force,
               "Write into --out even if it holds files and no nde5d outputs (they stay)");

  flags->fields.resize(fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    const FieldFlag& f = fields[i];
    flags->fields[i].first = f.path;
    flags->flag_of_field.emplace_back(f.path, f.flag);
    const std::string help = flag_help(f, *flags) + " (job: " + f.path + ")";
    if (f.kind == FieldFlag::toggle || f.kind == FieldFlag::toggle_off) {
      const char* value = f.kind == FieldFlag::toggle ? "true" : "false";
      cmd.add_flag_callback(
          f.flag, [flags, i, value] { flags->fields[i].second = value; }, help);
      continue;
    }
    const bool is_list = f.kind == FieldFlag::list;
    cmd.add_option_function<std::string>(
           f.flag,
           [flags, i, is_list](const std::string& v) {
             // "1,2,3" -> "[1,2,3]" so a list flag reads like the job file's list.
             flags->fields[i].second =
                 is_list && !v.empty() && v.front() != '[' ? "[" + v + "]" : v;
           },
           help)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);  // the last one given wins
  }
  cmd.add_option("--set", flags->sets, "Any job field: --set plan.approaches[1].size=[1,2]");
}

namespace {

std::ofstream progress_log;  // --log-json FILE
std::optional<JsonLinesProgress> json_progress;

// The terminal's bar and the JSON lines, each when wanted.
class CliProgress final : public Progress {
 public:
  CliProgress() {
    if (::isatty(STDERR_FILENO) && spdlog::should_log(spdlog::level::info))
      terminal_.emplace(std::cerr);
  }
  void update(std::string_view step, size_t done, size_t total) override {
    if (terminal_) terminal_->update(step, done, total);
    if (json_progress) json_progress->update(step, done, total);
  }
  [[nodiscard]] bool any() const { return terminal_ || json_progress; }

 private:
  std::optional<TerminalProgress> terminal_;
};

}  // namespace

void log_progress_json(const std::string& file) {
  progress_log.open(file, std::ios::out | std::ios::trunc);
  if (!progress_log) throw FileError(file, "cannot open for writing (--log-json)");
  json_progress.emplace(progress_log);
}

std::unique_ptr<Progress> terminal_progress() {
  auto p = std::make_unique<CliProgress>();
  if (!p->any()) return nullptr;
  return p;
}

}  // namespace nde5d::cli
