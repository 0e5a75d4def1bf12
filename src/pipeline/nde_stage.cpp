#include "nde5d/pipeline/nde_stage.hpp"

#include <charconv>

#include "job_schema.hpp"
#include "job_tree.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/formats.hpp"
#include "nde5d/nde/logs.hpp"
#include "nde5d/nde/options_schema.hpp"
#include "nde5d/raycast/scene.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace fs = std::filesystem;

namespace {

MeshSource decode_mesh(const Value& root, const schema::Context& ctx) {
  const Value* m = root.find("mesh");
  if (!m) throw OptionError("mesh.path", "is required (the part)");
  return mesh_source_schema().decode(*m, "mesh", ctx);
}

std::optional<fs::path> optional_toolpath(const Value& root, const schema::Context& ctx) {
  if (!root.has("toolpath")) return std::nullopt;
  return decode_toolpath(root, ctx);
}

Mesh read_part(const MeshSource& source, nlohmann::json& report) {
  Mesh mesh = io::read_mesh(source.path, {units::length_scale(source.units)});
  report["inputs"]["mesh"] = describe_input(source.path);
  return mesh;
}

nlohmann::json clock_json(const nde::ClockOffset& c) {
  return {{"offset_s", c.offset_s},
          {"uncertainty_s", c.uncertainty_s},
          {"method", c.method},
          {"residual_jitter_s", c.residual_jitter_s}};
}

}  // namespace

FuseJob load_fuse_job(const std::optional<fs::path>& job_file,
                      const std::vector<Override>& overrides) {
  const auto [root, ctx] = load_tree(job_file, overrides);
  FuseJob job = decode_naming_file(job_file, [&] {
    FuseJob j;
    j.mesh = decode_mesh(root, ctx);
    const Value* f = root.find("fuse");
    if (!f) throw OptionError("fuse.poses", "is required (the pose log)");
    j = fuse_section_schema().decode(*f, "fuse", ctx);
    if (j.readings.has_value() == j.ascans.has_value())
      throw OptionError("fuse.readings", "give the readings or fuse.ascans (exactly one)");
    j.mesh = decode_mesh(root, ctx);
    j.toolpath = optional_toolpath(root, ctx);
    if (const Value* r = root.find("robot"))
      j.robot = robot_section_schema().decode(*r, "robot", ctx);
    return j;
  });
  if (job.robot) decode_naming_file(job_file, [&] { load_robot_model(*job.robot); });
  return job;
}

FuseSummary run_fuse(const FuseJob& job, const fs::path& out_dir, Progress* progress) {
  Timings timings(progress);
  Value options = Value::map();
  options.set("mesh", mesh_source_schema().encode(job.mesh));
  options.set("fuse", fuse_section_schema().encode(job));
  if (job.toolpath) options.set("toolpath", Value::text(job.toolpath->string()));
  if (job.robot) options.set("robot", robot_section_schema().encode(*job.robot));
  nlohmann::json report = {
      {"command", "fuse"}, {"software", software()}, {"options", to_json(options)}};

  timings.start("load");
  const std::string pose_text = io::read_text_file(job.poses);
  const std::string pose_source = job.poses.string();
  nde::PoseLog poses;
  if (nde::pose_log_kind(pose_text, pose_source) == nde::PoseLogKind::joints) {
    if (!job.robot)
      throw FileError(pose_source, "is a joint log (t,j1..j6): the job needs a robot: section");
    poses = nde::poses_from_joints(nde::parse_joint_log(pose_text, pose_source), job.robot->robot,
                                   job.robot->cell);
  } else {
    poses = nde::parse_pose_log(pose_text, pose_source);
  }
  report["inputs"]["poses"] = describe_input(job.poses);
  nde::Readings readings;
  if (job.readings) {
    readings = nde::parse_readings(io::read_text_file(*job.readings), job.readings->string());
    report["inputs"]["readings"] = describe_input(*job.readings);
  } else {
    const nde::AScans scans =
        nde::parse_npy(io::read_text_file(job.ascans->data), job.ascans->data.string());
    const std::vector<double> times =
        nde::parse_ascan_times(io::read_text_file(job.ascans->times), job.ascans->times.string());
    if (times.size() != scans.count)
      throw FileError(job.ascans->times.string(),
                      "holds " + std::to_string(times.size()) + " time stamps for the " +
                          std::to_string(scans.count) + " A-scans of " + job.ascans->data.string());
    readings = nde::gate_features(scans, times, job.ascans->setup);
    report["inputs"]["ascans"] = describe_input(job.ascans->data);
    report["inputs"]["ascan_times"] = describe_input(job.ascans->times);
  }
  std::optional<Toolpath> toolpath;
  if (job.toolpath) {
    toolpath = io::toolpath_from_csv(io::read_text_file(*job.toolpath), job.toolpath->string());
    report["inputs"]["toolpath"] = describe_input(*job.toolpath);
  }
  Mesh mesh = read_part(job.mesh, report);
  compute_vertex_normals(mesh);
  timings.start("scene");
  const raycast::Scene scene(mesh);

  timings.start("fuse");
  const nde::NdeImage image = [&] {
    try {
      return nde::fuse(mesh, scene, poses, readings, toolpath ? &*toolpath : nullptr, job.fuse);
    } catch (const OptionError& e) {
      throw e.within("fuse");
    }
  }();
  std::vector<double> values;
  values.reserve(image.points.size());
  for (const nde::NdePoint& p : image.points) values.push_back(p.value);
  const nde::ValueRange range = nde::value_range(job.normalization, values);

  timings.start("image");
  const std::vector<double> on_mesh = nde::values_on_mesh(mesh, image, job.footprint_m);
  const std::vector<nde::CScan> cscans =
      toolpath ? nde::cscans(image, *toolpath) : std::vector<nde::CScan>{};

  FuseSummary s;
  s.readings_in = image.readings_in;
  s.imaged = image.points.size();
  s.set_aside = image.set_aside_total();
  s.clock = image.clock;
  s.range = range;
  s.cscans = cscans.size();
  nlohmann::json set_aside = nlohmann::json::object();
  for (const auto& [reason, count] : image.set_aside) {
    set_aside[std::string(nde::to_string(reason))] = count;
    if (count) s.set_aside_by_reason[std::string(nde::to_string(reason))] = count;
  }
  size_t with_data = 0;
  for (double v : on_mesh) with_data += std::isfinite(v) ? 1 : 0;
  nlohmann::json nde_report = {
      {"readings_in", image.readings_in},
      {"imaged", image.points.size()},
      {"set_aside", set_aside},
      {"clock_offset_s", image.clock.offset_s},
      {"clock_offset_uncertainty_s", image.clock.uncertainty_s},
      {"clock", clock_json(image.clock)},
      {"value", image.channels[image.value_channel]},
      {"channels", image.channels},
      {"value_range", {{"low", range.low}, {"high", range.high}}},
      {"normalization", to_json(nde::normalization_schema().encode(job.normalization))},
      {"pose_rows", image.pose_rows},
      {"repeated_pose_rows_dropped", image.repeated_pose_rows},
      {"mesh_vertices", mesh.vertices.size()},
      {"mesh_vertices_with_data", with_data},
      {"footprint_m", job.footprint_m}};
  nlohmann::json cscan_report = nlohmann::json::array();
  auto cscan_name = [&](const nde::CScan& c, const char* ext) {
    return cscans.size() == 1 ? std::string("cscan.") + ext
                              : "cscan_" + std::to_string(c.segment) + "." + ext;
  };
  for (const nde::CScan& c : cscans)
    cscan_report.push_back({{"segment", c.segment},
                            {"png", cscan_name(c, "png")},
                            {"npy", cscan_name(c, "npy")},
                            {"rows", c.rows},
                            {"cols", c.cols},
                            {"u0_m", c.u0},
                            {"v0_m", c.v0},
                            {"du_m", c.du},
                            {"dv_m", c.dv}});
  nde_report["cscans"] = cscan_report;
  // Readings below the surface: the imaged depth channel, or the first one.
  std::optional<size_t> depth_channel;
  for (size_t c = 0; c < image.channels.size(); ++c)
    if (image.channels[c].ends_with("_depth") && (!depth_channel || c == image.value_channel))
      depth_channel = c;
  if (depth_channel) {
    size_t below = 0;
    for (size_t k = 0; k < image.points.size(); ++k)
      below += std::isfinite(image.channel_values[k * image.channels.size() + *depth_channel]);
    nde_report["volume"] = {{"file", "nde_volume.ply"},
                            {"depth_channel", image.channels[*depth_channel]},
                            {"points", below}};
  }
  if (!cscans.empty())
    nde_report["nde_file"] = {
        {"file", "scan.nde"}, {"format_version", "4.4.0"}, {"groups", cscans.size()}};
  if (!toolpath) nde_report["cscans_skipped"] = "no toolpath: the C-scan needs its segments";
  report["nde"] = nde_report;

  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    out.stage("nde_points.ply", nde::nde_points_ply(image, job.normalization, range));
    s.files.push_back("nde_points.ply");
    out.stage("nde_mesh.ply", nde::nde_mesh_ply(mesh, on_mesh, job.normalization, range));
    s.files.push_back("nde_mesh.ply");
    for (const nde::CScan& c : cscans) {
      out.stage(cscan_name(c, "png"), nde::cscan_png(c, job.normalization, range));
      out.stage(cscan_name(c, "npy"), nde::cscan_npy(c));
      s.files.push_back(cscan_name(c, "png"));
      s.files.push_back(cscan_name(c, "npy"));
    }
    if (depth_channel) {
      out.stage("nde_volume.ply",
                nde::nde_volume_ply(image, *depth_channel, job.normalization, range));
      s.files.push_back("nde_volume.ply");
    }
    if (!cscans.empty()) {
      // A gate's amplitude is in % of full-screen height, as .nde's C-scans are.
      const bool is_percent =
          job.ascans.has_value() && image.channels[image.value_channel].ends_with("_amp");
      out.stage("scan.nde", nde::nde_file(cscans, range, is_percent));
      s.files.push_back("scan.nde");
    }
  });
  s.files.push_back("report.json");
  return s;
}

SimulateJob load_simulate_job(const std::optional<fs::path>& job_file,
                              const std::vector<Override>& overrides) {
  const auto [root, ctx] = load_tree(job_file, overrides);
  return decode_naming_file(job_file, [&] {
    SimulateJob j;
    j.mesh = decode_mesh(root, ctx);
    j.toolpath = decode_toolpath(root, ctx);
    if (const Value* s = root.find("simulate"))
      j.options = simulate_section_schema().decode(*s, "simulate", ctx);
    return j;
  });
}

SimulateSummary run_simulate(const SimulateJob& job, const fs::path& out_dir, Progress* progress) {
  Timings timings(progress);
  Value options = Value::map();
  options.set("mesh", mesh_source_schema().encode(job.mesh));
  options.set("toolpath", Value::text(job.toolpath.string()));
  options.set("simulate", simulate_section_schema().encode(job.options));
  nlohmann::json report = {
      {"command", "simulate"}, {"software", software()}, {"options", to_json(options)}};
  timings.start("load");
  const Toolpath path =
      io::toolpath_from_csv(io::read_text_file(job.toolpath), job.toolpath.string());
  report["inputs"]["toolpath"] = describe_input(job.toolpath);
  const Mesh mesh = read_part(job.mesh, report);
  timings.start("scene");
  const raycast::Scene scene(mesh);
  timings.start("simulate");
  const nde::SimulatedScan scan = [&] {
    try {
      return nde::simulate(mesh, scene, path, job.options);
    } catch (const OptionError& e) {
      throw e.within("simulate");
    }
  }();
  nlohmann::json truth = {{"clock_offset_s", job.options.clock_offset_s},
                          {"duration_s", scan.duration_s},
                          {"channels", scan.readings.channels}};
  truth["defects"] = nlohmann::json::array();
  for (const nde::SimulatedDefect& d : scan.defects) {
    const Eigen::Vector3d below = d.surface_point - d.defect.depth_m * d.normal;
    truth["defects"].push_back(
        {{"type", std::string(enum_name(d.defect.kind))},
         {"surface_point_m", {d.surface_point.x(), d.surface_point.y(), d.surface_point.z()}},
         {"normal", {d.normal.x(), d.normal.y(), d.normal.z()}},
         {"point_m", {below.x(), below.y(), below.z()}},
         {"snapped_m", d.snapped_m},
         {"diameter_m", d.defect.diameter_m},
         {"width_m", d.defect.width_m},
         {"depth_m", d.defect.depth_m},
         {"length_m", d.defect.length_m}});
  }
  SimulateSummary s{
      scan.poses.t_s.size(), scan.readings.size(), scan.defects.size(), scan.duration_s, {}};
  report["simulate"] = {
      {"poses", s.poses},
      {"readings", s.readings},
      {"dropped_readings",
       static_cast<size_t>(std::floor(scan.duration_s * job.options.reading_rate_hz)) + 1 -
           s.readings},
      {"duration_s", scan.duration_s},
      {"defects", s.defects}};
  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    out.stage("poses.csv", nde::pose_log_csv(scan.poses));
    out.stage("readings.csv", nde::readings_csv(scan.readings));
    out.stage("truth.json", truth.dump(2) + "\n");
    if (job.options.ascans) {
      const auto samples = static_cast<size_t>(job.options.ascans->samples);
      out.stage("ascans.npy", nde::npy_bytes(scan.ascans, scan.readings.size(), samples, true));
      std::string times = "t\n";
      for (double t : scan.readings.t_s) {
        char b[32];
        const auto r = std::to_chars(b, b + sizeof b, t);
        times.append(b, r.ptr).append("\n");
      }
      out.stage("ascan_t.csv", times);
    }
  });
  s.files = {"poses.csv", "readings.csv", "truth.json", "report.json"};
  if (job.options.ascans) s.files.insert(s.files.begin() + 2, {"ascans.npy", "ascan_t.csv"});
  return s;
}

}  // namespace nde5d::pipeline
