#pragma once
// Private to pipeline: reading one typed value out of the job file's YAML
// tree. Every reader names the dotted field in the OptionError it throws, so
// each job section decodes in a few lines and says the same thing on a bad value.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::pipeline::yaml {

std::string scalar(const YAML::Node& node, const std::string& field);
/// "5 mm", "0.005" (metres).
double length(const YAML::Node& node, const std::string& field);
/// "30 deg", "0.5" (radians).
double angle(const YAML::Node& node, const std::string& field);
/// A plain number.
double number(const YAML::Node& node, const std::string& field);
long long integer(const YAML::Node& node, const std::string& field);
bool boolean(const YAML::Node& node, const std::string& field);
/// [x, y, z] lengths.
Eigen::Vector3d point(const YAML::Node& node, const std::string& field);
/// A non-zero [x, y, z].
Eigen::Vector3d direction(const YAML::Node& node, const std::string& field);
/// {quaternion: [w, x, y, z]}, {rxyz: [...]} (the thesis' convention),
/// {wpr: [...]} (Fanuc) or {abc: [...]} (KUKA); angles accept "deg".
Eigen::Matrix3d rotation(const YAML::Node& node, const std::string& field);
/// A rigid frame: {xyz: [x, y, z], rpy: [r, p, y]} (URDF <origin>, R = Rz Ry Rx)
/// or {xyz: [...], rotation: {quaternion | rxyz | wpr | abc}}.
Pose frame(const YAML::Node& node, const std::string& field);
/// A path, relative ones resolved against the job file's folder.
std::filesystem::path path_in(const YAML::Node& node, const std::string& field,
                              const std::filesystem::path& base_dir);
/// Refuses keys not in `allowed`, naming the dotted key.
void check_keys(const YAML::Node& map, const std::string& field,
                const std::set<std::string>& allowed);

template <size_t N, typename F>
auto sequence(const YAML::Node& node, const std::string& field, F&& element) {
  if (!node.IsSequence() || node.size() != N)
    throw OptionError(field, "expected a list of " + std::to_string(N) + " values");
  std::array<decltype(element(node[0], field)), N> out{};
  for (size_t i = 0; i < N; ++i) out[i] = element(node[i], field + "[" + std::to_string(i) + "]");
  return out;
}

template <typename Enum>
Enum choice(const YAML::Node& node, const std::string& field,
            const std::vector<std::pair<const char*, Enum>>& options) {
  const std::string text = scalar(node, field);
  std::string names;
  for (const auto& [name, value] : options) {
    if (text == name) return value;
    names += (names.empty() ? "" : " | ") + std::string(name);
  }
  throw OptionError(field, "unknown value '" + text + "' (expected " + names + ")");
}

}  // namespace nde5d::pipeline::yaml
