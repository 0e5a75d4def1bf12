#include "nde5d/nde/logs.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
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

}  // namespace

// A text in blocks of whole lines: from memory, or from a file read a block
// at a time, so a log of any length is read in bounded memory.
class LineBlocks {
 public:
  LineBlocks(std::string_view text, std::string source, size_t block_bytes)
      : text_(text), source_(std::move(source)), block_bytes_(block_bytes) {}
  LineBlocks(const std::filesystem::path& file, size_t block_bytes)
      : file_(std::fopen(file.c_str(), "rb")), source_(file.string()), block_bytes_(block_bytes) {
    if (!file_) throw FileError(source_, "cannot open for reading");
  }
  LineBlocks(const LineBlocks&) = delete;
  LineBlocks& operator=(const LineBlocks&) = delete;
  ~LineBlocks() {
    if (file_) std::fclose(file_);
  }
  [[nodiscard]] const std::string& source() const { return source_; }

  /// The next block (whole lines, the last one perhaps without its '\n') and
  /// the number of its first line; false at the end.
  bool next(std::string_view& block, size_t& first_line) {
    first_line = next_line_;
    if (!file_) {
      if (pos_ >= text_.size()) return false;
      size_t end = std::min(text_.size(), pos_ + block_bytes_);
      if (end < text_.size()) {
        const size_t nl = text_.find('\n', end - 1);
        end = nl == std::string_view::npos ? text_.size() : nl + 1;
      }
      block = text_.substr(pos_, end - pos_);
      pos_ = end;
    } else {
      buffer_.erase(0, consumed_);
      consumed_ = 0;
      size_t nl = buffer_.rfind('\n');
      while (!eof_ && (nl == std::string::npos || buffer_.size() < block_bytes_)) {
        const size_t have = buffer_.size();
        buffer_.resize(have + block_bytes_);
        const size_t got = std::fread(buffer_.data() + have, 1, block_bytes_, file_);
        buffer_.resize(have + got);
        if (got < block_bytes_) {
          if (std::ferror(file_)) throw FileError(source_, "read failed");
          eof_ = true;
        }
        nl = buffer_.rfind('\n');
      }
      if (buffer_.empty()) return false;
      consumed_ = eof_ ? buffer_.size() : nl + 1;
      block = std::string_view(buffer_).substr(0, consumed_);
    }
    next_line_ += static_cast<size_t>(std::count(block.begin(), block.end(), '\n'));
    return true;
  }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  size_t consumed_ = 0;
  bool eof_ = false;
  std::string source_;
  size_t block_bytes_;
  size_t next_line_ = 1;
};

namespace {

// The lines of a piece of a CSV, row by row; blank lines and lines that
// start with '#' are skipped, and every message names the file and line.
class CsvRows {
 public:
  CsvRows(std::string_view text, size_t first_line, const std::string& source,
          const std::vector<std::string>& names)
      : text_(text), line_(first_line - 1), source_(source), names_(names) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(source_, "line " + std::to_string(line_) + ": " + what);
  }
  /// The next line's fields, whatever their count; false at the end.
  bool line() {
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
  /// The next data row; false at the end. Throws for a row whose field
  /// count differs from the header's.
  bool row() {
    if (!line()) return false;
    if (fields_.size() != names_.size())
      fail("has " + std::to_string(fields_.size()) + " fields, the header has " +
           std::to_string(names_.size()));
    return true;
  }
  [[nodiscard]] double number(size_t column) const {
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
  [[nodiscard]] size_t line_number() const { return line_; }
  [[nodiscard]] const std::vector<std::string_view>& fields() const { return fields_; }
  /// What is left of the text after the current line.
  [[nodiscard]] std::string_view rest() const {
    return pos_ < text_.size() ? text_.substr(pos_) : std::string_view();
  }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t line_;
  const std::string& source_;
  const std::vector<std::string>& names_;
  std::vector<std::string_view> fields_;
};

// The rows one piece of a block parsed into, and the first error in it.
template <class Chunk>
struct Piece {
  Chunk rows;
  std::vector<size_t> lines;
  std::exception_ptr error;
};

}  // namespace

// A CSV read a block at a time: the header, then each block's rows parsed
// in pieces on every core; errors are raised in file order.
class CsvBlocks {
 public:
  CsvBlocks(std::unique_ptr<LineBlocks> blocks) : blocks_(std::move(blocks)) {
    static const std::vector<std::string> none;
    size_t first = 1;
    while (blocks_->next(pending_, first)) {
      CsvRows rows(pending_, first, source(), none);
      if (!rows.line()) continue;
      header_line_ = rows.line_number();
      for (std::string_view f : rows.fields()) {
        std::string name(f);
        std::transform(name.begin(), name.end(), name.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (name.empty()) fail_header("an empty column name in the header");
        if (std::find(names_.begin(), names_.end(), name) != names_.end())
          fail_header("column '" + name + "' appears twice in the header");
        names_.push_back(name);
      }
      pending_ = rows.rest();
      pending_line_ = header_line_ + 1;
      return;
    }
    throw FileError(source(), "line 1: no header line");
  }
  [[nodiscard]] const std::string& source() const { return blocks_->source(); }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }
  [[noreturn]] void fail_header(const std::string& what) const {
    throw FileError(source(), "line " + std::to_string(header_line_) + ": " + what);
  }
  [[nodiscard]] std::optional<size_t> column(std::string_view name) const {
    const auto it = std::find(names_.begin(), names_.end(), name);
    if (it == names_.end()) return std::nullopt;
    return static_cast<size_t>(it - names_.begin());
  }
  size_t require(std::string_view name, std::string_view what) const {
    const auto c = column(name);
    if (!c)
      fail_header("the header has no '" + std::string(name) + "' column (" + std::string(what) +
                  ")");
    return *c;
  }
  [[nodiscard]] size_t last_line() const { return pending_line_ - 1; }

  /// The next block's rows in pieces, in file order; `parse(rows, chunk)`
  /// appends the row `rows` stands on to `chunk`. Pieces after the first
  /// with an error are dropped; false at the end.
  template <class Chunk, class Parse>
  bool next(std::vector<Piece<Chunk>>& pieces, Parse&& parse) {
    std::string_view block = pending_;
    size_t first = pending_line_;
    pending_ = {};
    if (block.empty() && !blocks_->next(block, first)) return false;
    pending_line_ = first + static_cast<size_t>(std::count(block.begin(), block.end(), '\n'));
    // Pieces of about 256 kB at line ends, each with its first line's number.
    std::vector<std::pair<std::string_view, size_t>> parts;
    for (size_t pos = 0, line = first; pos < block.size();) {
      size_t end = std::min(block.size(), pos + (size_t{1} << 18));
      if (end < block.size()) {
        const size_t nl = block.find('\n', end - 1);
        end = nl == std::string_view::npos ? block.size() : nl + 1;
      }
      const std::string_view part = block.substr(pos, end - pos);
      parts.emplace_back(part, line);
      line += static_cast<size_t>(std::count(part.begin(), part.end(), '\n'));
      pos = end;
    }
    pieces.assign(parts.size(), {});
    tbb::parallel_for(size_t{0}, parts.size(), [&](size_t i) {
      CsvRows rows(parts[i].first, parts[i].second, source(), names_);
      try {
        while (rows.row()) {
          parse(rows, pieces[i].rows);
          pieces[i].lines.push_back(rows.line_number());
        }
      } catch (...) {
        pieces[i].error = std::current_exception();
      }
    });
    for (size_t i = 0; i < pieces.size(); ++i)
      if (pieces[i].error) {
        pieces.resize(i + 1);
        break;
      }
    return true;
  }

 private:
  std::unique_ptr<LineBlocks> blocks_;
  std::vector<std::string> names_;
  size_t header_line_ = 1;
  std::string_view pending_;
  size_t pending_line_ = 1;
};

namespace {

// A log's time column: finite and strictly increasing, except that a row
// repeating the previous one exactly is dropped (controllers stream the
// same sample twice) and counted. Kept across blocks.
struct TimeCheck {
  double previous = -std::numeric_limits<double>::infinity();
  size_t previous_line = 0;
  /// True to keep the row, false for an exact repeat; throws otherwise.
  template <class Same>
  bool accept(const std::string& source, size_t line, double t, Same&& same_as_previous) {
    if (t <= previous) {
      if (t == previous && same_as_previous()) return false;
      throw FileError(source, "line " + std::to_string(line) + ": time " + std::to_string(t) +
                                  " s is not after " + std::to_string(previous) + " s on line " +
                                  std::to_string(previous_line) +
                                  (t == previous ? " (a repeated time with another pose)"
                                                 : " (the log is not sorted)"));
    }
    previous = t;
    previous_line = line;
    return true;
  }
};

// The rows of a timed log as parsed: times, and one row per time.
template <class Row>
struct Timed {
  std::vector<double> t_s;
  std::vector<Row> rows;
};

// One row of a timed log: `t` and N finite numbers, made a Row by `make`.
template <size_t N, class Row, class Make>
auto timed_row(size_t ct, const std::array<size_t, N>& c,
               const std::array<std::string_view, N>& names, Make make) {
  return [=](const CsvRows& csv, Timed<Row>& out) {
    const double t = csv.number(ct);
    if (!std::isfinite(t)) csv.fail("time " + std::to_string(t) + " is not finite");
    std::array<double, N> v{};
    for (size_t k = 0; k < N; ++k) {
      v[k] = csv.number(c[k]);
      if (!std::isfinite(v[k])) csv.fail(cat("column '", names[k], "' is not finite"));
    }
    out.rows.push_back(make(csv, v));
    out.t_s.push_back(t);
  };
}

// The next block's rows, in order and time-checked, into (times, rows);
// an exact repeat of the row before is dropped and counted. The check runs
// on the times alone, in order; the rows are then copied on every core.
// False at the end.
template <class Row, class Parse, class Same>
bool next_timed(CsvBlocks& csv, TimeCheck& time, std::optional<Row>& last,
                std::vector<double>& times, std::vector<Row>& rows, size_t& repeated, Parse&& parse,
                Same&& same) {
  times.clear();
  rows.clear();
  repeated = 0;
  std::vector<Piece<Timed<Row>>> pieces;
  while (times.empty()) {
    if (!csv.next(pieces, parse)) return false;
    std::vector<std::vector<char>> keep(pieces.size());
    std::vector<size_t> offset(pieces.size() + 1, 0);
    const Row* previous = last ? &*last : nullptr;
    std::exception_ptr error;
    for (size_t p = 0; p < pieces.size() && !error; ++p) {
      Piece<Timed<Row>>& piece = pieces[p];
      keep[p].assign(piece.rows.t_s.size(), 0);
      try {
        for (size_t i = 0; i < piece.rows.t_s.size(); ++i) {
          const Row& row = piece.rows.rows[i];
          if (!time.accept(csv.source(), piece.lines[i], piece.rows.t_s[i],
                           [&] { return previous && same(row, *previous); })) {
            ++repeated;
            continue;
          }
          keep[p][i] = 1;
          previous = &row;
        }
      } catch (...) {
        error = std::current_exception();
      }
      if (!error) error = piece.error;
      offset[p + 1] =
          offset[p] + static_cast<size_t>(std::count(keep[p].begin(), keep[p].end(), 1));
    }
    if (error) std::rethrow_exception(error);
    times.resize(offset.back());
    rows.resize(offset.back());
    tbb::parallel_for(size_t{0}, pieces.size(), [&](size_t p) {
      size_t at = offset[p];
      for (size_t i = 0; i < keep[p].size(); ++i)
        if (keep[p][i]) {
          times[at] = pieces[p].rows.t_s[i];
          rows[at++] = pieces[p].rows.rows[i];
        }
    });
    if (!rows.empty()) last = rows.back();
  }
  return true;
}

}  // namespace

struct PoseLogReader::Impl {
  CsvBlocks csv;
  PoseLogKind kind;
  TimeCheck time;
  size_t rows = 0;
  std::optional<Pose> last_pose;
  std::optional<std::array<double, 6>> last_joints;
  explicit Impl(std::unique_ptr<LineBlocks> blocks) : csv(std::move(blocks)) {
    if (csv.column("j1"))
      kind = PoseLogKind::joints;
    else if (csv.column("qw"))
      kind = PoseLogKind::poses;
    else
      csv.fail_header("a pose log's header is t,x,y,z,qw,qx,qy,qz or t,j1,j2,j3,j4,j5,j6");
  }
  void no_rows_at_end(bool more) const {
    if (!more && rows == 0)
      throw FileError(csv.source(),
                      "line " + std::to_string(csv.last_line()) + ": the log has no rows");
  }
};

PoseLogReader::PoseLogReader(const std::filesystem::path& file, size_t block_bytes)
    : impl_(std::make_unique<Impl>(std::make_unique<LineBlocks>(file, block_bytes))) {}
PoseLogReader::PoseLogReader(std::string_view text, std::string source, size_t block_bytes)
    : impl_(std::make_unique<Impl>(
          std::make_unique<LineBlocks>(text, std::move(source), block_bytes))) {}
PoseLogReader::~PoseLogReader() = default;
PoseLogKind PoseLogReader::kind() const { return impl_->kind; }

bool PoseLogReader::next(PoseLog& chunk) {
  Impl& s = *impl_;
  constexpr std::array<std::string_view, 7> names = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  const size_t ct = s.csv.require("t", "a pose log is t,x,y,z,qw,qx,qy,qz");
  std::array<size_t, 7> c{};
  for (size_t k = 0; k < 7; ++k)
    c[k] = s.csv.require(names[k], "a pose log is t,x,y,z,qw,qx,qy,qz");
  const auto parse =
      timed_row<7, Pose>(ct, c, names, [](const CsvRows& csv, const std::array<double, 7>& v) {
        Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
        if (std::abs(q.norm() - 1.0) > 1e-3)
          csv.fail(
              cat("the quaternion (qw,qx,qy,qz) has norm ", std::to_string(q.norm()), ", not 1"));
        q.normalize();
        Pose T = Pose::Identity();
        T.linear() = q.toRotationMatrix();
        T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
        return T;
      });
  const bool more =
      next_timed(s.csv, s.time, s.last_pose, chunk.t_s, chunk.T_world_tool, chunk.repeated_rows,
                 parse, [](const Pose& a, const Pose& b) { return a.isApprox(b, 1e-12); });
  s.rows += chunk.t_s.size();
  s.no_rows_at_end(more);
  return more;
}

bool PoseLogReader::next(JointLog& chunk) {
  Impl& s = *impl_;
  constexpr std::array<std::string_view, 6> names = {"j1", "j2", "j3", "j4", "j5", "j6"};
  const size_t ct = s.csv.require("t", "a joint log is t,j1,j2,j3,j4,j5,j6 in degrees");
  std::array<size_t, 6> c{};
  for (size_t k = 0; k < 6; ++k)
    c[k] = s.csv.require(names[k], "a joint log is t,j1,j2,j3,j4,j5,j6 in degrees");
  const auto parse = timed_row<6, std::array<double, 6>>(
      ct, c, names, [](const CsvRows&, const std::array<double, 6>& degrees) {
        std::array<double, 6> q{};
        for (size_t k = 0; k < 6; ++k) q[k] = degrees[k] * M_PI / 180.0;
        return q;
      });
  const bool more = next_timed(
      s.csv, s.time, s.last_joints, chunk.t_s, chunk.joints_rad, chunk.repeated_rows, parse,
      [](const std::array<double, 6>& a, const std::array<double, 6>& b) { return a == b; });
  s.rows += chunk.t_s.size();
  s.no_rows_at_end(more);
  return more;
}

PoseLogKind pose_log_kind(std::string_view text, const std::string& source) {
  return PoseLogReader(text, source).kind();
}

PoseLog parse_pose_log(std::string_view text, const std::string& source) {
  PoseLogReader reader(text, source);
  PoseLog log, chunk;
  while (reader.next(chunk)) {
    log.t_s.insert(log.t_s.end(), chunk.t_s.begin(), chunk.t_s.end());
    log.T_world_tool.insert(log.T_world_tool.end(), chunk.T_world_tool.begin(),
                            chunk.T_world_tool.end());
    log.repeated_rows += chunk.repeated_rows;
  }
  return log;
}

JointLog parse_joint_log(std::string_view text, const std::string& source) {
  PoseLogReader reader(text, source);
  JointLog log, chunk;
  while (reader.next(chunk)) {
    log.t_s.insert(log.t_s.end(), chunk.t_s.begin(), chunk.t_s.end());
    log.joints_rad.insert(log.joints_rad.end(), chunk.joints_rad.begin(), chunk.joints_rad.end());
    log.repeated_rows += chunk.repeated_rows;
  }
  return log;
}

namespace {

// `from`'s rows after `to`'s (the same channels).
void append_rows(Readings& to, const Readings& from) {
  auto append = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
  append(to.t_s, from.t_s);
  append(to.waypoint, from.waypoint);
  append(to.trigger, from.trigger);
  append(to.values, from.values);
  append(to.line, from.line);
}

}  // namespace

struct ReadingsReader::Impl {
  CsvBlocks csv;
  std::optional<size_t> ct, cw, cg;
  std::vector<size_t> channel_columns;
  std::vector<std::string> channels;
  size_t rows = 0;
  explicit Impl(std::unique_ptr<LineBlocks> blocks) : csv(std::move(blocks)) {
    ct = csv.column("t");
    cw = csv.column("waypoint");
    if (ct && cw) csv.fail_header("a readings file has a 't' or a 'waypoint' column, not both");
    if (!ct && !cw)
      csv.fail_header(
          "a readings file needs a 't' column (s) or a 'waypoint' column (toolpath index)");
    cg = csv.column("trigger");
    for (size_t k = 0; k < csv.names().size(); ++k) {
      if (k == (ct ? *ct : *cw) || (cg && k == *cg)) continue;
      channel_columns.push_back(k);
      channels.push_back(csv.names()[k]);
    }
    if (channels.empty())
      csv.fail_header("the header has no channel column besides time and trigger");
  }
};

ReadingsReader::ReadingsReader(const std::filesystem::path& file, size_t block_bytes)
    : impl_(std::make_unique<Impl>(std::make_unique<LineBlocks>(file, block_bytes))) {}
ReadingsReader::ReadingsReader(std::string_view text, std::string source, size_t block_bytes)
    : impl_(std::make_unique<Impl>(
          std::make_unique<LineBlocks>(text, std::move(source), block_bytes))) {}
ReadingsReader::~ReadingsReader() = default;
const std::vector<std::string>& ReadingsReader::channels() const { return impl_->channels; }
bool ReadingsReader::is_by_waypoint() const { return impl_->cw.has_value(); }

bool ReadingsReader::next(Readings& chunk) {
  Impl& s = *impl_;
  chunk = Readings{};
  chunk.channels = s.channels;
  chunk.is_by_waypoint = is_by_waypoint();
  const auto parse = [&s](const CsvRows& csv, Readings& r) {
    if (s.ct) {
      const double t = csv.number(*s.ct);
      if (!std::isfinite(t)) csv.fail("time is not finite");
      r.t_s.push_back(t);
    } else {
      const double w = csv.number(*s.cw);
      if (!(w >= 0) || w != std::floor(w) || w > 9e15)
        csv.fail("waypoint '" + std::to_string(w) + "' is not a toolpath index");
      r.waypoint.push_back(static_cast<long long>(w));
    }
    if (s.cg) {
      const double g = csv.number(*s.cg);
      if (g != 0 && g != 1) csv.fail("trigger must be 0 or 1");
      r.trigger.push_back(static_cast<signed char>(g));
    }
    for (size_t k : s.channel_columns) r.values.push_back(csv.number(k));
  };
  std::vector<Piece<Readings>> pieces;
  bool more = false;
  while (chunk.line.empty() && (more = s.csv.next(pieces, parse))) {
    for (Piece<Readings>& p : pieces) {
      p.rows.line = std::move(p.lines);
      append_rows(chunk, p.rows);
      if (p.error) std::rethrow_exception(p.error);
    }
  }
  s.rows += chunk.size();
  if (!more && s.rows == 0)
    throw FileError(s.csv.source(), "line " + std::to_string(s.csv.last_line()) +
                                        ": the readings file has no rows");
  return more;
}

Readings parse_readings(std::string_view text, const std::string& source) {
  ReadingsReader reader(text, source);
  Readings all, chunk;
  all.channels = reader.channels();
  all.is_by_waypoint = reader.is_by_waypoint();
  while (reader.next(chunk)) {
    append_rows(all, chunk);
  }
  return all;
}

std::vector<double> parse_times_csv(std::string_view text, const std::string& source) {
  CsvBlocks csv(std::make_unique<LineBlocks>(text, source, size_t{8} << 20));
  const size_t ct = csv.require("t", "the time stamps (s)");
  std::vector<double> t;
  std::vector<Piece<std::vector<double>>> pieces;
  const auto parse = [ct](const CsvRows& rows, std::vector<double>& out) {
    out.push_back(rows.number(ct));
    if (!std::isfinite(out.back())) rows.fail("time is not finite");
  };
  while (csv.next(pieces, parse))
    for (Piece<std::vector<double>>& p : pieces) {
      t.insert(t.end(), p.rows.begin(), p.rows.end());
      if (p.error) std::rethrow_exception(p.error);
    }
  if (t.empty()) throw FileError(source, "line " + std::to_string(csv.last_line()) + ": no rows");
  return t;
}

}  // namespace nde5d::nde
