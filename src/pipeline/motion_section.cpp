// The job file's `obstacles:` and `motion:` sections.

#include "job_sections.hpp"
#include "yaml_fields.hpp"

namespace nde5d::pipeline {

using namespace yaml;
namespace fs = std::filesystem;

std::vector<MeshSource> decode_obstacles(const YAML::Node& node, const fs::path& base_dir) {
  if (!node.IsSequence())
    throw OptionError("obstacles", "expected a list of meshes ({path, units})");
  std::vector<MeshSource> out;
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    check_keys(node[i], f, {"path", "units"});
    if (!node[i]["path"]) throw OptionError(f + ".path", "is required");
    MeshSource m;
    m.path = path_in(node[i]["path"], f + ".path", base_dir);
    if (node[i]["units"]) m.units = scalar(node[i]["units"], f + ".units");
    out.push_back(m);
  }
  return out;
}

MotionJob decode_motion(const YAML::Node& m, double standoff_m) {
  const std::string f = "motion";
  check_keys(m, f,
             {"link", "probe", "clearance", "sample_fraction", "standoff_tolerance",
              "report_distance", "workspace", "home", "lead", "blend_radius", "retract_height",
              "retract_levels", "lateral_step", "lateral_steps", "safe_plane", "safe_sphere",
              "row_fix", "max_subdivisions"});
  MotionJob job;
  motion::LinkOptions& o = job.link;
  motion::SafetyOptions& s = o.safety;
  s.standoff_m = standoff_m;
  if (m["link"]) job.is_linked = boolean(m["link"], f + ".link");
  if (const YAML::Node p = m["probe"]) {
    check_keys(p, f + ".probe", {"radius", "length", "tcp_offset"});
    if (p["radius"]) s.probe.radius_m = length(p["radius"], f + ".probe.radius");
    if (p["length"]) s.probe.length_m = length(p["length"], f + ".probe.length");
    if (p["tcp_offset"]) s.probe.tcp_offset_m = length(p["tcp_offset"], f + ".probe.tcp_offset");
  }
  const auto len = [&](const char* key, double& out) {
    if (m[key]) out = length(m[key], f + "." + key);
  };
  const auto whole = [&](const char* key, int& out) {
    if (!m[key]) return;
    const long long v = integer(m[key], f + "." + key);
    if (v < -1000 || v > 1000) throw OptionError(f + "." + key, "is out of range");
    out = static_cast<int>(v);
  };
  len("clearance", s.clearance_m);
  if (m["sample_fraction"])
    s.sample_fraction = number(m["sample_fraction"], f + ".sample_fraction");
  len("standoff_tolerance", s.standoff_tolerance_m);
  len("report_distance", s.report_distance_m);
  if (const YAML::Node w = m["workspace"]) {
    check_keys(w, f + ".workspace", {"box", "sphere"});
    if (w["box"] && w["sphere"]) throw OptionError(f + ".workspace", "give a box or a sphere");
    if (const YAML::Node b = w["box"]) {
      check_keys(b, f + ".workspace.box", {"min", "max"});
      if (!b["min"] || !b["max"]) throw OptionError(f + ".workspace.box", "needs min and max");
      s.workspace.shape = motion::Workspace::Shape::box;
      s.workspace.min_m = point(b["min"], f + ".workspace.box.min");
      s.workspace.max_m = point(b["max"], f + ".workspace.box.max");
    }
    if (const YAML::Node sp = w["sphere"]) {
      check_keys(sp, f + ".workspace.sphere", {"centre", "radius"});
      if (!sp["centre"] || !sp["radius"])
        throw OptionError(f + ".workspace.sphere", "needs centre and radius");
      s.workspace.shape = motion::Workspace::Shape::sphere;
      s.workspace.centre_m = point(sp["centre"], f + ".workspace.sphere.centre");
      s.workspace.radius_m = length(sp["radius"], f + ".workspace.sphere.radius");
    }
  }
  if (m["home"]) o.T_world_home = frame(m["home"], f + ".home");
  len("lead", o.lead_m);
  len("blend_radius", o.blend_radius_m);
  len("retract_height", o.retract_height_m);
  whole("retract_levels", o.retract_levels);
  len("lateral_step", o.lateral_step_m);
  whole("lateral_steps", o.lateral_steps);
  whole("max_subdivisions", o.max_subdivisions);
  if (const YAML::Node p = m["safe_plane"]) {
    check_keys(p, f + ".safe_plane", {"point", "normal"});
    if (!p["point"] || !p["normal"]) throw OptionError(f + ".safe_plane", "needs point and normal");
    o.safe_plane = motion::SafePlane{point(p["point"], f + ".safe_plane.point"),
                                     direction(p["normal"], f + ".safe_plane.normal").normalized()};
  }
  if (const YAML::Node p = m["safe_sphere"]) {
    check_keys(p, f + ".safe_sphere", {"centre", "radius"});
    if (!p["centre"] || !p["radius"])
      throw OptionError(f + ".safe_sphere", "needs centre and radius");
    o.safe_sphere = motion::SafeSphere{point(p["centre"], f + ".safe_sphere.centre"),
                                       length(p["radius"], f + ".safe_sphere.radius")};
  }
  if (m["row_fix"])
    o.row_fix = choice<motion::RowFix>(
        m["row_fix"], f + ".row_fix",
        {{"subdivide", motion::RowFix::subdivide}, {"split", motion::RowFix::split}});
  motion::validate(o, f);
  return job;
}

}  // namespace nde5d::pipeline
