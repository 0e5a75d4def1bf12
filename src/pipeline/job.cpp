#include "nde5d/pipeline/job.hpp"

#include <charconv>

#include "job_schema.hpp"
#include "job_tree.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/value.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

namespace fs = std::filesystem;

// ---- the option tree: the job file with the overrides applied ---------------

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
const std::vector<std::pair<std::string, std::string>> kExclusive = {
    {"resolution", "step"}, {"look_at", "rotation"}, {"up", "rotation"}};

void apply(Value& root, const Override& o) {
  const std::vector<PathToken> tokens = parse_path(o.path);
  Value value;
  try {
    value = parse_yaml(o.value, o.path);
  } catch (const FileError& e) {
    throw OptionError(o.path, "cannot parse value '" + o.value + "'");
  }
  Value* node = &root;
  for (size_t t = 0; t + 1 < tokens.size(); ++t) {
    const PathToken& tok = tokens[t];
    const bool next_is_index = tokens[t + 1].key.empty();
    if (!tok.key.empty()) {
      if (!node->is_map() && !node->is_null()) throw OptionError(o.path, "parent is not a mapping");
      Value* child = node->find(tok.key);
      if (!child || child->is_null())
        child = &node->set(tok.key, next_is_index ? Value::list() : Value::map());
      node = child;
    } else {
      if (!node->is_list()) throw OptionError(o.path, "is not a list");
      if (tok.index > node->size())
        throw OptionError(o.path, "list index " + std::to_string(tok.index) + " is past the end");
      if (tok.index == node->size()) node->push_back(Value::map());
      node = &node->items()[tok.index];
    }
  }
  const PathToken& last = tokens.back();
  if (last.key.empty()) {  // a whole list element: `plan.approaches[1]={...}`
    if (!node->is_list() && !node->is_null()) throw OptionError(o.path, "is not a list");
    if (tokens.size() < 2 || tokens[tokens.size() - 2].key.empty() || last.index > node->size())
      throw OptionError(o.path, "list index " + std::to_string(last.index) + " is past the end");
    if (last.index == node->size())
      node->push_back(std::move(value));
    else
      node->items()[last.index] = std::move(value);
    return;
  }
  if (!node->is_map() && !node->is_null()) throw OptionError(o.path, "parent is not a mapping");
  if (o.only_if_absent && node->has(last.key)) return;
  for (const auto& [a, b] : kExclusive) {
    if (last.key == a) node->erase(b);
    if (last.key == b) node->erase(a);
  }
  node->set(last.key, std::move(value));
}

// `output:` (which toolpath files plan, order and run write), or its defaults.
ToolpathFiles decode_output(const Value& root, const schema::Context& ctx) {
  const Value* o = root.find("output");
  return o ? output_section_schema().decode(*o, "output", ctx) : ToolpathFiles{};
}

// The sections `nde5d plan` reads; with `has_reconstruction`, `nde5d run`
// plans on the reconstructed mesh when there is no mesh:.
PlanJob decode_plan(const Value& root, const schema::Context& ctx, bool has_reconstruction) {
  PlanJob job;
  if (const Value* m = root.find("mesh")) job.mesh = mesh_source_schema().decode(*m, "mesh", ctx);
  if (const Value* o = root.find("order"))
    job.organize = order_section_schema().decode(*o, "order", ctx).options;
  const Value* p = root.find("plan");
  if (!p) throw OptionError("plan", "is required");
  plan_section_schema().decode_into(*p, job, "plan", ctx);
  plan::validate(job.plan, job.mesh.has_value() || has_reconstruction);
  for (size_t i = 0; i < job.plan.approaches.size(); ++i) {
    const plan::Approach& a = job.plan.approaches[i];
    if (!job.mesh && (!a.faces.empty() || !a.faces_file.empty()))
      throw OptionError("plan.approaches[" + std::to_string(i) + "].faces",
                        "numbers the faces of mesh.path, and this job plans on the reconstructed "
                        "mesh (give region_mesh instead)");
  }
  job.obstacles = decode_obstacles(root, ctx);
  job.files = decode_output(root, ctx);
  if (const Value* m = root.find("motion")) {
    MotionJob motion;
    motion.link.safety.standoff_m = job.plan.standoff_m;  // the plan's, not a motion key
    motion_section_schema().decode_into(*m, motion, "motion", ctx);
    job.motion = motion;
  }
  return job;
}

// `toolpath:` is the input of nde5d check, solve and post.
const std::vector<std::string> kSections = {
    "mesh", "plan",     "order", "reconstruct", "motion", "obstacles",    "robot",
    "post", "toolpath", "fuse",  "simulate",    "joints", "program_file", "output"};

// Only `nde5d run` has the robot that times the moves.
void refuse_time_weight(const std::optional<order::OrderOptions>& o) {
  if (o && o->weight == order::Weight::time)
    throw OptionError("order.weight",
                      "time needs the job's robot: section; run the job with `nde5d run`");
}

}  // namespace

JobTree load_tree(const std::optional<fs::path>& job_file, const std::vector<Override>& overrides) {
  Value root = Value::map();
  schema::Context ctx;
  if (job_file) {
    std::error_code ec;
    if (!fs::is_regular_file(*job_file, ec))
      throw FileError(job_file->string(), "no such job file");
    root = read_yaml_file(*job_file);
    if (root.is_null()) root = Value::map();
    if (!root.is_map()) throw FileError(job_file->string(), "a job file is a mapping of sections");
    ctx.base_dir = fs::absolute(*job_file).parent_path();
  }
  for (const Override& o : overrides) apply(root, o);
  decode_naming_file(job_file, [&] { schema::check_keys(root, "", kSections); });
  return {root, ctx};
}

std::vector<Override> job_text_overrides(const std::string& text, const std::string& source) {
  const Value root = parse_yaml(text, source);
  if (root.is_null()) return {};
  if (!root.is_map())
    throw OptionError("job", "is a mapping of sections, got '" + to_flow_text(root) + "'");
  std::vector<Override> overrides;
  for (const auto& [section, value] : root.entries())
    overrides.push_back({section, to_json(value).dump()});
  return overrides;
}

fs::path decode_toolpath(const Value& root, const schema::Context& ctx) {
  const Value* t = root.find("toolpath");
  if (!t) throw OptionError("toolpath", "is required (a toolpath.npy or .csv)");
  const fs::path p = schema::scalar_text(*t, "toolpath");
  if (p.empty()) throw OptionError("toolpath", "is empty");
  return p.is_relative() ? ctx.base_dir / p : p;
}

void load_robot_model(RobotJob& job) {
  try {
    job.robot = kin::load_robot(job.model);
  } catch (const FileError&) {
    throw;
  } catch (const InputError& e) {
    throw OptionError("robot.model", e.what());
  }
  // The certificate's arm, built once now so that a bad collision_urdf or
  // allowed_collisions is refused before any stage runs.
  (void)certified_arm(job, motion::ProbeModel{});
}

namespace {

// `simulate:` and `fuse:` in nde5d run: both scan the planned path. With
// `simulate:` the fusion takes the simulated logs, so the job names none.
void decode_scan_sections(const Value& root, const schema::Context& ctx, Job& job) {
  const Value* s = root.find("simulate");
  const Value* f = root.find("fuse");
  if ((s || f) && !job.plan && !job.toolpath)
    throw OptionError(s ? "simulate" : "fuse",
                      "needs a plan: or toolpath: section (the path it scans)");
  if (s) {
    job.simulate.emplace();
    job.simulate->options = simulate_section_schema().decode(*s, "simulate", ctx);
  }
  if (!f) return;
  Value fuse = *f;
  // The keys run sets below need a mapping; `fuse:` with nothing under it is
  // all defaults, as for any section.
  const auto as_map = [](Value& v, const std::string& field) {
    if (v.is_null()) v = Value::map();
    if (!v.is_map())
      throw OptionError(field, "expected a mapping of options, got '" + to_flow_text(v) + "'");
  };
  if (s) {
    as_map(fuse, "fuse");
    for (const char* key : {"poses", "readings"})
      if (fuse.has(key))
        throw OptionError(std::string("fuse.") + key,
                          "nde5d run fuses the scan its simulate: section makes; leave "
                          "simulate: out to fuse a real scan's logs");
    fuse.set("poses", Value::text("poses.csv"));  // the simulation's, set by run
    if (Value* a = fuse.find("ascans")) {
      as_map(*a, "fuse.ascans");
      if (!job.simulate->options.ascans)
        throw OptionError("fuse.ascans", "needs simulate.ascans (the simulated waveforms)");
      for (const char* key : {"data", "times"})
        if (a->has(key))
          throw OptionError(std::string("fuse.ascans.") + key,
                            "nde5d run gates the waveforms its simulate: section makes");
      a->set("data", Value::text("ascans.npy"));
      a->set("times", Value::text("ascan_t.csv"));
    } else {
      fuse.set("readings", Value::text("readings.csv"));
    }
  }
  job.fuse = fuse_section_schema().decode(fuse, "fuse", ctx);
  if (job.fuse->readings.has_value() == job.fuse->ascans.has_value())
    throw OptionError("fuse.readings", "give the readings or fuse.ascans (exactly one)");
}

}  // namespace

Job load_job(const std::optional<fs::path>& job_file, const std::vector<Override>& overrides) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  Job job = decode_naming_file(job_file, [&] {
    Job job;
    // The chain starts at the capture (reconstruct:), at the part (plan:),
    // or at a planned path (toolpath:, with the part's mesh: to simulate or
    // fuse on it).
    const bool given_path = root.has("toolpath");
    if (given_path && (root.has("plan") || root.has("reconstruct")))
      throw OptionError("toolpath",
                        "nde5d run plans a path (plan:) or takes one (toolpath:), not both");
    if (!root.has("plan") && !root.has("reconstruct") && !given_path)
      throw OptionError("job", "has no reconstruct:, plan: or toolpath: section; nothing to run");
    if (const Value* r = root.find("reconstruct"))
      job.reconstruct = reconstruct_section_schema().decode(*r, "reconstruct", ctx);
    if (root.has("plan")) {
      job.plan = decode_plan(root, ctx, job.reconstruct.has_value());
    } else if (given_path) {
      schema::check_keys(root, "",
                         {"toolpath", "mesh", "robot", "post", "simulate", "fuse", "output"});
      job.toolpath = decode_toolpath(root, ctx);
      if (const Value* m = root.find("mesh"))
        job.mesh = mesh_source_schema().decode(*m, "mesh", ctx);
      if ((root.has("simulate") || root.has("fuse")) && !job.mesh)
        throw OptionError("mesh.path", "is required to simulate or fuse on the given toolpath");
    } else {
      schema::check_keys(root, "", {"reconstruct"});  // the other sections need a plan
    }
    job.files = decode_output(root, ctx);
    if (const Value* r = root.find("robot"))
      job.robot = robot_section_schema().decode(*r, "robot", ctx);
    if (const Value* p = root.find("post")) {
      if (!job.robot)
        throw OptionError("post", "needs a robot: section (joints and configurations)");
      job.post = post_section_schema().decode(*p, "post", ctx);
    }
    if (job.plan && job.plan->organize && job.plan->organize->weight == order::Weight::time &&
        !job.robot)
      throw OptionError("order.weight", "time needs a robot: section to time the moves");
    decode_scan_sections(root, ctx, job);
    return job;
  });
  // Every option is checked; now the first input file is read.
  if (job.robot) decode_naming_file(job_file, [&] { load_robot_model(*job.robot); });
  return job;
}

PlanJob load_plan_job(const std::optional<fs::path>& job_file,
                      const std::vector<Override>& overrides) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  return decode_naming_file(job_file, [&] {
    PlanJob job = decode_plan(root, ctx, false);
    refuse_time_weight(job.organize);
    return job;
  });
}

ReconstructJob load_reconstruct_job(const std::optional<fs::path>& job_file,
                                    const std::vector<Override>& overrides) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  return decode_naming_file(job_file, [&] {
    const Value* r = root.find("reconstruct");
    if (!r) throw OptionError("reconstruct.capture", "is required (a folder with capture.yaml)");
    return reconstruct_section_schema().decode(*r, "reconstruct", ctx);
  });
}

OrderJob load_order_job(const std::optional<fs::path>& job_file,
                        const std::vector<Override>& overrides) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  return decode_naming_file(job_file, [&] {
    const Value* o = root.find("order");
    if (!o || !o->has("toolpath"))
      throw OptionError("order.toolpath", "is required (the toolpath.npy or .csv to order)");
    OrderJob job = order_section_schema().decode(*o, "order", ctx);
    job.files = decode_output(root, ctx);
    refuse_time_weight(job.options);
    return job;
  });
}

}  // namespace nde5d::pipeline
