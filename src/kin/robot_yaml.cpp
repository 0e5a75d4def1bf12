// YAML robot files. Every error names the file and the field (and the YAML
// line where yaml-cpp knows it), because a robot file is hand-written.

#include "nde5d/kin/robot_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <span>

#include "nde5d/core/error.hpp"
#include "nde5d/core/schema.hpp"
#include "nde5d/core/units.hpp"

namespace nde5d::kin {

namespace {

// Field-level failures; the caller prefixes the path.
struct FieldError {
  std::string field, what;
};

std::string where(const YAML::Node& n) {
  return n.Mark().line >= 0 ? " (line " + std::to_string(n.Mark().line + 1) + ")" : "";
}

YAML::Node need(const YAML::Node& parent, const char* key, const std::string& field) {
  if (!parent.IsMap()) throw FieldError{field, "expected a mapping" + where(parent)};
  YAML::Node n = parent[key];
  if (!n) throw FieldError{field, "missing"};
  return n;
}

std::string scalar(const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) throw FieldError{field, "expected a number" + where(n)};
  return n.Scalar();
}

template <typename Parse>
double parse_value(const YAML::Node& n, const std::string& field, Parse parse) {
  const std::string text = scalar(n, field);
  try {
    const double v = parse(text);
    if (!std::isfinite(v)) throw FieldError{field, "must be finite" + where(n)};
    return v;
  } catch (const OptionError&) {
    throw FieldError{field, "cannot read '" + text + "'" + where(n)};
  }
}

double length_m(const YAML::Node& n, const std::string& field) {
  return parse_value(n, field, [&](const std::string& t) { return units::parse_length(t, field); });
}

// Accepts rosparam's deg(x) as well as "x deg" / bare radians.
double angle_rad(const YAML::Node& n, const std::string& field) {
  return parse_value(n, field, [&](std::string t) {
    if (t.rfind("deg(", 0) == 0 && t.size() > 5 && t.back() == ')')
      return units::parse_angle(t.substr(4, t.size() - 5) + " deg", field);
    return units::parse_angle(t, field);
  });
}

// "150 deg/s" or "500 deg/s^2": the angle parser after stripping the time unit.
double rate(const YAML::Node& n, const std::string& field, bool is_squared) {
  return parse_value(n, field, [&](std::string t) {
    static const std::string kPerSecond[] = {"/s"};
    static const std::string kPerSecondSquared[] = {"/s^2", "/s2"};
    const std::span<const std::string> suffixes =
        is_squared ? std::span<const std::string>(kPerSecondSquared)
                   : std::span<const std::string>(kPerSecond);
    for (const std::string& s : suffixes) {
      if (t.size() > s.size() && t.compare(t.size() - s.size(), s.size(), s) == 0) {
        t.resize(t.size() - s.size());
        break;
      }
    }
    return units::parse_angle(t, field);
  });
}

template <typename Read>
std::array<double, 6> six(const YAML::Node& parent, const char* key, const std::string& field,
                          Read read) {
  const YAML::Node n = need(parent, key, field);
  if (!n.IsSequence() || n.size() != 6)
    throw FieldError{field, "expected a list of 6 values" + where(n)};
  std::array<double, 6> out{};
  for (int i = 0; i < 6; ++i) out[i] = read(n[i], field + "[" + std::to_string(i) + "]");
  return out;
}

OpwParameters read_opw(const YAML::Node& geometry, const std::string& gfield,
                       const YAML::Node& root, const char* offsets_key, const char* signs_key) {
  OpwParameters p;
  const std::pair<const char*, double*> lengths[] = {
      {"a1", &p.a1_m}, {"a2", &p.a2_m}, {"b", &p.b_m},  {"c1", &p.c1_m},
      {"c2", &p.c2_m}, {"c3", &p.c3_m}, {"c4", &p.c4_m}};
  for (const auto& [key, dst] : lengths)
    *dst = length_m(need(geometry, key, gfield + "." + key), gfield + "." + key);
  p.offsets_rad = six(root, offsets_key, offsets_key, angle_rad);
  p.sign_corrections =
      six(root, signs_key, signs_key, [](const YAML::Node& n, const std::string& f) {
        return parse_value(n, f, [&](const std::string& t) { return units::parse_number(t, f); });
      });
  return p;
}

YAML::Node load(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw FileError(path, "cannot open robot file");
  } catch (const YAML::Exception& e) {
    throw FileError(path,
                    "not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
}

// OptionError from validate() names the field as "<root>.field: what"; a file
// reports it under the path.
template <typename Body>
auto with_path(const std::string& path, Body body) {
  try {
    return body();
  } catch (const FieldError& e) {
    throw FileError(path, e.field + ": " + e.what);
  } catch (const OptionError& e) {
    throw FileError(path, e.what());
  } catch (const YAML::Exception& e) {
    throw FileError(path, e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
}

}  // namespace

RobotModel read_robot_yaml(const std::string& path) {
  const YAML::Node root = load(path);
  return with_path(path, [&] {
    if (!root.IsMap()) throw FieldError{"(top level)", "expected a mapping of robot fields"};
    RobotModel r;
    r.name = root["name"] && root["name"].IsScalar() ? root["name"].Scalar() : path;
    r.opw = read_opw(need(root, "opw", "opw"), "opw", root, "offsets", "sign_corrections");
    const YAML::Node limits = need(root, "joint_limits", "joint_limits");
    r.lower_rad = six(limits, "lower", "joint_limits.lower", angle_rad);
    r.upper_rad = six(limits, "upper", "joint_limits.upper", angle_rad);
    r.max_velocity_radps =
        six(limits, "velocity", "joint_limits.velocity",
            [](const YAML::Node& n, const std::string& f) { return rate(n, f, false); });
    if (limits["acceleration"]) {
      r.max_acceleration_radps2 =
          six(limits, "acceleration", "joint_limits.acceleration",
              [](const YAML::Node& n, const std::string& f) { return rate(n, f, true); });
    } else {
      // Same estimate as the presets: full speed in 0.3 s.
      for (int i = 0; i < 6; ++i) r.max_acceleration_radps2[i] = r.max_velocity_radps[i] / 0.3;
    }
    if (const YAML::Node c = root["controller"]) {
      if (!c.IsMap()) throw FieldError{"controller", "expected a mapping" + where(c)};
      if (c["j23_factor"])
        r.controller.j23_factor = parse_value(
            c["j23_factor"], "controller.j23_factor",
            [](const std::string& t) { return units::parse_number(t, "controller.j23_factor"); });
      if (c["signs"])
        r.controller.signs =
            six(c, "signs", "controller.signs", [](const YAML::Node& n, const std::string& f) {
              return parse_value(n, f,
                                 [&](const std::string& t) { return units::parse_number(t, f); });
            });
      if (c["offsets"])
        r.controller.offsets_rad = six(c, "offsets", "controller.offsets", angle_rad);
      if (c["base_to_world"] && c["base_to_world_xyz"])
        throw FieldError{"controller.base_to_world", "give it or base_to_world_xyz, not both"};
      if (const YAML::Node pose = c["base_to_world"])  // the one pose grammar (core/schema.hpp)
        r.T_base_controller = schema::parse_pose(
            parse_yaml(YAML::Dump(pose), "controller.base_to_world"), "controller.base_to_world");
      if (const YAML::Node xyz = c["base_to_world_xyz"]) {
        if (!xyz.IsSequence() || xyz.size() != 3)
          throw FieldError{"controller.base_to_world_xyz", "expected [x, y, z]" + where(xyz)};
        Eigen::Vector3d t;
        for (int i = 0; i < 3; ++i)
          t[i] = length_m(xyz[i], "controller.base_to_world_xyz[" + std::to_string(i) + "]");
        r.T_base_controller = Pose(Eigen::Translation3d(t));
      }
    }
    // Field names in the file have no "robot." root.
    try {
      r.validate("robot");
    } catch (const OptionError& e) {
      std::string what = e.what();
      if (what.rfind("robot.", 0) == 0) what = what.substr(6);
      throw FileError(path, what);
    }
    return r;
  });
}

OpwParameters read_opw_parameters_yaml(const std::string& path) {
  const YAML::Node root = load(path);
  return with_path(path, [&] {
    const YAML::Node g =
        need(root, "opw_kinematics_geometric_parameters", "opw_kinematics_geometric_parameters");
    OpwParameters p =
        read_opw(g, "opw_kinematics_geometric_parameters", root, "opw_kinematics_joint_offsets",
                 "opw_kinematics_joint_sign_corrections");
    p.validate("opw");
    return p;
  });
}

}  // namespace nde5d::kin
