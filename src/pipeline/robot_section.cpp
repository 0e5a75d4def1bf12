// The job file's `robot:` and `post:` sections.

#include <filesystem>

#include "job_sections.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/kin/presets.hpp"
#include "yaml_fields.hpp"

namespace nde5d::pipeline {

using namespace yaml;
namespace fs = std::filesystem;

namespace {

double speed(const YAML::Node& node, const std::string& field) {
  return units::parse_speed(scalar(node, field), field);
}

}  // namespace

RobotJob decode_robot(const YAML::Node& r, const fs::path& base_dir) {
  const std::string f = "robot";
  check_keys(r, f,
             {"model", "base", "tool", "wrist_margin", "joint_margin", "tool_z", "scan_speed",
              "joint_speed_scale"});
  if (!r["model"])
    throw OptionError(
        f + ".model", "is required: a preset (" + [] {
          std::string names;
          for (const std::string& n : kin::robot_preset_names())
            names += (names.empty() ? "" : ", ") + n;
          return names;
        }() + ") or a robot YAML file");
  RobotJob job;
  job.model = scalar(r["model"], f + ".model");
  const fs::path file = base_dir / job.model;
  const bool is_file = job.model.find('/') != std::string::npos || job.model.ends_with(".yaml") ||
                       job.model.ends_with(".yml");
  try {
    job.robot = kin::load_robot(is_file ? file.string() : job.model);
  } catch (const FileError&) {
    throw;
  } catch (const InputError& e) {
    throw OptionError(f + ".model", e.what());
  }
  if (r["base"]) job.cell.T_world_base = frame(r["base"], f + ".base");
  if (r["tool"]) job.cell.T_flange_tool = frame(r["tool"], f + ".tool");
  job.cell.validate();
  if (r["wrist_margin"]) job.solve.wrist_margin_rad = angle(r["wrist_margin"], f + ".wrist_margin");
  if (r["joint_margin"]) job.solve.joint_margin_rad = angle(r["joint_margin"], f + ".joint_margin");
  if (const YAML::Node z = r["tool_z"]) {
    check_keys(z, f + ".tool_z", {"free", "range", "step"});
    if (z["free"]) job.solve.is_tool_z_free = boolean(z["free"], f + ".tool_z.free");
    if (z["range"]) job.solve.tool_z_range_rad = angle(z["range"], f + ".tool_z.range");
    if (z["step"]) job.solve.tool_z_step_rad = angle(z["step"], f + ".tool_z.step");
  }
  job.solve.validate();
  if (r["scan_speed"]) job.timing.scan_speed_mps = speed(r["scan_speed"], f + ".scan_speed");
  if (r["joint_speed_scale"])
    job.timing.joint_speed_scale = number(r["joint_speed_scale"], f + ".joint_speed_scale");
  job.timing.validate();
  return job;
}

post::PostOptions decode_post(const YAML::Node& p) {
  const std::string f = "post";
  static const char* const kKinds[] = {"surface", "approach", "retract", "transit", "home"};
  check_keys(p, f, {"format",         "program",         "user_frame",      "tool_frame",
                    "tool_mass",      "speed",           "approach_speed",  "transit_speed",
                    "joint_speed",    "max_joint_speed", "acceleration",    "joint_acceleration",
                    "digital_output", "abb_signal",      "fanuc_max_lines", "surface",
                    "approach",       "retract",         "transit",         "home"});
  post::PostOptions o;
  if (p["format"])
    o.format = post::format_from_string(scalar(p["format"], f + ".format"), f + ".format");
  if (p["program"]) o.program_name = scalar(p["program"], f + ".program");
  const auto whole = [&](const char* key, int& out) {
    if (!p[key]) return;
    const long long v = integer(p[key], f + "." + key);
    if (v < -1'000'000 || v > 1'000'000) throw OptionError(f + "." + key, "is out of range");
    out = static_cast<int>(v);
  };
  whole("user_frame", o.user_frame);
  whole("tool_frame", o.tool_frame);
  whole("digital_output", o.digital_output);
  whole("fanuc_max_lines", o.fanuc_max_lines);
  if (p["tool_mass"]) o.tool_mass_kg = number(p["tool_mass"], f + ".tool_mass");
  if (p["speed"]) o.speed_mps = speed(p["speed"], f + ".speed");
  if (p["approach_speed"]) o.approach_speed_mps = speed(p["approach_speed"], f + ".approach_speed");
  if (p["transit_speed"]) o.transit_speed_mps = speed(p["transit_speed"], f + ".transit_speed");
  if (p["joint_speed"]) o.joint_speed_ratio = number(p["joint_speed"], f + ".joint_speed");
  if (p["max_joint_speed"])
    o.max_joint_speed_radps = number(p["max_joint_speed"], f + ".max_joint_speed");
  if (p["acceleration"]) o.acceleration_mps2 = number(p["acceleration"], f + ".acceleration");
  if (p["joint_acceleration"])
    o.joint_acceleration_radps2 = number(p["joint_acceleration"], f + ".joint_acceleration");
  if (p["abb_signal"]) o.abb_signal = scalar(p["abb_signal"], f + ".abb_signal");
  for (size_t k = 0; k < std::size(kKinds); ++k) {
    const YAML::Node m = p[kKinds[k]];
    if (!m) continue;
    const std::string g = f + "." + kKinds[k];
    check_keys(m, g, {"move", "blend", "fanuc_cnt"});
    post::KindMotion& km = o.motion[k];
    if (m["move"])
      km.move = post::move_type_from_string(scalar(m["move"], g + ".move"), g + ".move");
    if (m["blend"]) km.blend_m = length(m["blend"], g + ".blend");
    if (m["fanuc_cnt"]) {
      const long long cnt = integer(m["fanuc_cnt"], g + ".fanuc_cnt");
      if (cnt < -1 || cnt > 100) throw OptionError(g + ".fanuc_cnt", "must be -1 (FINE) .. 100");
      km.fanuc_cnt = static_cast<int>(cnt);
    }
  }
  o.validate();
  return o;
}

}  // namespace nde5d::pipeline
