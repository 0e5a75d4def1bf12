#include "nde5d/nde/logs.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

#include "nde5d/core/error.hpp"
#include "nde5d/core/text.hpp"

namespace nde5d::nde {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// A comma-separated table read line by line; blank lines and lines that
// start with '#' are skipped, and every message names the file and line.
class Csv {
 public:
  Csv(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {
    if (!next()) fail("no header line");
    header_line_ = line_;
    for (std::string_view f : fields_) {
      std::string name(f);
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (name.empty()) fail("an empty column name in the header");
      if (std::find(names_.begin(), names_.end(), name) != names_.end())
        fail("column '" + name + "' appears twice in the header");
      names_.push_back(name);
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(source_, "line " + std::to_string(line_) + ": " + what);
  }
  [[nodiscard]] std::optional<size_t> column(std::string_view name) const {
    const auto it = std::find(names_.begin(), names_.end(), name);
    if (it == names_.end()) return std::nullopt;
    return static_cast<size_t>(it - names_.begin());
  }
  size_t require(std::string_view name, std::string_view what) const {
    const auto c = column(name);
    if (!c) {
      line_ = header_line_;
      fail("the header has no '" + std::string(name) + "' column (" + std::string(what) + ")");
    }
    return *c;
  }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }
  /// The next data row; false at the end. Throws for a row whose field
  /// count differs from the header's.
  bool row() {
    if (!next()) return false;
    if (fields_.size() != names_.size())
      fail("has " + std::to_string(fields_.size()) + " fields, the header has " +
           std::to_string(names_.size()));
    return true;
  }
  double number(size_t column) const {
    const std::string_view f = fields_[column];
    double v = 0;
    const char* b = f.data();
    const char* e = f.data() + f.size();
    if (b != e && *b == '+') ++b;
    const auto [p, ec] = std::from_chars(b, e, v);
    if (f.empty() || ec != std::errc() || p != e)
      fail(cat("'", f, "' in column '", names_[column], "' is not a number"));
    return v;
  }
  [[nodiscard]] size_t line() const { return line_; }

 private:
  bool next() {
    while (pos_ < text_.size()) {
      const size_t end = std::min(text_.find('\n', pos_), text_.size());
      const std::string_view l = trim(text_.substr(pos_, end - pos_));
      pos_ = end + 1;
      ++line_;
      if (l.empty() || l.front() == '#') continue;
      fields_.clear();
      size_t start = 0;
      for (;;) {
        const size_t comma = l.find(',', start);
        fields_.push_back(
            trim(l.substr(start, comma == std::string_view::npos ? l.npos : comma - start)));
        if (comma == std::string_view::npos) break;
        start = comma + 1;
      }
      return true;
    }
    return false;
  }
  std::string_view text_;
  std::string source_;
  size_t pos_ = 0;
  mutable size_t line_ = 0;
  size_t header_line_ = 0;
  std::vector<std::string_view> fields_;
  std::vector<std::string> names_;
};

// A log's time column: finite and strictly increasing, except that a row
// repeating the previous one exactly is dropped (controllers stream the
// same sample twice) and counted.
struct TimeCheck {
  double previous = -std::numeric_limits<double>::infinity();
  size_t previous_line = 0;
  /// True to keep the row, false for an exact repeat; throws otherwise.
  template <class Same>
  bool accept(const Csv& csv, double t, Same&& same_as_previous) {
    if (!std::isfinite(t)) csv.fail("time " + std::to_string(t) + " is not finite");
    if (t <= previous) {
      if (t == previous && same_as_previous()) return false;
      csv.fail(
          "time " + std::to_string(t) + " s is not after " + std::to_string(previous) +
          " s on line " + std::to_string(previous_line) +
          (t == previous ? " (a repeated time with another pose)" : " (the log is not sorted)"));
    }
    previous = t;
    previous_line = csv.line();
    return true;
  }
};

// The rows of a timed log: `t` and N finite numbers each, strictly
// increasing in t; `make` turns the numbers into a row, and a row that
// repeats the one before it (`same`, at the same time) is dropped and counted.
template <size_t N, class Row, class Make, class Same>
void read_timed(Csv& csv, const std::array<std::string_view, N>& names, std::string_view what,
                std::vector<double>& times, std::vector<Row>& rows, size_t& repeated, Make&& make,
                Same&& same) {
  const size_t ct = csv.require("t", what);
  std::array<size_t, N> c{};
  for (size_t k = 0; k < N; ++k) c[k] = csv.require(names[k], what);
  TimeCheck time;
  while (csv.row()) {
    const double t = csv.number(ct);
    std::array<double, N> v{};
    for (size_t k = 0; k < N; ++k) {
      v[k] = csv.number(c[k]);
      if (!std::isfinite(v[k])) csv.fail(cat("column '", names[k], "' is not finite"));
    }
    Row row = make(v);
    if (!time.accept(csv, t, [&] { return same(row, rows.back()); })) {
      ++repeated;
      continue;
    }
    times.push_back(t);
    rows.push_back(std::move(row));
  }
  if (times.empty()) csv.fail("the log has no rows");
}

}  // namespace

PoseLogKind pose_log_kind(std::string_view text, const std::string& source) {
  const Csv csv(text, source);
  if (csv.column("j1")) return PoseLogKind::joints;
  if (csv.column("qw")) return PoseLogKind::poses;
  csv.fail("a pose log's header is t,x,y,z,qw,qx,qy,qz or t,j1,j2,j3,j4,j5,j6");
}

PoseLog parse_pose_log(std::string_view text, const std::string& source) {
  Csv csv(text, source);
  PoseLog log;
  read_timed<7>(
      csv, {"x", "y", "z", "qw", "qx", "qy", "qz"}, "a pose log is t,x,y,z,qw,qx,qy,qz", log.t_s,
      log.T_world_tool, log.repeated_rows,
      [&](const std::array<double, 7>& v) {
        Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
        if (std::abs(q.norm() - 1.0) > 1e-3)
          csv.fail(
              cat("the quaternion (qw,qx,qy,qz) has norm ", std::to_string(q.norm()), ", not 1"));
        q.normalize();
        Pose T = Pose::Identity();
        T.linear() = q.toRotationMatrix();
        T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
        return T;
      },
      [](const Pose& a, const Pose& b) { return a.isApprox(b, 1e-12); });
  return log;
}

JointLog parse_joint_log(std::string_view text, const std::string& source) {
  Csv csv(text, source);
  JointLog log;
  read_timed<6>(
      csv, {"j1", "j2", "j3", "j4", "j5", "j6"}, "a joint log is t,j1,j2,j3,j4,j5,j6 in degrees",
      log.t_s, log.joints_rad, log.repeated_rows,
      [](const std::array<double, 6>& degrees) {
        std::array<double, 6> q{};
        for (size_t k = 0; k < 6; ++k) q[k] = degrees[k] * M_PI / 180.0;
        return q;
      },
      [](const std::array<double, 6>& a, const std::array<double, 6>& b) { return a == b; });
  return log;
}

Readings parse_readings(std::string_view text, const std::string& source) {
  Csv csv(text, source);
  const auto ct = csv.column("t");
  const auto cw = csv.column("waypoint");
  if (ct && cw) csv.fail("a readings file has a 't' or a 'waypoint' column, not both");
  if (!ct && !cw)
    csv.fail("a readings file needs a 't' column (s) or a 'waypoint' column (toolpath index)");
  const auto cg = csv.column("trigger");
  Readings r;
  r.is_by_waypoint = cw.has_value();
  std::vector<size_t> channel_columns;
  for (size_t k = 0; k < csv.names().size(); ++k) {
    if (k == (ct ? *ct : *cw) || (cg && k == *cg)) continue;
    channel_columns.push_back(k);
    r.channels.push_back(csv.names()[k]);
  }
  if (r.channels.empty()) csv.fail("the header has no channel column besides time and trigger");
  while (csv.row()) {
    if (ct) {
      const double t = csv.number(*ct);
      if (!std::isfinite(t)) csv.fail("time is not finite");
      r.t_s.push_back(t);
    } else {
      const double w = csv.number(*cw);
      if (!(w >= 0) || w != std::floor(w) || w > 9e15)
        csv.fail("waypoint '" + std::to_string(w) + "' is not a toolpath index");
      r.waypoint.push_back(static_cast<long long>(w));
    }
    if (cg) {
      const double g = csv.number(*cg);
      if (g != 0 && g != 1) csv.fail("trigger must be 0 or 1");
      r.trigger.push_back(static_cast<signed char>(g));
    }
    for (size_t k : channel_columns) r.values.push_back(csv.number(k));
    r.line.push_back(csv.line());
  }
  if (r.line.empty()) csv.fail("the readings file has no rows");
  return r;
}

std::vector<double> parse_times_csv(std::string_view text, const std::string& source) {
  Csv csv(text, source);
  const size_t ct = csv.require("t", "the time stamps (s)");
  std::vector<double> t;
  while (csv.row()) {
    t.push_back(csv.number(ct));
    if (!std::isfinite(t.back())) csv.fail("time is not finite");
  }
  if (t.empty()) csv.fail("no rows");
  return t;
}

}  // namespace nde5d::nde
