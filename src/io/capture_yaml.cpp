// A capture folder's capture.yaml and the camera intrinsics it names.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "input_file.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/schema.hpp"
#include "nde5d/io/depth_io.hpp"

// Both are parsed with yaml-cpp: JSON is YAML, and yaml-cpp reads Open3D's
// tab-indented JSON. A quoted value ("525") is a string, not a number, in both.

namespace nde5d::io {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// YAML values. `where` is the dotted field name as the user wrote it.

std::string at_line(const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.is_null() || m.line < 0 ? std::string() : " (line " + std::to_string(m.line + 1) + ")";
}

[[noreturn]] void fail(const std::string& file, const std::string& where, const std::string& what,
                       const YAML::Node& node) {
  throw FileError(file, where + ": " + what + at_line(node));
}

/// The child `key` of `map`; throws naming the field when it is absent.
YAML::Node required(const YAML::Node& map, const std::string& key, const std::string& file,
                    const std::string& prefix) {
  const YAML::Node child = map[key];
  if (!child || child.IsNull()) fail(file, prefix + key, "missing", map);
  return child;
}

double number(const YAML::Node& node, const std::string& file, const std::string& where) {
  if (!node.IsScalar()) fail(file, where, "expected a number", node);
  const std::string& text = node.Scalar();
  if (node.Tag() == "!")
    fail(file, where, "expected a number, got the string \"" + text + "\"", node);
  const char* b = text.data();
  const char* e = b + text.size();
  if (b < e && *b == '+') ++b;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(b, e, value);
  if (ec != std::errc() || ptr != e || b == e)
    fail(file, where, "expected a number, got '" + text + "'", node);
  if (!std::isfinite(value)) fail(file, where, "must be finite, got '" + text + "'", node);
  return value;
}

double positive(const YAML::Node& node, const std::string& file, const std::string& where) {
  const double v = number(node, file, where);
  if (!(v > 0.0)) fail(file, where, "must be positive, got '" + node.Scalar() + "'", node);
  return v;
}

int positive_int(const YAML::Node& node, const std::string& file, const std::string& where) {
  const double v = positive(node, file, where);
  if (v != std::floor(v) || v > std::numeric_limits<int>::max())
    fail(file, where, "must be a whole number of pixels, got '" + node.Scalar() + "'", node);
  return static_cast<int>(v);
}

template <size_t N>
std::array<double, N> numbers(const YAML::Node& node, const std::string& file,
                              const std::string& where) {
  if (!node.IsSequence() || node.size() != N)
    fail(file, where, "expected a list of " + std::to_string(N) + " numbers", node);
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i)
    out[i] = number(node[i], file, where + "[" + std::to_string(i) + "]");
  return out;
}

void check_keys(const YAML::Node& map, const std::string& file, const std::string& prefix,
                const std::set<std::string>& allowed) {
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (allowed.count(key)) continue;
    std::string names;
    for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
    fail(file, prefix + key, "unknown field (known: " + names + ")", kv.first);
  }
}

YAML::Node load_yaml(const fs::path& path) {
  check_input_file(path);
  try {
    return YAML::LoadFile(path.string());
  } catch (const YAML::ParserException& e) {
    throw FileError(path.string(), "line " + std::to_string(e.mark.line + 1) + ", column " +
                                       std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::BadFile&) {
    throw FileError(path.string(), std::string("cannot open: ") + std::strerror(errno));
  } catch (const YAML::Exception& e) {
    throw FileError(path.string(), std::string("cannot be parsed: ") + e.what());
  }
}

// ---------------------------------------------------------------------------
// Intrinsics.

const std::set<std::string> kIntrinsicsKeys = {"width", "height",          "fx", "fy", "cx",
                                               "cy",    "intrinsic_matrix"};

/// Decodes {width, height, intrinsic_matrix} (Open3D, column-major 3x3) or
/// {width, height, fx, fy, cx, cy}. With both, they must agree.
CameraIntrinsics decode_intrinsics(const YAML::Node& map, const std::string& file,
                                   const std::string& prefix) {
  CameraIntrinsics K;
  K.width = positive_int(required(map, "width", file, prefix), file, prefix + "width");
  K.height = positive_int(required(map, "height", file, prefix), file, prefix + "height");
  const YAML::Node matrix = map["intrinsic_matrix"];
  if (matrix && !matrix.IsNull()) {
    const std::string where = prefix + "intrinsic_matrix";
    const auto m = numbers<9>(matrix, file, where);
    // Column-major: [fx 0 0 | skew fy 0 | cx cy 1].
    for (const size_t i : {1, 2, 5})
      if (m[i] != 0.0)
        fail(file, where + "[" + std::to_string(i) + "]",
             "must be 0 (Open3D's column-major [fx,0,0, 0,fy,0, cx,cy,1])", matrix);
    if (m[3] != 0.0) fail(file, where + "[3]", "skew must be 0 (not supported)", matrix);
    if (m[8] != 1.0) fail(file, where + "[8]", "must be 1", matrix);
    const std::array<std::pair<const char*, double>, 4> values = {
        {{"fx", m[0]}, {"fy", m[4]}, {"cx", m[6]}, {"cy", m[7]}}};
    const std::array<size_t, 4> index = {0, 4, 6, 7};
    for (size_t k = 0; k < values.size(); ++k) {
      const auto& [name, v] = values[k];
      if (!(v > 0.0))
        fail(file, where + "[" + std::to_string(index[k]) + "]",
             std::string(name) + " must be positive, got " + std::to_string(v), matrix);
      const YAML::Node also = map[name];
      if (also && !also.IsNull() &&
          std::abs(number(also, file, prefix + name) - v) > 1e-9 * std::max(1.0, std::abs(v)))
        fail(file, prefix + name, "disagrees with intrinsic_matrix", also);
    }
    K.fx = m[0];
    K.fy = m[4];
    K.cx = m[6];
    K.cy = m[7];
    return K;
  }
  const auto get = [&](const char* key) {
    return positive(required(map, key, file, prefix), file, prefix + key);
  };
  K.fx = get("fx");
  K.fy = get("fy");
  K.cx = get("cx");
  K.cy = get("cy");
  return K;
}

// ---------------------------------------------------------------------------
// Poses.

// The one pose grammar of job files, robot YAML and flags (schema::parse_pose).
Pose decode_pose(const YAML::Node& node, const std::string& file, const std::string& where) {
  try {
    return schema::parse_pose(parse_yaml(YAML::Dump(node), file), where);
  } catch (const OptionError& e) {
    fail(file, e.field(), e.message(), node);
  }
}

fs::path relative_file(const YAML::Node& node, const fs::path& dir, const std::string& file,
                       const std::string& where) {
  if (!node.IsScalar() || node.Scalar().empty()) fail(file, where, "expected a file name", node);
  fs::path p = node.Scalar();
  if (p.is_relative()) p = dir / p;
  p = fs::absolute(p).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) fail(file, where, "file not found: " + p.string(), node);
  return p;
}

}  // namespace

CameraIntrinsics read_intrinsics(const fs::path& path) {
  const std::string file = path.string();
  const YAML::Node root = load_yaml(path);
  if (!root.IsMap())
    throw FileError(file,
                    "expected a mapping {width, height, fx, fy, cx, cy} or Open3D's "
                    "{width, height, intrinsic_matrix}");
  // An intrinsics.json derived for frames published without their own
  // calibration nests the assumed values under `assumed_intrinsics:`.
  const YAML::Node assumed = root["assumed_intrinsics"];
  if (!root["width"] && assumed && assumed.IsMap())
    return decode_intrinsics(assumed, file, "assumed_intrinsics.");
  return decode_intrinsics(root, file, "");
}

Capture read_capture(const fs::path& dir) {
  const fs::path yaml_path = dir / "capture.yaml";
  const std::string file = yaml_path.string();
  const YAML::Node root = load_yaml(yaml_path);
  if (!root.IsMap()) throw FileError(file, "expected a mapping with intrinsics and frames");
  check_keys(root, file, "", {"intrinsics", "depth_scale", "frames"});
  const fs::path base = fs::absolute(dir);

  Capture capture;
  const YAML::Node intr = required(root, "intrinsics", file, "");
  if (intr.IsMap()) {
    check_keys(intr, file, "intrinsics.", kIntrinsicsKeys);
    capture.intrinsics = decode_intrinsics(intr, file, "intrinsics.");
  } else if (intr.IsScalar()) {
    capture.intrinsics = read_intrinsics(relative_file(intr, base, file, "intrinsics"));
  } else {
    fail(file, "intrinsics", "expected a file name or {width, height, fx, fy, cx, cy}", intr);
  }

  // Optional: the default (1000, millimetres) is the RealSense and Kinect one.
  if (const YAML::Node s = root["depth_scale"]; s && !s.IsNull())
    capture.depth_scale = positive(s, file, "depth_scale");

  const YAML::Node frames = required(root, "frames", file, "");
  if (!frames.IsSequence()) fail(file, "frames", "expected a list of frames", frames);
  if (frames.size() == 0) fail(file, "frames", "no frames (the list is empty)", frames);
  for (size_t i = 0; i < frames.size(); ++i) {
    const YAML::Node f = frames[i];
    const std::string where = "frames[" + std::to_string(i) + "]";
    if (!f.IsMap()) fail(file, where, "expected a mapping {depth, color, T_world_camera}", f);
    check_keys(f, file, where + ".", {"depth", "color", "T_world_camera"});
    CaptureFrame frame;
    frame.depth =
        relative_file(required(f, "depth", file, where + "."), base, file, where + ".depth");
    if (const YAML::Node c = f["color"]; c && !c.IsNull())
      frame.color = relative_file(c, base, file, where + ".color");
    if (const YAML::Node t = f["T_world_camera"]; t && !t.IsNull())
      frame.T_world_camera = decode_pose(t, file, where + ".T_world_camera");
    capture.frames.push_back(std::move(frame));
  }
  return capture;
}

}  // namespace nde5d::io
