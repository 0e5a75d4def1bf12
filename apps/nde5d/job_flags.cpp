#include "job_flags.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <iostream>

#include "nde5d/core/error.hpp"

namespace nde5d::cli {

std::vector<pipeline::Override> JobFlags::overrides() const {
  std::vector<pipeline::Override> out;
  for (const auto& [path, value] : fields)
    if (!value.empty()) out.push_back({path, value});
  for (const std::string& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw OptionError("--set", "expected path=value, got '" + s + "'");
    out.push_back({s.substr(0, eq), s.substr(eq + 1)});
  }
  return out;
}

std::optional<std::filesystem::path> JobFlags::job_file() const {
  return job.empty() ? std::nullopt : std::optional<std::filesystem::path>(job);
}

void add_job_flags(CLI::App& cmd, const std::shared_ptr<JobFlags>& flags,
                   std::span<const FieldFlag> fields, bool has_job) {
  if (has_job)
    cmd.add_option("--job", flags->job, "Job file (YAML); flags override its fields")
        ->check(CLI::ExistingFile);
  cmd.add_option("--out", flags->out, "Output folder")->required();
  flags->fields.resize(fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    const FieldFlag& f = fields[i];
    flags->fields[i].first = f.path;
    const std::string help = std::string(f.help) + " (job: " + f.path + ")";
    if (f.kind == FieldFlag::toggle) {
      cmd.add_flag_callback(
          f.flag, [flags, i] { flags->fields[i].second = "true"; }, help);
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

std::unique_ptr<Progress> terminal_progress() {
  if (!::isatty(STDERR_FILENO) || !spdlog::should_log(spdlog::level::info)) return nullptr;
  return std::make_unique<TerminalProgress>(std::cerr);
}

}  // namespace nde5d::cli
