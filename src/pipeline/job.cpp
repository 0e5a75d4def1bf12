#include "nde5d/pipeline/job.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>

#include "job_sections.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"
#include "options_json.hpp"
#include "yaml_fields.hpp"

namespace nde5d::pipeline {

namespace {

namespace fs = std::filesystem;
using namespace yaml;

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
    opt.weight = choice<order::Weight>(o["weight"], "order.weight",
                                       {{"distance", order::Weight::distance},
                                        {"pose", order::Weight::pose},
                                        {"time", order::Weight::time}});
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

// With `has_reconstruction`, `nde5d run` plans on the reconstructed mesh when there is no mesh:.
PlanJob decode(const YAML::Node& root, const fs::path& base_dir, bool has_reconstruction = false) {
  PlanJob job;
  if (!root || root.IsNull()) throw OptionError("job", "is empty");
  check_keys(root, "",
             {"mesh", "plan", "order", "reconstruct", "motion", "obstacles", "robot", "post"});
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
  plan::validate(job.plan, job.mesh.has_value() || has_reconstruction);
  if (root["obstacles"]) job.obstacles = decode_obstacles(root["obstacles"], base_dir);
  if (root["motion"]) job.motion = decode_motion(root["motion"], job.plan.standoff_m);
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

Job load_job(const std::optional<fs::path>& job_file, const std::vector<Override>& overrides) {
  const auto [root, base_dir] = load_tree(job_file, overrides);
  return decode_naming_file(job_file, [&] {
    Job job;
    if (!root.IsMap() || (!root["plan"] && !root["reconstruct"]))
      throw OptionError("job", "has neither a reconstruct: nor a plan: section; nothing to run");
    if (root["reconstruct"]) job.reconstruct = decode_reconstruct(root["reconstruct"], base_dir);
    if (root["plan"]) {
      job.plan = decode(root, base_dir, job.reconstruct.has_value());
    } else {
      check_keys(root, "", {"reconstruct"});  // the other sections need a plan
    }
    if (root["robot"]) job.robot = decode_robot(root["robot"], base_dir);
    if (root["post"]) {
      if (!job.robot)
        throw OptionError("post", "needs a robot: section (joints and configurations)");
      job.post = decode_post(root["post"]);
    }
    if (job.plan && job.plan->organize && job.plan->organize->weight == order::Weight::time &&
        !job.robot)
      throw OptionError("order.weight", "time needs a robot: section to time the moves");
    return job;
  });
}

// Only `nde5d run` has the robot that times the moves.
void refuse_time_weight(const std::optional<order::OrderOptions>& o) {
  if (o && o->weight == order::Weight::time)
    throw OptionError("order.weight",
                      "time needs the job's robot: section; run the job with `nde5d run`");
}

PlanJob load_plan_job(const std::optional<fs::path>& job_file,
                      const std::vector<Override>& overrides) {
  const auto [root, base_dir] = load_tree(job_file, overrides);
  return decode_naming_file(job_file, [&] {
    PlanJob job = decode(root, base_dir);
    refuse_time_weight(job.organize);
    return job;
  });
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
    refuse_time_weight(job.options);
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
