// `nde5d check`: certifies a toolpath against the part and the obstacles
// around it. Prints a summary, writes certificate.json (all or nothing) when
// --out is given, and exits 3 when the path has any violation.

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/motion/check.hpp"

namespace nde5d::cli {

namespace {

struct CheckFlags {
  std::string toolpath;
  std::string mesh;
  std::string units = "m";
  std::vector<std::string> obstacles;
  std::string probe_radius;
  std::string probe_length;
  std::string tcp_offset = "0";
  std::string clearance = "5 mm";
  std::string standoff = "0";
  std::string standoff_tolerance = "0.5 mm";
  std::string sample_fraction = "0.5";
  std::string workspace_box;
  std::string workspace_sphere;
  std::string out;
};

// "a,b,c" with each element a length ("5 mm" allowed); exactly `n` of them.
template <size_t N>
std::array<double, N> parse_lengths(const std::string& text, const std::string& flag) {
  std::array<double, N> out{};
  std::stringstream in(text);
  std::string item;
  size_t k = 0;
  while (std::getline(in, item, ',')) {
    if (k == N) break;
    out[k++] = units::parse_length(item, flag);
  }
  if (k != N || std::getline(in, item))
    throw OptionError(flag, fmt::format("needs {} comma-separated lengths, got '{}'", N, text));
  return out;
}

double parse_number(const std::string& text, const std::string& flag) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw OptionError(flag, fmt::format("must be a number, got '{}'", text));
  return v;
}

// Flags to options; validate() names the job-file field, so the message is
// re-labelled with the flag the user typed.
motion::SafetyOptions safety_options(const CheckFlags& f) {
  motion::SafetyOptions o;
  o.probe.radius_m = units::parse_length(f.probe_radius, "--probe-radius");
  o.probe.length_m = units::parse_length(f.probe_length, "--probe-length");
  o.probe.tcp_offset_m = units::parse_length(f.tcp_offset, "--tcp-offset");
  o.clearance_m = units::parse_length(f.clearance, "--clearance");
  o.standoff_m = units::parse_length(f.standoff, "--standoff");
  o.standoff_tolerance_m = units::parse_length(f.standoff_tolerance, "--standoff-tolerance");
  o.sample_fraction = parse_number(f.sample_fraction, "--sample-fraction");
  if (!f.workspace_box.empty() && !f.workspace_sphere.empty())
    throw OptionError("--workspace-box", "give --workspace-box or --workspace-sphere, not both");
  if (!f.workspace_box.empty()) {
    const auto v = parse_lengths<6>(f.workspace_box, "--workspace-box");
    o.workspace.shape = motion::Workspace::Shape::box;
    o.workspace.min_m = {v[0], v[1], v[2]};
    o.workspace.max_m = {v[3], v[4], v[5]};
  }
  if (!f.workspace_sphere.empty()) {
    const auto v = parse_lengths<4>(f.workspace_sphere, "--workspace-sphere");
    o.workspace.shape = motion::Workspace::Shape::sphere;
    o.workspace.centre_m = {v[0], v[1], v[2]};
    o.workspace.radius_m = v[3];
  }
  static const std::vector<std::pair<std::string, std::string>> kFlagOf = {
      {"motion.probe.radius", "--probe-radius"},
      {"motion.probe.length", "--probe-length"},
      {"motion.probe.tcp_offset", "--tcp-offset"},
      {"motion.clearance", "--clearance"},
      {"motion.standoff_tolerance", "--standoff-tolerance"},
      {"motion.standoff", "--standoff"},
      {"motion.sample_fraction", "--sample-fraction"},
      {"motion.workspace.box", "--workspace-box"},
      {"motion.workspace.sphere", "--workspace-sphere"}};
  try {
    motion::validate(o);
  } catch (const OptionError& e) {
    std::string what = e.what();
    for (const auto& [field, flag] : kFlagOf)
      if (what.rfind(field + ":", 0) == 0) throw OptionError(flag, what.substr(field.size() + 2));
    throw;
  }
  return o;
}

void run_check(const CheckFlags& f) {
  const motion::SafetyOptions options = safety_options(f);
  io::MeshReadOptions read;
  try {
    read.scale_to_m = units::length_scale(f.units);
  } catch (const InputError& e) {
    throw OptionError("--units", e.what());
  }
  const Toolpath path = io::toolpath_from_csv(io::read_text_file(f.toolpath), f.toolpath);
  Mesh part = io::read_mesh(f.mesh, read);
  std::vector<motion::NamedMesh> obstacles;
  for (const std::string& file : f.obstacles)
    obstacles.push_back(
        {std::filesystem::path(file).filename().string(), io::read_mesh(file, read)});
  const motion::Cell cell(std::move(part), std::move(obstacles));
  const motion::Certificate cert = motion::check_path(path, cell, options);

  if (!f.out.empty()) {
    io::StagedOutput out(f.out);
    out.stage("certificate.json", motion::certificate_to_json(cert, options));
    out.commit();
  }
  const motion::MinClearance& m = cert.min_clearance;
  spdlog::info(
      "{} waypoints ({} on the surface, {} in the air), {} moves checked, {} poses sampled",
      cert.waypoints_checked, cert.on_surface, cert.in_air, cert.segments_checked,
      cert.poses_sampled);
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
  if (cert.ok()) {
    spdlog::info("no violations{}", f.out.empty() ? "" : "; wrote " + f.out + "/certificate.json");
    return;
  }
  spdlog::info("{} violations:{}", cert.violations.size(), by_kind);
  for (size_t i = 0; i < cert.violations.size() && i < 10; ++i)
    spdlog::info("  {}", motion::to_string(cert.violations[i]));
  if (!f.out.empty()) spdlog::info("wrote {}/certificate.json", f.out);
  throw ExitStatus{3};
}

}  // namespace

void add_check_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<CheckFlags>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Certify a toolpath against the part and obstacles (exit 3 on any violation)");
  cmd->add_option("--toolpath", flags->toolpath, "toolpath.csv to check")->required();
  cmd->add_option("--mesh", flags->mesh, "Part mesh (PLY, OBJ, STL, OFF)")->required();
  cmd->add_option("--units", flags->units, "Units of every mesh file: m | mm | cm | in | ft")
      ->capture_default_str();
  cmd->add_option("--obstacle", flags->obstacles, "Obstacle mesh (table, vice, ...); repeatable");
  cmd->add_option("--probe-radius", flags->probe_radius, "Probe body radius, e.g. '10 mm'")
      ->required();
  cmd->add_option("--probe-length", flags->probe_length, "Probe face to flange, e.g. '0.1'")
      ->required();
  cmd->add_option("--tcp-offset", flags->tcp_offset, "TCP to probe face along tool -z")
      ->capture_default_str();
  cmd->add_option("--clearance", flags->clearance, "Minimum body clearance")->capture_default_str();
  cmd->add_option("--standoff", flags->standoff, "Design standoff of surface waypoints")
      ->capture_default_str();
  cmd->add_option("--standoff-tolerance", flags->standoff_tolerance,
                  "On-surface when the part is at standoff ± this")
      ->capture_default_str();
  cmd->add_option("--sample-fraction", flags->sample_fraction,
                  "Sampling spacing as a fraction of the probe radius, (0, 1]")
      ->capture_default_str();
  cmd->add_option("--workspace-box", flags->workspace_box, "TCP box xmin,ymin,zmin,xmax,ymax,zmax");
  cmd->add_option("--workspace-sphere", flags->workspace_sphere, "TCP reach sphere cx,cy,cz,r");
  cmd->add_option("--out", flags->out, "Folder for certificate.json");
  cmd->callback([flags, &action] { action = [flags] { run_check(*flags); }; });
}

}  // namespace nde5d::cli
