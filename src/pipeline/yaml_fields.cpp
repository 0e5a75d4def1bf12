#include "yaml_fields.hpp"

#include <charconv>
#include <cmath>

#include "nde5d/core/angles.hpp"
#include "nde5d/core/units.hpp"

namespace nde5d::pipeline::yaml {

namespace fs = std::filesystem;

std::string scalar(const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) throw OptionError(field, "expected a single value");
  return node.Scalar();
}

double length(const YAML::Node& node, const std::string& field) {
  return units::parse_length(scalar(node, field), field);
}

double angle(const YAML::Node& node, const std::string& field) {
  return units::parse_angle(scalar(node, field), field);
}

long long integer(const YAML::Node& node, const std::string& field) {
  const std::string text = scalar(node, field);
  long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw OptionError(field, "expected a whole number, got '" + text + "'");
  return value;
}

bool boolean(const YAML::Node& node, const std::string& field) {
  const std::string text = scalar(node, field);
  if (text == "true" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "no" || text == "off") return false;
  throw OptionError(field, "expected true or false, got '" + text + "'");
}

Eigen::Vector3d point(const YAML::Node& node, const std::string& field) {
  const auto a = sequence<3>(node, field, length);
  return {a[0], a[1], a[2]};
}

Eigen::Vector3d direction(const YAML::Node& node, const std::string& field) {
  const auto a = sequence<3>(node, field, [](const YAML::Node& n, const std::string& f) {
    return units::parse_length(scalar(n, f), f);  // a plain number; units are harmless
  });
  const Eigen::Vector3d v(a[0], a[1], a[2]);
  if (v.norm() < 1e-12) throw OptionError(field, "must not be the zero vector");
  return v;
}

void check_keys(const YAML::Node& map, const std::string& field,
                const std::set<std::string>& allowed) {
  if (!map.IsMap()) throw OptionError(field, "expected a mapping of options");
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (allowed.count(key)) continue;
    std::string names;
    for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
    throw OptionError(field.empty() ? key : field + "." + key,
                      "unknown option (known: " + names + ")");
  }
}

Eigen::Matrix3d rotation(const YAML::Node& node, const std::string& field) {
  check_keys(node, field, {"quaternion", "rxyz", "wpr", "abc"});
  if (node.size() != 1) throw OptionError(field, "give exactly one of quaternion, rxyz, wpr, abc");
  const auto euler = [&](const char* key) {
    const auto a = sequence<3>(node[key], field + "." + key, angle);
    return Eigen::Vector3d(a[0], a[1], a[2]);
  };
  if (node["quaternion"]) {
    const auto q = sequence<4>(node["quaternion"], field + ".quaternion",
                               [](const YAML::Node& n, const std::string& f) {
                                 return units::parse_length(scalar(n, f), f);
                               });
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-6)
      throw OptionError(field + ".quaternion", "must be a unit quaternion [w, x, y, z]");
    return quat.normalized().toRotationMatrix();
  }
  if (node["rxyz"]) return angles::from_thesis_rxyz(euler("rxyz"));
  if (node["wpr"]) return angles::from_fanuc_wpr(euler("wpr"));
  return angles::from_kuka_abc(euler("abc"));
}

double number(const YAML::Node& node, const std::string& field) {
  return units::parse_length(scalar(node, field), field);  // a plain number
}

fs::path path_in(const YAML::Node& node, const std::string& field, const fs::path& base_dir) {
  fs::path p = scalar(node, field);
  return p.is_relative() ? base_dir / p : p;
}

Pose frame(const YAML::Node& node, const std::string& field) {
  check_keys(node, field, {"xyz", "rpy", "rotation"});
  if (node["rpy"] && node["rotation"])
    throw OptionError(field, "give at most one of rpy and rotation");
  Pose T = Pose::Identity();
  if (node["xyz"]) T.translation() = point(node["xyz"], field + ".xyz");
  if (node["rpy"]) {
    const auto a = sequence<3>(node["rpy"], field + ".rpy", angle);
    T.linear() = angles::from_fanuc_wpr({a[0], a[1], a[2]});
  }
  if (node["rotation"]) T.linear() = rotation(node["rotation"], field + ".rotation");
  return T;
}

}  // namespace nde5d::pipeline::yaml
