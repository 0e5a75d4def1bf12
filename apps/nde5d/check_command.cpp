// `nde5d check`: certifies a toolpath against the part and the obstacles
// around it. Prints a summary, writes certificate.json and report.json (all
// or nothing) when --out is given, and exits 3 when the path has any violation.

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/pipeline/check_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kCheckFields[] = {
    {"--toolpath", "toolpath", FieldFlag::value},
    {"--mesh", "mesh.path", FieldFlag::value},
    {"--probe-radius", "motion.probe.radius", FieldFlag::value},
    {"--probe-length", "motion.probe.length", FieldFlag::value},
    {"--tcp-offset", "motion.probe.tcp_offset", FieldFlag::value},
    {"--clearance", "motion.clearance", FieldFlag::value},
    {"--standoff", "plan.standoff", FieldFlag::value},
    {"--standoff-tolerance", "motion.standoff_tolerance", FieldFlag::value},
    {"--sample-fraction", "motion.sample_fraction", FieldFlag::value},
    // With a robot, the motion the program commands, with the arm.
    {"--robot", "robot.model", FieldFlag::value},
    {"--base-xyz", "robot.base.xyz", FieldFlag::list},
    {"--base-rpy", "robot.base.rpy", FieldFlag::list},
    {"--tool-xyz", "robot.tool.xyz", FieldFlag::list},
    {"--tool-rpy", "robot.tool.rpy", FieldFlag::list},
    {"--joints", "joints", FieldFlag::value},
    {"--program-file", "program_file", FieldFlag::value},
    {"--format", "post.format", FieldFlag::value},
};

// Flags that are not one field each: every mesh's units, a repeatable
// obstacle, a box or sphere as one list of numbers.
struct CheckExtras {
  std::string units;
  std::vector<std::string> obstacles;
  std::string workspace_box, workspace_sphere;
};

// "a,b,c,..." split into exactly `n` items, named `flag`.
std::vector<std::string> items(const std::string& text, size_t n, const std::string& flag) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  if (out.size() != n)
    throw OptionError(flag, fmt::format("needs {} comma-separated values, got '{}'", n, text));
  return out;
}

std::string list(const std::vector<std::string>& v, size_t from, size_t to) {
  std::string out = "[";
  for (size_t i = from; i < to; ++i) out += (i > from ? ", " : "") + v[i];
  return out + "]";
}

// The extras as overrides, each remembered under the flag that set it.
void add_extras(JobFlags& f, const CheckExtras& x) {
  for (size_t i = 0; i < x.obstacles.size(); ++i) {
    const std::string at = "obstacles[" + std::to_string(i) + "]";
    f.extra.push_back({at + ".path", x.obstacles[i]});
    f.extra_flags.emplace_back(at, "--obstacle");
  }
  if (!x.units.empty()) {
    f.extra.push_back({"mesh.units", x.units});
    f.extra_flags.emplace_back("mesh.units", "--units");
    for (size_t i = 0; i < x.obstacles.size(); ++i) {
      f.extra.push_back({"obstacles[" + std::to_string(i) + "].units", x.units});
      f.extra_flags.emplace_back("obstacles[" + std::to_string(i) + "].units", "--units");
    }
  }
  if (!x.workspace_box.empty() && !x.workspace_sphere.empty())
    throw OptionError("--workspace-box", "give --workspace-box or --workspace-sphere, not both");
  if (!x.workspace_box.empty()) {
    const auto v = items(x.workspace_box, 6, "--workspace-box");
    f.extra.push_back(
        {"motion.workspace.box", "{min: " + list(v, 0, 3) + ", max: " + list(v, 3, 6) + "}"});
    f.extra_flags.emplace_back("motion.workspace.box", "--workspace-box");
  }
  if (!x.workspace_sphere.empty()) {
    const auto v = items(x.workspace_sphere, 4, "--workspace-sphere");
    f.extra.push_back(
        {"motion.workspace.sphere", "{centre: " + list(v, 0, 3) + ", radius: " + v[3] + "}"});
    f.extra_flags.emplace_back("motion.workspace.sphere", "--workspace-sphere");
  }
}

void run_check(JobFlags& f, const CheckExtras& x) {
  f.check_out();
  add_extras(f, x);
  const pipeline::CheckJob job =
      f.naming_flags([&] { return pipeline::load_check_job(f.job_file(), f.overrides()); });
  const std::optional<std::filesystem::path> out =
      f.out.empty() ? std::nullopt : std::optional<std::filesystem::path>(f.out);
  const motion::Certificate cert = pipeline::run_check(job, out, terminal_progress().get());
  const motion::MinClearance& m = cert.min_clearance;
  spdlog::info(
      "{} waypoints ({} on the surface, {} in the air), {} moves checked, {} poses sampled",
      cert.waypoints_checked, cert.on_surface, cert.in_air, cert.segments_checked,
      cert.poses_sampled);
  const motion::SafetyOptions& options = job.motion.link.safety;
  if (std::isfinite(m.distance_m))
    spdlog::info(
        "min clearance {:.6f} m to {} at {} {} ({:.6f}, {:.6f}, {:.6f}); sampling can miss "
        "up to {:.6f} m",
        m.distance_m, m.against, m.is_move ? "the move after waypoint" : "waypoint", m.waypoint,
        m.where.x(), m.where.y(), m.where.z(), cert.sampling_bound_m);
  else
    spdlog::info("min clearance above {:.6f} m everywhere",
                 options.clearance_m + options.report_distance_m);
  const auto counts = cert.counts();
  std::string by_kind;
  for (int k = 0; k < motion::kViolationKinds; ++k)
    if (counts[k] > 0)
      by_kind += fmt::format(" {} {}", motion::to_string(static_cast<motion::ViolationKind>(k)),
                             counts[k]);
  const std::string wrote =
      f.out.empty() ? "" : "; wrote " + f.out + "/certificate.json, report.json";
  if (cert.ok()) {
    spdlog::info("no violations{}", wrote);
    return;
  }
  spdlog::info("{} violations:{}", cert.violations.size(), by_kind);
  for (size_t i = 0; i < cert.violations.size() && i < 10; ++i)
    spdlog::info("  {}", motion::to_string(cert.violations[i]));
  if (!f.out.empty()) spdlog::info("wrote {}/certificate.json, report.json", f.out);
  throw ExitStatus{3};
}

}  // namespace

void add_check_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  auto extras = std::make_shared<CheckExtras>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Certify a toolpath against the part and obstacles (exit 3 on any violation)");
  add_job_flags(*cmd, flags, kCheckFields, true, false);
  cmd->add_option("--units", extras->units, "Units of every mesh file: m | mm | cm | in | ft");
  cmd->add_option("--obstacle", extras->obstacles,
                  "Obstacle mesh (table, vice, ...); repeatable (job: obstacles[i].path)");
  cmd->add_option("--workspace-box", extras->workspace_box,
                  "TCP box xmin,ymin,zmin,xmax,ymax,zmax (job: motion.workspace.box)");
  cmd->add_option("--workspace-sphere", extras->workspace_sphere,
                  "TCP reach sphere cx,cy,cz,r (job: motion.workspace.sphere)");
  cmd->callback(
      [flags, extras, &action] { action = [flags, extras] { run_check(*flags, *extras); }; });
}

}  // namespace nde5d::cli
