#include "nde5d/order/tsplib.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "nde5d/core/error.hpp"

namespace nde5d::order {

namespace {

// Reads a text file line by line, counting lines (1-based) so every error
// names the line at fault.
class LineReader {
 public:
  explicit LineReader(const std::filesystem::path& path) : path_(path.string()), in_(path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw FileError(path_, "is a directory");
    if (!in_) throw FileError(path_, "cannot open for reading");
  }

  /// The next line with its '\r' and surrounding blanks removed; nullopt at
  /// the end of the file.
  std::optional<std::string_view> next() {
    if (!std::getline(in_, line_)) {
      if (in_.bad()) throw FileError(path_, "line " + std::to_string(number_ + 1) + ": read error");
      return std::nullopt;
    }
    ++number_;
    return trim(line_);
  }

  [[nodiscard]] int number() const { return number_; }

  /// An error at the current line (or line 1 before any line was read).
  [[nodiscard]] FileError error(const std::string& what) const {
    return error_at(std::max(number_, 1), what);
  }
  [[nodiscard]] FileError error_at(int line, const std::string& what) const {
    return FileError(path_, "line " + std::to_string(line) + ": " + what);
  }

  static std::string_view trim(std::string_view s) {
    const auto is_blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
    return s;
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  int number_ = 0;
};

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

/// `KEY : VALUE`, `KEY: VALUE`, `KEY:VALUE` or a bare `KEY` (a section
/// keyword); the key upper-cased.
std::pair<std::string, std::string_view> split_keyword(std::string_view line) {
  const size_t colon = line.find(':');
  if (colon == std::string_view::npos) return {upper(line), {}};
  return {upper(LineReader::trim(line.substr(0, colon))), LineReader::trim(line.substr(colon + 1))};
}

/// `text` for an error message, cut to a readable length.
std::string quoted(std::string_view text) {
  constexpr size_t kMax = 60;
  return "'" + std::string(text.substr(0, kMax)) + (text.size() > kMax ? "...'" : "'");
}

std::vector<std::string_view> split_tokens(std::string_view line);

/// A header line's keyword as written: up to the colon or the first blank.
std::string_view first_word(std::string_view line) {
  const std::vector<std::string_view> words = split_tokens(line.substr(0, line.find(':')));
  return words.empty() ? line.substr(0, 1) : words.front();
}

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

/// A whole token as an integer, or nullopt.
std::optional<long long> parse_integer(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  long long value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size() || token.empty()) return std::nullopt;
  return value;
}

enum class NumberStatus { ok, malformed, non_finite };

/// A whole token as a finite double: integers, decimals, scientific notation.
NumberStatus parse_number(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return NumberStatus::malformed;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (end != token.data() + token.size()) return NumberStatus::malformed;
  if (ec == std::errc::result_out_of_range) return NumberStatus::non_finite;
  if (ec != std::errc()) return NumberStatus::malformed;
  return std::isfinite(value) ? NumberStatus::ok : NumberStatus::non_finite;
}

/// The first repeated id (by the line of its second appearance), if any.
struct IdAt {
  long long id;
  int line;
};
std::optional<std::pair<IdAt, int>> find_repeat(std::vector<IdAt> ids) {
  std::stable_sort(ids.begin(), ids.end(),
                   [](const IdAt& a, const IdAt& b) { return a.id < b.id; });
  std::optional<std::pair<IdAt, int>> first;  // (repeat, line of the earlier one)
  for (size_t k = 1; k < ids.size(); ++k)
    if (ids[k].id == ids[k - 1].id && (!first || ids[k].line < first->first.line))
      first = std::pair(ids[k], ids[k - 1].line);
  return first;
}

std::optional<int> parse_dimension(std::string_view value) {
  const std::optional<long long> n = parse_integer(value);
  if (!n || *n < 1 || *n > INT_MAX) return std::nullopt;
  return static_cast<int>(*n);
}

// TSPLIB 95 distance functions (Reinelt, "TSPLIB 95", section 2).
double nint(double x) { return std::floor(x + 0.5); }  // (int)(x + 0.5) for x >= 0

Cost planar_cost(const std::vector<Eigen::Vector3d>& coordinates, const std::string& type) {
  auto xy = std::make_shared<std::vector<Eigen::Vector2d>>();
  xy->reserve(coordinates.size());
  for (const Eigen::Vector3d& c : coordinates) xy->emplace_back(c.x(), c.y());
  Cost::Function fn;
  if (type == "EUC_2D") {
    fn = [xy](int i, int j) {
      return nint(((*xy)[static_cast<size_t>(i)] - (*xy)[static_cast<size_t>(j)]).norm());
    };
  } else if (type == "CEIL_2D") {
    fn = [xy](int i, int j) {
      return std::ceil(((*xy)[static_cast<size_t>(i)] - (*xy)[static_cast<size_t>(j)]).norm());
    };
  } else {  // ATT: pseudo-Euclidean, rounded up whenever nint rounded down
    fn = [xy](int i, int j) {
      const double r = std::sqrt(
          ((*xy)[static_cast<size_t>(i)] - (*xy)[static_cast<size_t>(j)]).squaredNorm() / 10.0);
      const double t = nint(r);
      return t < r ? t + 1.0 : t;
    };
  }
  return Cost::custom(coordinates, std::move(fn));
}

// GEO: x is latitude, y longitude, both DDD.MM (degrees and minutes).
double geo_radians(double x) {
  constexpr double kPi = 3.141592;  // TSPLIB's own truncated value, part of its definition
  const double deg = std::trunc(x);
  const double min = x - deg;
  return kPi * (deg + 5.0 * min / 3.0) / 180.0;
}

Cost geo_cost(const std::vector<Eigen::Vector3d>& coordinates) {
  // (latitude, longitude) in radians, computed once.
  auto lat_long = std::make_shared<std::vector<Eigen::Vector2d>>();
  std::vector<Eigen::Vector3d> on_sphere;
  lat_long->reserve(coordinates.size());
  on_sphere.reserve(coordinates.size());
  for (const Eigen::Vector3d& c : coordinates) {
    const double lat = geo_radians(c.x());
    const double lon = geo_radians(c.y());
    lat_long->emplace_back(lat, lon);
    on_sphere.emplace_back(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
                           std::sin(lat));
  }
  Cost::Function fn = [lat_long](int i, int j) {
    // TSPLIB gives every distinct pair at least 1 km (the "+ 1"), but a stop
    // never costs anything to reach from itself.
    if (i == j) return 0.0;
    constexpr double kRrr = 6378.388;
    const Eigen::Vector2d& a = (*lat_long)[static_cast<size_t>(i)];
    const Eigen::Vector2d& b = (*lat_long)[static_cast<size_t>(j)];
    const double q1 = std::cos(a.y() - b.y());
    const double q2 = std::cos(a.x() - b.x());
    const double q3 = std::cos(a.x() + b.x());
    // Clamped: coincident points can round just past 1 and acos would be NaN.
    const double c = std::clamp(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0);
    return std::trunc(kRrr * std::acos(c) + 1.0);
  };
  return Cost::custom(std::move(on_sphere), std::move(fn));
}

}  // namespace

TsplibInstance read_tsplib(const std::filesystem::path& path) {
  LineReader in(path);
  TsplibInstance inst;
  std::optional<int> dimension;
  bool has_name = false, has_type = false, has_section = false;

  // Header: keywords until NODE_COORD_SECTION.
  bool saw_content = false;
  while (const std::optional<std::string_view> line = in.next()) {
    if (line->empty()) continue;
    saw_content = true;
    const auto keyword = split_keyword(*line);
    const std::string& key = keyword.first;
    const std::string_view value = keyword.second;
    const auto once = [&](bool& seen) {
      if (seen) throw in.error("repeated " + key);
      seen = true;
    };
    if (key == "NAME") {
      once(has_name);
      inst.name = std::string(value);
    } else if (key == "COMMENT" || key == "EDGE_WEIGHT_FORMAT" || key == "DISPLAY_DATA_TYPE") {
      // Any number of COMMENT lines; the other two matter only for EXPLICIT
      // weights or for drawing. Nothing we use.
    } else if (key == "TYPE") {
      once(has_type);
      const std::string type = upper(value);
      if (type != "TSP")
        throw in.error("TYPE " + std::string(value) +
                       " is not supported (only symmetric TSP; not ATSP, HCP, SOP, CVRP or TOUR)");
    } else if (key == "DIMENSION") {
      if (dimension) throw in.error("repeated DIMENSION");
      dimension = parse_dimension(value);
      if (!dimension) throw in.error("DIMENSION must be a positive integer, got " + quoted(value));
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (!inst.edge_weight_type.empty()) throw in.error("repeated EDGE_WEIGHT_TYPE");
      const std::string type = upper(value);
      if (type != "EUC_2D" && type != "CEIL_2D" && type != "ATT" && type != "GEO")
        throw in.error("EDGE_WEIGHT_TYPE " + std::string(value) +
                       " is not supported (EUC_2D, CEIL_2D, ATT or GEO)");
      inst.edge_weight_type = type;
    } else if (key == "NODE_COORD_TYPE") {
      if (upper(value) != "TWOD_COORDS")
        throw in.error("NODE_COORD_TYPE " + std::string(value) +
                       " is not supported (TWOD_COORDS only)");
    } else if (key == "NODE_COORD_SECTION") {
      if (!dimension) throw in.error("missing DIMENSION before NODE_COORD_SECTION");
      if (inst.edge_weight_type.empty())
        throw in.error("missing EDGE_WEIGHT_TYPE before NODE_COORD_SECTION");
      has_section = true;
      break;
    } else if (key == "EOF") {
      break;
    } else if (key.ends_with("_SECTION")) {
      throw in.error(key + " is not supported (NODE_COORD_SECTION only)");
    } else {
      throw in.error("unknown keyword " + quoted(first_word(*line)));
    }
  }
  if (!saw_content) throw in.error("empty file");
  if (!has_section) throw in.error("no NODE_COORD_SECTION before the end of the file");

  // NODE_COORD_SECTION: `id x y`, ids 1..DIMENSION in any order.
  const int n = *dimension;
  struct Node {
    IdAt id;
    Eigen::Vector3d xyz;
  };
  std::vector<Node> nodes;
  nodes.reserve(static_cast<size_t>(std::min(n, 1 << 20)));
  int end_line = in.number();  // where the section ended, for a short count
  while (const std::optional<std::string_view> line = in.next()) {
    end_line = in.number();
    if (line->empty()) continue;
    const std::vector<std::string_view> tokens = split_tokens(*line);
    if (!parse_integer(tokens[0])) {
      if (split_keyword(*line).first == "EOF") break;
      throw in.error("expected 'id x y' or EOF, got " + quoted(*line));
    }
    if (tokens.size() != 3)
      throw in.error("expected 'id x y' (3 fields), got " + std::to_string(tokens.size()) + ": " +
                     quoted(*line));
    const long long id = *parse_integer(tokens[0]);
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
    for (int k = 0; k < 2; ++k) {
      const std::string_view token = tokens[static_cast<size_t>(k) + 1];
      const NumberStatus status = parse_number(token, xyz[k]);
      if (status == NumberStatus::non_finite)
        throw in.error("non-finite coordinate " + quoted(token));
      if (status != NumberStatus::ok) throw in.error("malformed coordinate " + quoted(token));
    }
    if (static_cast<long long>(nodes.size()) == n)
      throw in.error("more nodes than DIMENSION (" + std::to_string(n) + ")");
    if (id < 1 || id > n)
      throw in.error("node id " + std::to_string(id) + " is outside 1.." + std::to_string(n) +
                     " (DIMENSION is " + std::to_string(n) + ")");
    nodes.push_back({{id, in.number()}, xyz});
  }

  std::vector<IdAt> ids;
  ids.reserve(nodes.size());
  for (const Node& node : nodes) ids.push_back(node.id);
  if (const auto repeat = find_repeat(std::move(ids)))
    throw in.error_at(repeat->first.line, "repeated node id " + std::to_string(repeat->first.id) +
                                              " (first on line " + std::to_string(repeat->second) +
                                              ")");
  if (static_cast<int>(nodes.size()) != n)
    throw in.error_at(std::max(end_line, 1), "NODE_COORD_SECTION has " +
                                                 std::to_string(nodes.size()) +
                                                 " nodes, DIMENSION is " + std::to_string(n));

  inst.coordinates.resize(static_cast<size_t>(n));
  for (const Node& node : nodes) inst.coordinates[static_cast<size_t>(node.id.id - 1)] = node.xyz;
  if (inst.name.empty()) inst.name = path.stem().string();
  inst.cost = inst.edge_weight_type == "GEO" ? geo_cost(inst.coordinates)
                                             : planar_cost(inst.coordinates, inst.edge_weight_type);
  return inst;
}

std::vector<int> read_tsplib_tour(const std::filesystem::path& path) {
  LineReader in(path);
  std::optional<int> dimension;
  bool has_name = false, has_type = false, has_section = false, saw_content = false;

  while (const std::optional<std::string_view> line = in.next()) {
    if (line->empty()) continue;
    saw_content = true;
    const auto keyword = split_keyword(*line);
    const std::string& key = keyword.first;
    const std::string_view value = keyword.second;
    const auto once = [&](bool& seen) {
      if (seen) throw in.error("repeated " + key);
      seen = true;
    };
    if (key == "NAME") {
      once(has_name);
    } else if (key == "COMMENT") {
      // Any number of them; nothing we use.
    } else if (key == "TYPE") {
      once(has_type);
      if (upper(value) != "TOUR")
        throw in.error("TYPE " + std::string(value) + " is not a tour (expected TOUR)");
    } else if (key == "DIMENSION") {
      if (dimension) throw in.error("repeated DIMENSION");
      dimension = parse_dimension(value);
      if (!dimension) throw in.error("DIMENSION must be a positive integer, got " + quoted(value));
    } else if (key == "TOUR_SECTION") {
      has_section = true;
      break;
    } else if (key == "EOF") {
      break;
    } else {
      throw in.error("unknown keyword " + quoted(first_word(*line)));
    }
  }
  if (!saw_content) throw in.error("empty file");
  if (!has_section) throw in.error("no TOUR_SECTION before the end of the file");

  // Node ids, any number per line, until -1, EOF or the end of the file.
  std::vector<IdAt> ids;
  bool terminated = false;
  int end_line = in.number();
  while (const std::optional<std::string_view> line = in.next()) {
    end_line = in.number();
    if (line->empty()) continue;
    if (upper(*line) == "EOF") break;
    if (terminated)
      throw in.error("unexpected " + quoted(*line) + " after the tour's -1 (one tour only)");
    for (std::string_view token : split_tokens(*line)) {
      if (terminated) throw in.error("unexpected " + quoted(token) + " after the tour's -1");
      const std::optional<long long> id = parse_integer(token);
      if (!id) throw in.error("malformed node id " + quoted(token));
      if (*id == -1) {
        terminated = true;
        continue;
      }
      if (*id < 1 || *id > (dimension ? *dimension : INT_MAX))
        throw in.error("node id " + std::to_string(*id) + " is outside 1.." +
                       (dimension ? std::to_string(*dimension) : std::string("INT_MAX")));
      ids.push_back({*id, in.number()});
    }
  }

  if (ids.empty()) throw in.error_at(std::max(end_line, 1), "TOUR_SECTION holds no node");
  std::vector<int> tour;
  tour.reserve(ids.size());
  long long max_id = 0;
  for (const IdAt& id : ids) {
    tour.push_back(static_cast<int>(id.id - 1));
    max_id = std::max(max_id, id.id);
  }
  if (const auto repeat = find_repeat(ids))
    throw in.error_at(repeat->first.line, "repeated node id " + std::to_string(repeat->first.id) +
                                              " (first on line " + std::to_string(repeat->second) +
                                              ")");
  const long long n = dimension ? *dimension : static_cast<long long>(ids.size());
  if (static_cast<long long>(ids.size()) != n || max_id != n)
    throw in.error_at(std::max(end_line, 1),
                      "the tour visits " + std::to_string(ids.size()) + " nodes, ids up to " +
                          std::to_string(max_id) +
                          (dimension ? ", DIMENSION is " + std::to_string(n)
                                     : std::string(": not a permutation of 1..n")));
  return tour;
}

}  // namespace nde5d::order
