#include "nde5d/pipeline/job.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "nde5d/core/angles.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "options_json.hpp"

namespace nde5d::pipeline {

namespace {

namespace fs = std::filesystem;

// ---- reading YAML values ---------------------------------------------------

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

template <size_t N, typename F>
auto sequence(const YAML::Node& node, const std::string& field, F&& element) {
  if (!node.IsSequence() || node.size() != N)
    throw OptionError(field, "expected a list of " + std::to_string(N) + " values");
  std::array<decltype(element(node[0], field)), N> out{};
  for (size_t i = 0; i < N; ++i) out[i] = element(node[i], field + "[" + std::to_string(i) + "]");
  return out;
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

// A rotation given as {quaternion: [w, x, y, z]}, {rxyz: [...]} (the thesis'
// convention), {wpr: [...]} (Fanuc) or {abc: [...]} (KUKA); angles accept "deg".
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

plan::Approach decode_approach(const YAML::Node& node, const std::string& field) {
  check_keys(node, field,
             {"origin", "look_at", "up", "rotation", "size", "resolution", "step", "max_distance",
              "mode"});
  plan::Approach a;
  if (!node["origin"]) throw OptionError(field + ".origin", "is required");
  const Eigen::Vector3d origin = point(node["origin"], field + ".origin");
  if (node["look_at"].IsDefined() == node["rotation"].IsDefined())
    throw OptionError(field, "give exactly one of look_at and rotation");
  if (node["look_at"]) {
    const Eigen::Vector3d target = point(node["look_at"], field + ".look_at");
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    if (node["up"]) {
      up = direction(node["up"], field + ".up");
    } else if (std::abs((target - origin).normalized().z()) > 0.99) {
      up = Eigen::Vector3d::UnitY();  // looking straight down or up: world z cannot be "up"
    }
    a.T_world_approach = plan::look_at_frame(origin, target, up, field);
  } else {
    if (node["up"]) throw OptionError(field + ".up", "only goes with look_at");
    a.T_world_approach.linear() = rotation(node["rotation"], field + ".rotation");
    a.T_world_approach.translation() = origin;
  }
  if (!node["size"]) throw OptionError(field + ".size", "is required ([width, height])");
  const auto size = sequence<2>(node["size"], field + ".size", length);
  a.width_m = size[0];
  a.height_m = size[1];
  if (node["resolution"]) {
    const auto r = sequence<2>(node["resolution"], field + ".resolution", integer);
    for (size_t i = 0; i < 2; ++i)
      if (r[i] < 1 || r[i] > std::numeric_limits<int>::max())
        throw OptionError(field + ".resolution",
                          "needs whole numbers from 1 up, got " + std::to_string(r[i]));
    a.resolution = std::array{static_cast<int>(r[0]), static_cast<int>(r[1])};
  }
  if (node["step"]) {
    const auto s = sequence<2>(node["step"], field + ".step", length);
    a.step_m = std::array{s[0], s[1]};
  }
  if (node["max_distance"])
    a.max_distance_m = length(node["max_distance"], field + ".max_distance");
  if (node["mode"])
    a.mode = choice<plan::ApproachMode>(
        node["mode"], field + ".mode",
        {{"raycast", plan::ApproachMode::raycast}, {"gantry", plan::ApproachMode::gantry}});
  return a;
}

order::OrderOptions decode_order(const YAML::Node& o) {
  check_keys(o, "order",
             {"toolpath", "method", "weight", "lambda", "closed", "keep_start", "keep_end", "keep",
              "time_limit", "seed", "max_kicks", "exact_max_n"});
  order::OrderOptions opt;
  if (o["method"]) {
    try {
      opt.method = order::method_from_string(scalar(o["method"], "order.method"));
    } catch (const OptionError&) {
      throw;
    } catch (const InputError& e) {
      throw OptionError("order.method", e.what());
    }
  }
  if (o["weight"]) {
    const std::string w = scalar(o["weight"], "order.weight");
    if (w == "time")
      throw OptionError(
          "order.weight",
          "time needs a robot model (kinematics), which this build does not have yet");
    opt.weight = choice<order::Weight>(
        o["weight"], "order.weight",
        {{"distance", order::Weight::distance}, {"pose", order::Weight::pose}});
  }
  if (o["lambda"]) {
    // metres per radian; a bare number, or e.g. "5 cm" (per radian).
    opt.lambda_m_per_rad = length(o["lambda"], "order.lambda");
    if (opt.lambda_m_per_rad < 0) throw OptionError("order.lambda", "must be >= 0 (m/rad)");
  }
  if (o["closed"]) opt.closed = boolean(o["closed"], "order.closed");
  if (o["keep_start"]) opt.keep_start = boolean(o["keep_start"], "order.keep_start");
  if (o["keep_end"]) opt.keep_end = boolean(o["keep_end"], "order.keep_end");
  if (o["keep"])
    opt.keep = choice<order::OrderOptions::Keep>(o["keep"], "order.keep",
                                                 {{"nothing", order::OrderOptions::Keep::nothing},
                                                  {"segments", order::OrderOptions::Keep::segments},
                                                  {"rows", order::OrderOptions::Keep::rows}});
  if (o["time_limit"]) {
    const std::string text = scalar(o["time_limit"], "order.time_limit");
    const double s = units::parse_duration(text, "order.time_limit");
    if (!(s > 0)) throw OptionError("order.time_limit", "must be > 0 seconds, got '" + text + "'");
    opt.solve.local_search.time_limit_s = s;
  }
  if (o["seed"]) {
    const long long seed = integer(o["seed"], "order.seed");
    if (seed < 0 || seed > 0xFFFFFFFFll) throw OptionError("order.seed", "must be 0 .. 2^32-1");
    opt.solve.local_search.seed = static_cast<unsigned>(seed);
  }
  if (o["max_kicks"]) opt.solve.local_search.max_kicks = integer(o["max_kicks"], "order.max_kicks");
  if (o["exact_max_n"]) {
    const long long n = integer(o["exact_max_n"], "order.exact_max_n");
    if (n < 1 || n > 24) throw OptionError("order.exact_max_n", "must be 1 .. 24");
    opt.solve.exact_max_n = static_cast<int>(n);
  }
  if (opt.closed && opt.keep_end)
    throw OptionError("order.keep_end", "a closed tour ends where it starts");
  return opt;
}

double number(const YAML::Node& node, const std::string& field) {
  return units::parse_length(scalar(node, field), field);  // a plain number
}

fs::path path_in(const YAML::Node& node, const std::string& field, const fs::path& base_dir) {
  fs::path p = scalar(node, field);
  return p.is_relative() ? base_dir / p : p;
}

ReconstructJob decode_reconstruct(const YAML::Node& r, const fs::path& base_dir) {
  const std::string f = "reconstruct";
  check_keys(r, f, {"capture", "filters", "registration", "clean", "surface", "reference"});
  ReconstructJob job;
  if (!r["capture"]) throw OptionError(f + ".capture", "is required (a folder with capture.yaml)");
  job.capture = path_in(r["capture"], f + ".capture", base_dir);
  if (r["reference"]) job.reference = path_in(r["reference"], f + ".reference", base_dir);
  if (const YAML::Node x = r["filters"]) {
    const std::string g = f + ".filters";
    check_keys(x, g, {"decimation", "threshold", "spatial", "temporal", "hole_fill", "baseline"});
    if (x["decimation"])
      job.decimation =
          depth::DecimationOptions{static_cast<int>(integer(x["decimation"], g + ".decimation"))};
    if (x["threshold"]) {
      const auto t = sequence<2>(x["threshold"], g + ".threshold", length);
      job.threshold = depth::ThresholdOptions{t[0], t[1]};
    }
    if (const YAML::Node s = x["spatial"]) {
      check_keys(s, g + ".spatial", {"alpha", "delta", "iterations", "hole_fill"});
      depth::SpatialOptions o;
      if (s["alpha"]) o.alpha = number(s["alpha"], g + ".spatial.alpha");
      if (s["delta"]) o.delta = number(s["delta"], g + ".spatial.delta");
      if (s["iterations"])
        o.iterations = static_cast<int>(integer(s["iterations"], g + ".spatial.iterations"));
      if (s["hole_fill"])
        o.hole_fill = static_cast<int>(integer(s["hole_fill"], g + ".spatial.hole_fill"));
      job.spatial = o;
    }
    if (const YAML::Node t = x["temporal"]) {
      check_keys(t, g + ".temporal", {"alpha", "delta", "persistence"});
      depth::TemporalOptions o;
      if (t["alpha"]) o.alpha = number(t["alpha"], g + ".temporal.alpha");
      if (t["delta"]) o.delta = number(t["delta"], g + ".temporal.delta");
      if (t["persistence"])
        o.persistence = static_cast<int>(integer(t["persistence"], g + ".temporal.persistence"));
      job.temporal = o;
    }
    if (x["hole_fill"])
      job.hole_fill =
          choice<depth::HoleFill>(x["hole_fill"], g + ".hole_fill",
                                  {{"fill_from_left", depth::HoleFill::fill_from_left},
                                   {"farthest_from_around", depth::HoleFill::farthest_from_around},
                                   {"nearest_from_around", depth::HoleFill::nearest_from_around}});
    if (x["baseline"]) job.baseline_m = length(x["baseline"], g + ".baseline");
  }
  if (const YAML::Node x = r["registration"]) {
    const std::string g = f + ".registration";
    check_keys(x, g, {"refine", "min_fitness", "icp_distances", "voxel", "seed"});
    if (x["refine"]) job.refine = boolean(x["refine"], g + ".refine");
    if (x["min_fitness"]) job.min_fitness = number(x["min_fitness"], g + ".min_fitness");
    if (x["icp_distances"]) {
      job.icp.max_correspondence_m.clear();
      if (!x["icp_distances"].IsSequence() || x["icp_distances"].size() == 0)
        throw OptionError(g + ".icp_distances", "expected a list of distances, coarse to fine");
      for (size_t i = 0; i < x["icp_distances"].size(); ++i)
        job.icp.max_correspondence_m.push_back(
            length(x["icp_distances"][i], g + ".icp_distances[" + std::to_string(i) + "]"));
    }
    if (x["voxel"]) job.global.voxel_m = length(x["voxel"], g + ".voxel");
    if (x["seed"]) job.global.seed = static_cast<unsigned>(integer(x["seed"], g + ".seed"));
  }
  if (const YAML::Node x = r["clean"]) {
    const std::string g = f + ".clean";
    check_keys(x, g,
               {"crop", "empty_scene", "empty_scene_epsilon", "plane", "clusters", "outliers"});
    if (const YAML::Node c = x["crop"]) {
      check_keys(c, g + ".crop", {"min", "max"});
      if (!c["min"] || !c["max"]) throw OptionError(g + ".crop", "needs min and max corners");
      job.crop = std::pair{point(c["min"], g + ".crop.min"), point(c["max"], g + ".crop.max")};
    }
    if (x["empty_scene"]) job.empty_scene = path_in(x["empty_scene"], g + ".empty_scene", base_dir);
    if (x["empty_scene_epsilon"])
      job.empty_scene_epsilon_m = length(x["empty_scene_epsilon"], g + ".empty_scene_epsilon");
    if (const YAML::Node p = x["plane"]) {
      check_keys(p, g + ".plane", {"distance", "min_fraction", "iterations"});
      recon::PlaneOptions o;
      if (p["distance"]) o.distance_m = length(p["distance"], g + ".plane.distance");
      if (p["min_fraction"]) o.min_fraction = number(p["min_fraction"], g + ".plane.min_fraction");
      if (p["iterations"])
        o.iterations = static_cast<int>(integer(p["iterations"], g + ".plane.iterations"));
      job.plane = o;
    }
    if (const YAML::Node c = x["clusters"]) {
      check_keys(c, g + ".clusters", {"eps", "min_points", "keep"});
      recon::ClusterOptions o;
      if (c["eps"]) o.eps_m = length(c["eps"], g + ".clusters.eps");
      if (c["min_points"])
        o.min_points = static_cast<int>(integer(c["min_points"], g + ".clusters.min_points"));
      if (c["keep"]) o.keep = static_cast<int>(integer(c["keep"], g + ".clusters.keep"));
      job.clusters = o;
    }
    if (const YAML::Node o = x["outliers"]) {
      check_keys(o, g + ".outliers", {"neighbours", "std_ratio", "radius", "min_in_radius"});
      recon::OutlierOptions opt;
      if (o["neighbours"])
        opt.neighbours = static_cast<int>(integer(o["neighbours"], g + ".outliers.neighbours"));
      if (o["std_ratio"]) opt.std_ratio = number(o["std_ratio"], g + ".outliers.std_ratio");
      if (o["radius"]) opt.radius_m = length(o["radius"], g + ".outliers.radius");
      if (o["min_in_radius"])
        opt.min_in_radius =
            static_cast<int>(integer(o["min_in_radius"], g + ".outliers.min_in_radius"));
      job.outliers = opt;
    }
  }
  if (const YAML::Node x = r["surface"]) {
    const std::string g = f + ".surface";
    check_keys(x, g,
               {"voxel", "normal_radius", "poisson_depth", "density_quantile", "max_distance",
                "taubin_iterations", "outlier_neighbours", "outlier_std_ratio"});
    recon::SurfaceOptions& o = job.surface;
    if (x["voxel"]) o.voxel_m = length(x["voxel"], g + ".voxel");
    if (x["normal_radius"]) o.normal_radius_m = length(x["normal_radius"], g + ".normal_radius");
    if (x["poisson_depth"])
      o.poisson_depth = static_cast<int>(integer(x["poisson_depth"], g + ".poisson_depth"));
    if (x["density_quantile"])
      o.density_quantile = number(x["density_quantile"], g + ".density_quantile");
    if (x["max_distance"]) o.max_distance_m = length(x["max_distance"], g + ".max_distance");
    if (x["taubin_iterations"])
      o.taubin_iterations =
          static_cast<int>(integer(x["taubin_iterations"], g + ".taubin_iterations"));
    if (x["outlier_neighbours"])
      o.outlier_neighbours =
          static_cast<int>(integer(x["outlier_neighbours"], g + ".outlier_neighbours"));
    if (x["outlier_std_ratio"])
      o.outlier_std_ratio = number(x["outlier_std_ratio"], g + ".outlier_std_ratio");
    if (o.poisson_depth < 4 || o.poisson_depth > 12)
      throw OptionError(g + ".poisson_depth", "must be 4 .. 12");
    if (!(o.density_quantile >= 0 && o.density_quantile < 1))
      throw OptionError(g + ".density_quantile", "must be in [0, 1)");
    if (!(o.normal_radius_m > 0)) throw OptionError(g + ".normal_radius", "must be > 0");
  }
  if (!(job.min_fitness >= 0 && job.min_fitness <= 1))
    throw OptionError(f + ".registration.min_fitness", "must be in [0, 1]");
  return job;
}

PlanJob decode(const YAML::Node& root, const fs::path& base_dir) {
  PlanJob job;
  if (!root || root.IsNull()) throw OptionError("job", "is empty");
  check_keys(root, "", {"mesh", "plan", "order", "reconstruct"});
  if (root["order"]) job.organize = decode_order(root["order"]);
  if (root["mesh"]) {
    const YAML::Node m = root["mesh"];
    check_keys(m, "mesh", {"path", "units"});
    if (!m["path"]) throw OptionError("mesh.path", "is required");
    MeshSource source;
    source.path = scalar(m["path"], "mesh.path");
    if (source.path.is_relative()) source.path = base_dir / source.path;
    if (m["units"]) {
      source.units = scalar(m["units"], "mesh.units");
      try {
        (void)units::length_scale(source.units);
      } catch (const InputError& e) {
        throw OptionError("mesh.units", e.what());
      }
    }
    job.mesh = source;
  }
  const YAML::Node p = root["plan"];
  if (!p) throw OptionError("plan", "is required");
  check_keys(p, "plan",
             {"approaches", "orientation", "fixed_rotation", "standoff", "order", "back_faces",
              "crease_angle"});
  if (!p["approaches"] || !p["approaches"].IsSequence())
    throw OptionError("plan.approaches", "is required: a list of approaches");
  for (size_t i = 0; i < p["approaches"].size(); ++i)
    job.plan.approaches.push_back(
        decode_approach(p["approaches"][i], "plan.approaches[" + std::to_string(i) + "]"));
  if (p["orientation"])
    job.plan.orientation =
        choice<plan::Orientation>(p["orientation"], "plan.orientation",
                                  {{"interpolated", plan::Orientation::interpolated},
                                   {"face", plan::Orientation::face},
                                   {"ray", plan::Orientation::ray},
                                   {"fixed", plan::Orientation::fixed}});
  if (p["fixed_rotation"])
    job.plan.fixed_R_world_tool = rotation(p["fixed_rotation"], "plan.fixed_rotation");
  else if (job.plan.orientation == plan::Orientation::fixed)
    throw OptionError("plan.fixed_rotation", "is required with orientation: fixed");
  if (p["standoff"]) job.plan.standoff_m = length(p["standoff"], "plan.standoff");
  if (p["back_faces"])
    job.plan.back_faces =
        choice<plan::BackFaces>(p["back_faces"], "plan.back_faces",
                                {{"skip", plan::BackFaces::skip}, {"keep", plan::BackFaces::keep}});
  if (p["crease_angle"]) job.plan.crease_angle_rad = angle(p["crease_angle"], "plan.crease_angle");
  if (p["order"])
    job.order = choice<order::RowOrder>(
        p["order"], "plan.order",
        {{"zigzag", order::RowOrder::zigzag}, {"line_by_line", order::RowOrder::line_by_line}});
  plan::validate(job.plan, job.mesh.has_value());
  return job;
}

// ---- overrides ---------------------------------------------------------------

struct PathToken {
  std::string key;  // empty for an index
  size_t index = 0;
};

std::vector<PathToken> parse_path(const std::string& path) {
  std::vector<PathToken> tokens;
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos) throw OptionError(path, "unclosed '['");
      size_t index = 0;
      const auto [end, ec] = std::from_chars(path.data() + i + 1, path.data() + close, index);
      if (ec != std::errc() || end != path.data() + close)
        throw OptionError(path, "bad list index");
      tokens.push_back({"", index});
      i = close + 1;
      continue;
    }
    const size_t stop = path.find_first_of(".[", i);
    tokens.push_back({path.substr(i, stop - i), 0});
    i = stop == std::string::npos ? path.size() : stop;
  }
  if (tokens.empty() || tokens.front().key.empty()) throw OptionError(path, "bad option path");
  return tokens;
}

// Options that replace each other: setting one removes the other.
const std::vector<std::pair<std::string, std::string>> kExclusive = {{"resolution", "step"},
                                                                     {"look_at", "rotation"}};

void apply(YAML::Node& root, const Override& o) {
  const std::vector<PathToken> tokens = parse_path(o.path);
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw OptionError(o.path, "cannot parse value '" + o.value + "': " + e.msg);
  }
  YAML::Node node = root;
  for (size_t t = 0; t + 1 < tokens.size(); ++t) {
    const PathToken& tok = tokens[t];
    const bool next_is_index = tokens[t + 1].key.empty();
    if (!tok.key.empty()) {
      if (!node[tok.key] || node[tok.key].IsNull())
        node[tok.key] =
            next_is_index ? YAML::Node(YAML::NodeType::Sequence) : YAML::Node(YAML::NodeType::Map);
      node.reset(node[tok.key]);
    } else {
      if (!node.IsSequence()) throw OptionError(o.path, "is not a list");
      if (tok.index > node.size())
        throw OptionError(o.path, "list index " + std::to_string(tok.index) + " is past the end");
      if (tok.index == node.size()) node.push_back(YAML::Node(YAML::NodeType::Map));
      node.reset(node[tok.index]);
    }
  }
  const PathToken& last = tokens.back();
  if (last.key.empty()) {  // a whole list element: `plan.approaches[1]={...}`
    if (!node.IsSequence() && !node.IsNull()) throw OptionError(o.path, "is not a list");
    if (tokens.size() < 2 || tokens[tokens.size() - 2].key.empty() || last.index > node.size())
      throw OptionError(o.path, "list index " + std::to_string(last.index) + " is past the end");
    if (last.index == node.size())
      node.push_back(value);
    else
      node[last.index] = value;
    return;
  }
  if (!node.IsMap() && !node.IsNull()) throw OptionError(o.path, "parent is not a mapping");
  for (const auto& [a, b] : kExclusive) {
    if (last.key == a) node.remove(b);
    if (last.key == b) node.remove(a);
  }
  node[last.key] = value;
}

}  // namespace

namespace {

// The job file's tree with the overrides applied, and the folder relative
// paths in it are resolved against.
std::pair<YAML::Node, fs::path> load_tree(const std::optional<fs::path>& job_file,
                                          const std::vector<Override>& overrides) {
  YAML::Node root(YAML::NodeType::Map);
  fs::path base_dir = fs::current_path();
  if (job_file) {
    std::error_code ec;
    if (!fs::is_regular_file(*job_file, ec))
      throw FileError(job_file->string(), "no such job file");
    try {
      root = YAML::LoadFile(job_file->string());
    } catch (const YAML::ParserException& e) {
      throw FileError(job_file->string(), "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
    } catch (const YAML::Exception& e) {
      throw FileError(job_file->string(), e.what());
    }
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap()) throw FileError(job_file->string(), "a job file is a mapping of sections");
    base_dir = fs::absolute(*job_file).parent_path();
  }
  for (const Override& o : overrides) apply(root, o);
  return {root, base_dir};
}

// Runs a decoder, naming the job file in any error it raises.
template <typename F>
auto decode_naming_file(const std::optional<fs::path>& job_file, F&& decoder) {
  try {
    return decoder();
  } catch (const OptionError& e) {
    if (!job_file) throw;
    throw OptionError(job_file->string(), e.what());
  } catch (const YAML::Exception& e) {
    throw OptionError(job_file ? job_file->string() : "job", e.what());
  }
}

}  // namespace

PlanJob load_plan_job(const std::optional<fs::path>& job_file,
                      const std::vector<Override>& overrides) {
  const auto [root, base_dir] = load_tree(job_file, overrides);
  return decode_naming_file(job_file, [&] { return decode(root, base_dir); });
}

ReconstructJob load_reconstruct_job(const std::optional<fs::path>& job_file,
                                    const std::vector<Override>& overrides) {
  const auto [root, base_dir] = load_tree(job_file, overrides);
  return decode_naming_file(job_file, [&] {
    if (!root.IsMap() || !root["reconstruct"])
      throw OptionError("reconstruct.capture", "is required (a folder with capture.yaml)");
    return decode_reconstruct(root["reconstruct"], base_dir);
  });
}

OrderJob load_order_job(const std::optional<fs::path>& job_file,
                        const std::vector<Override>& overrides) {
  const auto [root, base_dir] = load_tree(job_file, overrides);
  return decode_naming_file(job_file, [&] {
    if (!root.IsMap()) throw OptionError("job", "is not a mapping");
    const YAML::Node o = root["order"];
    if (!o || !o["toolpath"])
      throw OptionError("order.toolpath", "is required (the toolpath.csv to order)");
    OrderJob job;
    job.options = decode_order(o);
    job.toolpath = scalar(o["toolpath"], "order.toolpath");
    if (job.toolpath.is_relative()) job.toolpath = base_dir / job.toolpath;
    return job;
  });
}

namespace {

nlohmann::json to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json to_json(const order::OrderOptions& o) {
  static constexpr const char* kWeight[] = {"distance", "pose", "time"};
  static constexpr const char* kKeep[] = {"nothing", "segments", "rows"};
  return {{"method", order::to_string(o.method)},
          {"weight", kWeight[static_cast<int>(o.weight)]},
          {"lambda_m_per_rad", o.lambda_m_per_rad},
          {"closed", o.closed},
          {"keep_start", o.keep_start},
          {"keep_end", o.keep_end},
          {"keep", kKeep[static_cast<int>(o.keep)]},
          {"time_limit_s", o.solve.local_search.time_limit_s},
          {"seed", o.solve.local_search.seed},
          {"max_kicks", o.solve.local_search.max_kicks},
          {"exact_max_n", o.solve.exact_max_n}};
}

nlohmann::json to_json(const PlanJob& job) {
  nlohmann::json approaches = nlohmann::json::array();
  for (const plan::Approach& a : job.plan.approaches) {
    nlohmann::json j = {{"origin_m", to_json(a.T_world_approach.translation())},
                        {"quaternion_wxyz",
                         {Eigen::Quaterniond(a.T_world_approach.linear()).w(),
                          Eigen::Quaterniond(a.T_world_approach.linear()).x(),
                          Eigen::Quaterniond(a.T_world_approach.linear()).y(),
                          Eigen::Quaterniond(a.T_world_approach.linear()).z()}},
                        {"ray_direction", to_json(-a.T_world_approach.linear().col(2))},
                        {"size_m", {a.width_m, a.height_m}},
                        {"max_distance_m", a.max_distance_m},
                        {"mode", a.mode == plan::ApproachMode::gantry ? "gantry" : "raycast"}};
    if (a.resolution) j["resolution"] = {(*a.resolution)[0], (*a.resolution)[1]};
    if (a.step_m) j["step_m"] = {(*a.step_m)[0], (*a.step_m)[1]};
    approaches.push_back(j);
  }
  static constexpr const char* kOrientation[] = {"interpolated", "face", "ray", "fixed"};
  nlohmann::json plan = {
      {"approaches", approaches},
      {"orientation", kOrientation[static_cast<int>(job.plan.orientation)]},
      {"standoff_m", job.plan.standoff_m},
      {"crease_angle_rad", job.plan.crease_angle_rad},
      {"back_faces", job.plan.back_faces == plan::BackFaces::skip ? "skip" : "keep"},
      {"order", order::to_string(job.order)}};
  if (job.plan.orientation == plan::Orientation::fixed) {
    const Eigen::Quaterniond q(job.plan.fixed_R_world_tool);
    plan["fixed_rotation_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
  }
  nlohmann::json out = {{"plan", plan}};
  if (job.organize) out["order"] = to_json(*job.organize);
  if (job.mesh) out["mesh"] = {{"path", job.mesh->path.string()}, {"units", job.mesh->units}};
  return out;
}

}  // namespace nde5d::pipeline
