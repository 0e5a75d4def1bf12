#include <spdlog/spdlog.h>

#include <memory>

#include "commands.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/pipeline/plan_stage.hpp"

namespace nde5d::cli {

namespace {

struct PlanFlags {
  std::string job, out;
  // Each flag is an override of one job-file field; empty means "not given".
  std::vector<std::pair<std::string, std::string>> fields;
  std::vector<std::string> sets;
};

// "1,2,3" -> "[1,2,3]" so a list flag reads like the job file's list.
std::string as_list(const std::string& text) {
  return text.empty() || text.front() == '[' ? text : "[" + text + "]";
}

void run_plan(const PlanFlags& f) {
  std::vector<pipeline::Override> overrides;
  for (const auto& [path, value] : f.fields)
    if (!value.empty()) overrides.push_back({path, value});
  for (const std::string& s : f.sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw OptionError("--set", "expected path=value, got '" + s + "'");
    overrides.push_back({s.substr(0, eq), s.substr(eq + 1)});
  }
  const pipeline::PlanJob job = pipeline::load_plan_job(
      f.job.empty() ? std::nullopt : std::optional<std::filesystem::path>(f.job), overrides);
  const pipeline::PlanSummary s = pipeline::run_plan(job, f.out);
  spdlog::info(
      "{} rays: {} waypoints, {} misses, {} back faces; path {:.6f} m ({:.6f} m on the surface)",
      s.rays, s.path.waypoints.size(), s.misses, s.back_faces, s.length.total_m(),
      s.length.surface_m);
  spdlog::info("wrote {}/toolpath.csv, toolpath.json, report.json", f.out);
}

}  // namespace

void add_plan_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<PlanFlags>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan surface waypoints from approach ray grids and order them in rows");
  cmd->add_option("--job", flags->job, "Job file (YAML); flags override its fields")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", flags->out, "Output folder for toolpath.csv, toolpath.json, report.json")
      ->required();

  // Flag name, job-file field, list?, help.
  struct Field {
    const char* flag;
    const char* path;
    bool is_list;
    const char* help;
  };
  static const Field kFields[] = {
      {"--mesh", "mesh.path", false, "Part mesh (PLY, OBJ, STL, OFF)"},
      {"--units", "mesh.units", false, "Mesh file units: m | mm | cm | in | ft"},
      {"--standoff", "plan.standoff", false, "Probe lift-off, e.g. 0.005 or '5 mm'"},
      {"--orientation", "plan.orientation", false, "interpolated | face | ray | fixed"},
      {"--order", "plan.order", false, "zigzag | line_by_line"},
      {"--back-faces", "plan.back_faces", false, "skip | keep"},
      {"--crease-angle", "plan.crease_angle", false, "Normals do not blend across sharper edges"},
      {"--origin", "plan.approaches[0].origin", true, "Approach centre x,y,z"},
      {"--look-at", "plan.approaches[0].look_at", true, "Point the rays travel toward x,y,z"},
      {"--up", "plan.approaches[0].up", true, "Approach y axis hint x,y,z"},
      {"--size", "plan.approaches[0].size", true, "Approach rectangle width,height"},
      {"--resolution", "plan.approaches[0].resolution", true, "Rows,points per row"},
      {"--step", "plan.approaches[0].step", true, "Row spacing,point spacing"},
      {"--max-distance", "plan.approaches[0].max_distance", false, "Ray length"},
      {"--mode", "plan.approaches[0].mode", false, "raycast | gantry"},
  };
  flags->fields.resize(std::size(kFields));
  for (size_t i = 0; i < std::size(kFields); ++i) {
    flags->fields[i].first = kFields[i].path;
    const bool is_list = kFields[i].is_list;
    cmd->add_option_function<std::string>(
           kFields[i].flag,
           [flags, i, is_list](const std::string& v) {
             flags->fields[i].second = is_list ? as_list(v) : v;
           },
           std::string(kFields[i].help) + " (job: " + kFields[i].path + ")")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);  // the last one given wins
  }
  cmd->add_option("--set", flags->sets, "Any job field: --set plan.approaches[1].size=[1,2]");
  cmd->callback([flags, &action] { action = [flags] { run_plan(*flags); }; });
}

void add_run_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<PlanFlags>();
  CLI::App* cmd = app.add_subcommand("run", "Run a job file: every stage it has a section for");
  cmd->add_option("job", flags->job, "Job file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", flags->out, "Output folder")->required();
  cmd->callback([flags, &action] { action = [flags] { run_plan(*flags); }; });
}

}  // namespace nde5d::cli
