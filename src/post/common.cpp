#include "common.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

#include "nde5d/core/error.hpp"

namespace nde5d::post::detail {

namespace {

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

bool is_number_start(char c) { return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.'; }

void check_target(const Target& t, std::size_t index) {
  const std::string at = "post: target " + std::to_string(index);
  if (!t.T_user_tool.matrix().allFinite()) throw InputError(at + ": pose is not finite");
  const Eigen::Matrix3d R = t.T_user_tool.linear();
  // Controllers take Euler angles or quaternions: a scaled or sheared matrix
  // would be silently "repaired" into some other orientation.
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0)
    throw InputError(at + ": orientation is not a rotation");
  if (t.joints_rad)
    for (double j : *t.joints_rad)
      if (!std::isfinite(j)) throw InputError(at + ": joint angles are not finite");
}

bool same_row(const Target& a, const Target& b) {
  return a.kind == WaypointKind::surface && b.kind == WaypointKind::surface &&
         a.segment == b.segment && a.row == b.row;
}

}  // namespace

std::vector<Step> plan_steps(const Program& program, const PostOptions& options, Format format) {
  PostOptions as_format = options;
  as_format.format = format;
  as_format.validate();
  if (program.targets.empty()) throw InputError("post: the program has no targets");
  const auto& targets = program.targets;
  const bool has_output = options.digital_output >= 0;
  std::vector<Step> steps;
  steps.reserve(targets.size());
  bool is_on = false;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    check_target(targets[i], i);
    const Target& t = targets[i];
    const bool is_first = i == 0 || !same_row(targets[i - 1], t);
    const bool is_last = i + 1 == targets.size() || !same_row(t, targets[i + 1]);
    // The table the certificate assumed (motion/commanded.hpp).
    const KindMotion m =
        motion::commanded_motion(t.kind, is_first || is_last, options.motion, has_output);
    Step s;
    s.target = &t;
    s.number = static_cast<int>(i) + 1;
    s.move = m.move;
    s.blend_m = m.blend_m;
    s.fanuc_cnt = m.fanuc_cnt;
    switch (t.kind) {
      case WaypointKind::surface:
        s.speed_mps = options.speed_mps;
        break;
      case WaypointKind::approach:
      case WaypointKind::retract:
        s.speed_mps = options.approach_speed_mps;
        break;
      case WaypointKind::transit:
      case WaypointKind::home:
        s.speed_mps = options.transit_speed_mps;
        break;
    }
    if (t.kind == WaypointKind::surface && has_output) {
      s.set_output_on_after = is_first;
      s.set_output_off_after = is_last;
    }
    s.is_output_on = is_on;
    if (s.set_output_on_after) is_on = true;
    if (s.set_output_off_after) is_on = false;
    steps.push_back(s);
  }
  return steps;
}

std::string fixed(double value, int decimals) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, decimals);
  NDE5D_ASSERT(r.ec == std::errc());
  std::string s(buf, r.ptr);
  // A value that rounds to zero prints without its sign: "-0.000" would make
  // the same program differ by the noise of the last bit.
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string fixed3(const Eigen::Vector3d& v, int decimals, std::string_view separator) {
  std::string s = fixed(v.x(), decimals);
  s += separator;
  s += fixed(v.y(), decimals);
  s += separator;
  s += fixed(v.z(), decimals);
  return s;
}

Eigen::Vector3d position_mm(const Pose& pose) { return pose.translation() * 1000.0; }
Eigen::Vector3d degrees(const Eigen::Vector3d& a) { return a * (180.0 / std::numbers::pi); }
Eigen::Vector3d radians(const Eigen::Vector3d& a) { return a * (std::numbers::pi / 180.0); }

Pose pose_from_mm(const Eigen::Vector3d& p_mm, const Eigen::Matrix3d& R) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = p_mm / 1000.0;
  return T;
}

const std::string& file_text(const ProgramFiles& files, const std::string& name) {
  const auto it = files.find(name);
  if (it == files.end()) throw FileError(name, "missing from the program's files");
  return it->second;
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

std::string_view trim(std::string_view text) {
  const std::size_t b = text.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const std::size_t e = text.find_last_not_of(" \t");
  return text.substr(b, e - b + 1);
}

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

std::string where(const std::string& file, std::size_t line_index) {
  return file + ":" + std::to_string(line_index + 1);
}

std::vector<double> numbers_in(std::string_view text, const std::string& at) {
  std::vector<double> out;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    const bool glued = i > 0 && (is_name_char(text[i - 1]) || text[i - 1] == '.');
    if (!is_number_start(c) || glued) {
      ++i;
      continue;
    }
    std::size_t begin = i;
    if (c == '+') ++begin;
    double value = 0.0;
    const auto r = std::from_chars(text.data() + begin, text.data() + text.size(), value);
    if (r.ec != std::errc() || !std::isfinite(value)) {
      // A lone sign or point (an operator, a sentence's full stop) is not a number.
      if (c == '-' || c == '+' || c == '.') {
        ++i;
        continue;
      }
      throw FileError(at, "malformed number near '" + std::string(text.substr(i, 12)) + "'");
    }
    i = static_cast<std::size_t>(r.ptr - text.data());
    // "1.2.3" or "4e": a number glued to more of a number or a name.
    if (i < text.size() && (is_name_char(text[i]) || text[i] == '.'))
      throw FileError(at, "malformed number near '" + std::string(text.substr(begin, 12)) + "'");
    out.push_back(value);
  }
  return out;
}

std::vector<double> numbers_exactly(std::string_view text, std::size_t count,
                                    const std::string& at) {
  std::vector<double> v = numbers_in(text, at);
  if (v.size() != count)
    throw FileError(
        at, "expected " + std::to_string(count) + " numbers, found " + std::to_string(v.size()));
  return v;
}

int parse_int(std::string_view text, const std::string& at, std::string_view what) {
  const std::string_view t = trim(text);
  int value = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), value);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size())
    throw FileError(at, "malformed " + std::string(what) + " '" + std::string(t) + "'");
  return value;
}

std::vector<ReadTarget> read_line_program(const ProgramFiles& files, const std::string& file,
                                          const LineSyntax& syntax) {
  const auto lines = split_lines(file_text(files, file));
  std::vector<ReadTarget> out;
  bool is_on = false;
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const std::string at = where(file, li);
    const std::string_view line = trim(lines[li]);
    const bool is_joint = starts_with(line, syntax.joint_move);
    if (is_joint || starts_with(line, syntax.linear_move)) {
      ReadTarget t;
      t.move = is_joint ? MoveType::joint : MoveType::linear;
      t.is_output_on = is_on;
      syntax.target(line, at, t);
      out.push_back(t);
    } else if (starts_with(line, syntax.output)) {
      is_on = syntax.output_state(line, at);
    } else if (syntax.other) {
      syntax.other(line, at);
    }
  }
  return out;
}

}  // namespace nde5d::post::detail
