#include "nde5d/pipeline/view_stage.hpp"

#include <nlohmann/json.hpp>
#include <sstream>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/nde/formats.hpp"
#include "nde5d/nde/image.hpp"
#include "report.hpp"

namespace nde5d::pipeline {

namespace fs = std::filesystem;

namespace {

viz::MeshLayer mesh_layer(const Mesh& m) {
  viz::MeshLayer out;
  out.vertices.reserve(m.vertices.size());
  for (const Eigen::Vector3d& v : m.vertices) out.vertices.push_back(v.cast<float>());
  out.triangles = m.triangles;
  return out;
}

// A mesh the report names, or nothing (with a warning) when it is gone.
std::optional<viz::MeshLayer> named_mesh(const nlohmann::json& source, ViewSummary& summary) {
  const fs::path path = source.value("path", "");
  if (path.empty()) return std::nullopt;
  if (!fs::exists(path)) {
    summary.warnings.push_back("the mesh " + path.string() +
                               " the report names is gone: not drawn");
    return std::nullopt;
  }
  const std::string units = source.value("units", "m");
  return mesh_layer(io::read_mesh(path, {units::length_scale(units)}));
}

nlohmann::json parse_json(const fs::path& file) {
  try {
    return nlohmann::json::parse(io::read_text_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw FileError(file.string(), std::string("is not JSON: ") + e.what());
  }
}

// joints.csv's `reachable` column, by waypoint.
std::vector<std::uint8_t> reachable(const fs::path& file, size_t waypoints) {
  std::istringstream in(io::read_text_file(file));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto col = std::find(header.begin(), header.end(), "reachable") - header.begin();
  if (static_cast<size_t>(col) == header.size())
    throw FileError(file.string(), "line 1: no 'reachable' column");
  std::vector<std::uint8_t> out;
  for (int number = 2; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    std::string f;
    for (long k = 0; k <= col && std::getline(fields, f, ','); ++k) {
    }
    if (f != "0" && f != "1")
      throw FileError(file.string(),
                      "line " + std::to_string(number) + ": reachable is not 0 or 1");
    out.push_back(f == "1" ? 1 : 0);
  }
  if (out.size() != waypoints)
    throw FileError(file.string(), "has " + std::to_string(out.size()) + " rows for " +
                                       std::to_string(waypoints) + " waypoints in the toolpath");
  return out;
}

}  // namespace

viz::Scene load_scene(const fs::path& dir, ViewSummary& summary) {
  const fs::path report_file = dir / "report.json";
  if (!fs::exists(report_file))
    throw FileError(dir.string(), "has no report.json: not an nde5d output folder");
  const nlohmann::json report = parse_json(report_file);
  const nlohmann::json options = report.value("options", nlohmann::json::object());
  viz::Scene s;
  s.title =
      dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  s.title += " (nde5d " + report.value("command", std::string("run")) + ")";

  // A layer is drawn when the report says its stage ran: a folder run into
  // again keeps the files of stages the last run left out.
  const bool reconstructed =
      report.contains("reconstruct") || report.value("command", "") == "reconstruct";
  if (reconstructed && fs::exists(dir / "mesh.ply"))
    s.part = mesh_layer(io::read_mesh(dir / "mesh.ply"));
  else if (options.contains("mesh"))
    s.part = named_mesh(options["mesh"], summary);
  if (options.contains("obstacles"))
    for (const nlohmann::json& o : options["obstacles"])
      if (auto m = named_mesh(o, summary)) s.obstacles.push_back(std::move(*m));
  // The capture's cameras: under `reconstruct` in nde5d run's report, at
  // the top in nde5d reconstruct's.
  const nlohmann::json& recon = report.contains("reconstruct") ? report["reconstruct"] : report;
  if (recon.contains("registration") && recon["registration"].is_array()) {
    viz::CameraPoses cams;
    for (const nlohmann::json& v : recon["registration"])
      if (v.contains("camera")) {
        const auto p = v["camera"]["position_m"].get<std::vector<double>>();
        const auto q = v["camera"]["quaternion_wxyz"].get<std::vector<double>>();
        cams.positions.emplace_back(p[0], p[1], p[2]);
        cams.quaternions.emplace_back(q[0], q[1], q[2], q[3]);
      }
    if (!cams.positions.empty()) s.cameras = std::move(cams);
  }
  // toolpath.npy; an output folder of an earlier nde5d has toolpath.csv only.
  const fs::path toolpath_file =
      fs::exists(dir / "toolpath.npy") ? dir / "toolpath.npy" : dir / "toolpath.csv";
  if (report.contains("waypoints") && fs::exists(toolpath_file)) {
    const Toolpath path = io::read_toolpath(toolpath_file);
    viz::PathLayer p;
    for (const Waypoint& w : path.waypoints) {
      p.positions.push_back(w.T_world_tool.translation().cast<float>());
      const Eigen::Quaterniond q(w.T_world_tool.linear());
      p.quaternions.emplace_back(q.w(), q.x(), q.y(), q.z());
      p.kinds.push_back(static_cast<std::uint8_t>(w.kind));
      p.rows.push_back(w.row);
    }
    if (report.contains("robot") && fs::exists(dir / "joints.csv"))
      p.reachable = reachable(dir / "joints.csv", p.positions.size());
    s.toolpath = std::move(p);
  }
  if (report.contains("certificate") && fs::exists(dir / "certificate.json")) {
    const auto c = parse_json(dir / "certificate.json");
    if (c.contains("min_clearance") && c["min_clearance"].contains("point")) {
      const nlohmann::json& m = c["min_clearance"];
      const auto p = m["point"].get<std::vector<double>>();
      s.clearance =
          viz::Clearance{Eigen::Vector3f(static_cast<float>(p[0]), static_cast<float>(p[1]),
                                         static_cast<float>(p[2])),
                         m.value("distance", 0.0), m.value("against", ""), m.value("waypoint", -1L),
                         c.value("ok", true)};
    }
  }
  const nlohmann::json nde = report.value("nde", nlohmann::json::object());
  if (report.contains("nde") && fs::exists(dir / "nde_points.ply")) {
    nde::NdePointsFile f = nde::read_nde_points_ply(io::read_text_file(dir / "nde_points.ply"),
                                                    (dir / "nde_points.ply").string());
    s.nde_points = viz::NdePointsLayer{nde.value("value", std::string("value")),
                                       std::move(f.positions),
                                       std::move(f.colors),
                                       std::move(f.values),
                                       std::move(f.uncertainty_m),
                                       std::move(f.times_s)};
  }
  if (report.contains("nde") && fs::exists(dir / "nde_mesh.ply")) {
    nde::NdeMeshFile f = nde::read_nde_mesh_ply(io::read_text_file(dir / "nde_mesh.ply"),
                                                (dir / "nde_mesh.ply").string());
    s.nde_mesh = viz::MeshLayer{std::move(f.vertices), std::move(f.triangles), std::move(f.colors),
                                std::move(f.values)};
  }
  if (report.contains("coverage") && fs::exists(dir / "coverage.ply")) {
    nde::NdeMeshFile f = nde::read_nde_mesh_ply(io::read_text_file(dir / "coverage.ply"),
                                                (dir / "coverage.ply").string(), "coverage");
    s.coverage =
        viz::MeshLayer{std::move(f.vertices), std::move(f.triangles), std::move(f.colors), {}};
  }
  if (nde.contains("cscans"))
    for (const nlohmann::json& c : nde["cscans"]) {
      const std::string name = c.value("png", "");
      if (!name.empty() && fs::exists(dir / name))
        s.cscans.push_back({name, io::read_text_file(dir / name)});
    }
  if (nde.contains("value_range")) {
    viz::Colorbar cb;
    cb.value = nde.value("value", std::string("value"));
    cb.low = nde["value_range"].value("low", 0.0);
    cb.high = nde["value_range"].value("high", 1.0);
    nde::Normalization n;
    cb.colormap = "viridis";
    if (options.contains("fuse") && options["fuse"].contains("normalization")) {
      cb.colormap = options["fuse"]["normalization"].value("colormap", std::string("viridis"));
      if (const auto c = enum_from_name<nde::Colormap>(cb.colormap)) n.colormap = *c;
    }
    for (int k = 0; k < 256; ++k) cb.colors.push_back(nde::colour(n, {0.0, 1.0}, k / 255.0));
    s.colorbar = std::move(cb);
  }

  if (s.part) summary.layers["part"] = s.part->triangles.size();
  if (!s.obstacles.empty()) {
    size_t n = 0;
    for (const viz::MeshLayer& o : s.obstacles) n += o.triangles.size();
    summary.layers["obstacles"] = n;
  }
  if (s.cameras) summary.layers["cameras"] = s.cameras->positions.size();
  if (s.toolpath) summary.layers["toolpath"] = s.toolpath->positions.size();
  if (s.clearance) summary.layers["clearance"] = 1;
  if (s.nde_points) summary.layers["nde_points"] = s.nde_points->positions.size();
  if (s.nde_mesh) summary.layers["nde_mesh"] = s.nde_mesh->triangles.size();
  if (s.coverage) summary.layers["coverage"] = s.coverage->triangles.size();
  if (!s.cscans.empty()) summary.layers["cscan"] = s.cscans.size();
  return s;
}

ViewSummary run_view(const fs::path& dir, const viz::Budget& budget) {
  ViewSummary summary;
  const viz::Scene scene = [&] {
    try {
      return load_scene(dir, summary);
    } catch (const nlohmann::json::exception& e) {  // a field of the wrong type
      throw FileError((dir / "report.json").string(),
                      std::string("holds a field nde5d view cannot read: ") + e.what());
    }
  }();
  io::StagedOutput out(dir, io::OutputMode::add);
  out.stage("scene.html", viz::scene_html(scene, budget));
  commit_added(out);
  return summary;
}

}  // namespace nde5d::pipeline
