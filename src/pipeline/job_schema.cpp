#include "job_schema.hpp"

#include "nde5d/core/units.hpp"
#include "nde5d/depth/options_schema.hpp"
#include "nde5d/kin/options_schema.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/motion/options_schema.hpp"
#include "nde5d/nde/options_schema.hpp"
#include "nde5d/order/options_schema.hpp"
#include "nde5d/plan/options_schema.hpp"
#include "nde5d/post/options_schema.hpp"
#include "nde5d/recon/options_schema.hpp"

namespace nde5d::pipeline {

namespace fs = std::filesystem;
using schema::Range;
using schema::Schema;

const Schema<MeshSource>& mesh_source_schema() {
  static const Schema<MeshSource> s = [] {
    Schema<MeshSource> t;
    t.path("path", &MeshSource::path, "Mesh file: PLY, OBJ, STL or OFF").required();
    t.text("units", &MeshSource::units, "Units of the file's coordinates: m | mm | cm | in | ft");
    t.check([](const MeshSource& m, const std::string& field) {
      (void)units::length_scale(m.units, field + ".units");
    });
    return t;
  }();
  return s;
}

std::vector<MeshSource> decode_obstacles(const Value& root, const schema::Context& ctx) {
  std::vector<MeshSource> out;
  const Value* obstacles = root.find("obstacles");
  if (!obstacles) return out;
  if (!obstacles->is_list())
    throw OptionError("obstacles", "expected a list of meshes ({path, units})");
  for (size_t i = 0; i < obstacles->size(); ++i)
    out.push_back(mesh_source_schema().decode(obstacles->items()[i],
                                              "obstacles[" + std::to_string(i) + "]", ctx));
  return out;
}

Value encode_obstacles(const std::vector<MeshSource>& obstacles) {
  Value list = Value::list();
  for (const MeshSource& m : obstacles) list.push_back(mesh_source_schema().encode(m));
  return list;
}

const Schema<PlanJob>& plan_section_schema() {
  static const Schema<PlanJob> s = [] {
    Schema<PlanJob> t;
    t.merge(&PlanJob::plan, plan::plan_options_schema());
    t.choice("order", &PlanJob::order, "Row order within each approach");
    t.after([](const Value& v, PlanJob& j, const std::string& field) {
      if (j.plan.orientation == plan::Orientation::fixed && !v.has("fixed_rotation"))
        throw OptionError(field + ".fixed_rotation", "is required with orientation: fixed");
    });
    return t;
  }();
  return s;
}

const Schema<OrderJob>& order_section_schema() {
  static const Schema<OrderJob> s = [] {
    Schema<OrderJob> t;
    t.field({"toolpath",
             "path",
             "",
             "nde5d order: the toolpath to reorder (.npy or .csv)",
             [](const Value& v, OrderJob& j, const std::string& field, const schema::Context& c) {
               fs::path p = schema::scalar_text(v, field);
               if (p.empty()) throw OptionError(field, "is empty");
               j.toolpath = p.is_relative() ? c.base_dir / p : p;
             },
             [](const OrderJob& j) -> std::optional<Value> {
               if (j.toolpath.empty()) return std::nullopt;
               return Value::text(j.toolpath.string());
             },
             {},
             false});
    t.merge(&OrderJob::options, order::order_options_schema());
    return t;
  }();
  return s;
}

const Schema<ToolpathFiles>& output_section_schema() {
  static const Schema<ToolpathFiles> s = [] {
    Schema<ToolpathFiles> t;
    t.choice("toolpath_csv", &ToolpathFiles::csv,
             "toolpath.csv beside toolpath.npy: auto writes it up to 100000 waypoints");
    t.boolean("toolpath_json", &ToolpathFiles::json, "Also write toolpath.json");
    return t;
  }();
  return s;
}

const Schema<MotionJob>& motion_section_schema() {
  static const Schema<MotionJob> s = [] {
    Schema<MotionJob> t;
    t.boolean("link", &MotionJob::is_linked,
              "Add home, lead, retract and transit moves (false: certify only)");
    t.merge(&MotionJob::link, motion::link_options_schema());
    return t;
  }();
  return s;
}

namespace {

bool names_a_file(const std::string& model) {
  return model.find('/') != std::string::npos || model.ends_with(".yaml") ||
         model.ends_with(".yml");
}

}  // namespace

const Schema<RobotJob>& robot_section_schema() {
  static const Schema<RobotJob> s = [] {
    Schema<RobotJob> t;
    t.field({"model",
             "text",
             "",
             "A preset (" +
                 [] {
                   std::string names;
                   for (const std::string& n : kin::robot_preset_names())
                     names += (names.empty() ? "" : ", ") + n;
                   return names;
                 }() +
                 ") or a robot YAML file",
             [](const Value& v, RobotJob& j, const std::string& field, const schema::Context& c) {
               const std::string text = schema::scalar_text(v, field);
               if (names_a_file(text)) {
                 const fs::path p = text;
                 j.model = (p.is_relative() ? c.base_dir / p : p).string();
                 return;
               }
               const auto names = kin::robot_preset_names();
               if (std::find(names.begin(), names.end(), text) == names.end())
                 throw OptionError(
                     field, "unknown robot '" + text + "' (a preset, or a robot .yaml file)");
               j.model = text;
             },
             [](const RobotJob& j) -> std::optional<Value> { return Value::text(j.model); },
             {},
             true});
    t.merge(&RobotJob::cell, kin::cell_frames_schema());
    t.merge(&RobotJob::solve, kin::path_solve_options_schema());
    t.merge(&RobotJob::timing, kin::timing_options_schema());
    t.length("arm_sample_spacing", &RobotJob::arm_sample_spacing_m, schema::Range::above(0.0),
             "The certificate's sampling bound for the arm: no point of a link moves more "
             "between two checked samples of a move");
    t.path("collision_urdf", &RobotJob::collision_urdf,
           "A URDF whose links' collision meshes the certificate checks with FCL (its chain must "
           "be robot.model's; robots/fanuc_m6ib/fanuc_m6ib.urdf in the checkout is the ARC Mate "
           "100iB's and M-6iB's); unset: capsules from the kinematics");
    t.field({"allowed_collisions", "list of [link, link]", "",
             "Link pairs the certificate never checks against each other (link_1, link_2, "
             "link_3, link_5 and probe for capsules, the URDF's link names with collision_urdf; "
             "pairs fewer than three joints apart never are)",
             [](const Value& v, RobotJob& j, const std::string& field, const schema::Context&) {
               if (!v.is_list()) throw OptionError(field, "expected a list of [link, link] pairs");
               j.allowed_collisions.clear();
               for (size_t k = 0; k < v.items().size(); ++k) {
                 const std::string item = field + "[" + std::to_string(k) + "]";
                 const Value& pair = v.items()[k];
                 if (!pair.is_list() || pair.items().size() != 2)
                   throw OptionError(item, "expected a pair [link, link]");
                 std::array<std::string, 2> names;
                 for (int e = 0; e < 2; ++e) {
                   names[e] = schema::scalar_text(pair.items()[e], item);
                   if (names[e].empty()) throw OptionError(item, "a link name is empty");
                 }
                 j.allowed_collisions.emplace_back(names[0], names[1]);
               }
             },
             [](const RobotJob& j) -> std::optional<Value> {
               Value list = Value::list();
               for (const auto& [a, b] : j.allowed_collisions) {
                 Value pair = Value::list();
                 pair.items().push_back(Value::text(a));
                 pair.items().push_back(Value::text(b));
                 list.items().push_back(pair);
               }
               return list;
             }});
    return t;
  }();
  return s;
}

const Schema<post::PostOptions>& post_section_schema() { return post::post_options_schema(); }

namespace {

// A scalar member of an optional filter: `decimation: 2` sets magnitude.
Schema<ReconstructJob>::Field decimation_field() {
  return {"decimation",
          "integer",
          "1 .. 8",
          "Decimation filter: k x k blocks (absent: off)",
          [](const Value& v, ReconstructJob& j, const std::string& field, const schema::Context&) {
            j.decimation = depth::DecimationOptions{
                static_cast<int>(units::parse_integer(schema::scalar_text(v, field), field, 1, 8))};
          },
          [](const ReconstructJob& j) -> std::optional<Value> {
            if (!j.decimation) return std::nullopt;
            return Value::integer(j.decimation->magnitude);
          },
          {},
          false};
}

// [min, max] lengths.
Schema<ReconstructJob>::Field threshold_field() {
  return {
      "threshold",
      "[min, max] lengths (m)",
      ">= 0",
      "Threshold filter: depths outside are dropped (absent: off)",
      [](const Value& v, ReconstructJob& j, const std::string& field, const schema::Context&) {
        if (!v.is_list() || v.size() != 2)
          throw OptionError(field, "expected two values [min, max]");
        depth::ThresholdOptions t;
        t.min_m =
            units::parse_length(schema::scalar_text(v.items()[0], field + "[0]"), field + "[0]");
        t.max_m =
            units::parse_length(schema::scalar_text(v.items()[1], field + "[1]"), field + "[1]");
        if (!(t.min_m >= 0 && t.min_m <= t.max_m))
          throw OptionError(field, "needs 0 <= min <= max");
        j.threshold = t;
      },
      [](const ReconstructJob& j) -> std::optional<Value> {
        if (!j.threshold) return std::nullopt;
        return Value::list({Value::number(j.threshold->min_m), Value::number(j.threshold->max_m)});
      },
      {},
      false};
}

Schema<ReconstructJob>::Field icp_distances_field() {
  return {"icp_distances",
          "list of lengths (m)",
          "> 0",
          "ICP correspondence distances, coarse to fine",
          [](const Value& v, ReconstructJob& j, const std::string& field, const schema::Context&) {
            if (!v.is_list() || v.size() == 0)
              throw OptionError(field, "expected a list of distances, coarse to fine");
            j.icp.max_correspondence_m.clear();
            for (size_t i = 0; i < v.size(); ++i) {
              const std::string f = field + "[" + std::to_string(i) + "]";
              const double d = units::parse_length(schema::scalar_text(v.items()[i], f), f);
              Range::above(0).check(d, f);
              j.icp.max_correspondence_m.push_back(d);
            }
          },
          [](const ReconstructJob& j) -> std::optional<Value> {
            Value out = Value::list();
            for (double d : j.icp.max_correspondence_m) out.push_back(Value::number(d));
            return out;
          },
          {},
          false};
}

Schema<ReconstructJob>::Field crop_field() {
  return {
      "crop",
      "section",
      "",
      "Keep only points inside this box (absent: off)",
      [](const Value& v, ReconstructJob& j, const std::string& field, const schema::Context& c) {
        const schema::Box b = schema::box_schema().decode(v, field, c);
        for (int k = 0; k < 3; ++k)
          if (!(b.min_m[k] <= b.max_m[k]))
            throw OptionError(field, "min must not exceed max on any axis");
        j.crop = std::pair{b.min_m, b.max_m};
      },
      [](const ReconstructJob& j) -> std::optional<Value> {
        if (!j.crop) return std::nullopt;
        return schema::box_schema().encode({j.crop->first, j.crop->second});
      },
      [](const std::string& prefix) { return schema::box_schema().docs(prefix); },
      false};
}

// The job struct is flat; its sub-sections are views of the same struct.
ReconstructJob& self(ReconstructJob& j) { return j; }

const Schema<ReconstructJob>& filters_schema() {
  static const Schema<ReconstructJob> s = [] {
    Schema<ReconstructJob> t;
    t.field(decimation_field());
    t.field(threshold_field());
    t.section("edges", &ReconstructJob::edges, depth::jump_edge_options_schema(),
              "Flying pixels at silhouettes removed (on by default)");
    t.section("spatial", &ReconstructJob::spatial, depth::spatial_options_schema(),
              "Edge-preserving spatial filter, in the disparity domain (absent: off)");
    t.section("temporal", &ReconstructJob::temporal, depth::temporal_options_schema(),
              "Temporal filter over a view's frames (absent: off)");
    t.choice("hole_fill", &ReconstructJob::hole_fill, "Hole filling (absent: off)");
    t.length("baseline", &ReconstructJob::baseline_m, Range::above(0),
             "Stereo baseline for the disparity domain");
    return t;
  }();
  return s;
}

const Schema<ReconstructJob>& registration_schema() {
  static const Schema<ReconstructJob> s = [] {
    Schema<ReconstructJob> t;
    t.boolean("refine", &ReconstructJob::refine,
              "Correct the poses from the views' overlap (all views at once when every view "
              "has a pose)");
    t.number("min_fitness", &ReconstructJob::min_fitness, Range::closed(0, 1),
             "A view fitting worse is refused (and reported)");
    t.field(icp_distances_field());
    t.length("max_motion_noise", &ReconstructJob::max_motion_noise_m, Range::at_least(0),
             "Some view without a pose: ICP moves a known pose only where depth noise / "
             "sqrt(hold) <= this (0: all six)");
    t.length("half_correction_noise", &ReconstructJob::half_correction_noise_m, Range::above(0),
             "Every view with a pose: a motion the views hold moves halfway to where they pull "
             "it where depth noise / sqrt(hold) is this, less where it is larger");
    t.length(
        "voxel", [](ReconstructJob& j) -> double& { return j.global.voxel_m; }, Range::above(0),
        "Global registration (unknown poses): FPFH grid");
    t.integer(
        "seed", [](ReconstructJob& j) -> unsigned& { return j.global.seed; }, 0, 4294967295,
        "Global registration: RANSAC seed");
    return t;
  }();
  return s;
}

const Schema<ReconstructJob>& clean_schema() {
  static const Schema<ReconstructJob> s = [] {
    Schema<ReconstructJob> t;
    t.field(crop_field());
    t.path("empty_scene", &ReconstructJob::empty_scene,
           "A capture of the scene without the part, subtracted (absent: off)");
    t.length("empty_scene_epsilon", &ReconstructJob::empty_scene_epsilon_m, Range::above(0),
             "Points this close to the empty scene are removed");
    t.length(
        "grid", [](ReconstructJob& j) -> std::optional<double>& { return j.isolate.grid_m; },
        Range::above(0), "Grid the planes and clusters are found on (absent: 1.5 x the spacing)");
    t.section(
        "planes", [](ReconstructJob& j) -> recon::SupportPlaneOptions& { return j.isolate.planes; },
        recon::support_plane_options_schema(), "Remove the supporting planes (on by default)");
    t.section(
        "clusters",
        [](ReconstructJob& j) -> recon::PartClusterOptions& { return j.isolate.clusters; },
        recon::part_cluster_options_schema(), "Keep the clusters the views aim at (on by default)");
    t.section("outliers", &ReconstructJob::outliers, recon::outlier_options_schema(),
              "Outlier removal (absent: off)");
    return t;
  }();
  return s;
}

}  // namespace

const Schema<ReconstructJob>& reconstruct_section_schema() {
  static const Schema<ReconstructJob> s = [] {
    Schema<ReconstructJob> t;
    t.path("capture", &ReconstructJob::capture, "Folder with capture.yaml").required();
    t.section("filters", self, filters_schema(), "Depth filters, in the vendor's order");
    t.section("registration", self, registration_schema(), "Registering the views");
    t.section("clean", self, clean_schema(), "Cleaning the merged cloud");
    t.section("surface", &ReconstructJob::surface, recon::surface_options_schema(),
              "The surface: normals, Poisson, trimming, clean-up");
    t.path("reference", &ReconstructJob::reference,
           "Truth mesh: accuracy and completeness in report.json");
    return t;
  }();
  return s;
}

Value encode_plan_job(const PlanJob& job) {
  Value out = Value::map();
  if (job.mesh) out.set("mesh", mesh_source_schema().encode(*job.mesh));
  out.set("plan", plan_section_schema().encode(job));
  if (job.organize) out.set("order", order_section_schema().encode({{}, *job.organize, {}}));
  if (!job.obstacles.empty()) out.set("obstacles", encode_obstacles(job.obstacles));
  if (job.motion) out.set("motion", motion_section_schema().encode(*job.motion));
  out.set("output", output_section_schema().encode(job.files));
  return out;
}

namespace {

const Schema<AScanInput>& ascan_input_schema() {
  static const Schema<AScanInput> s = [] {
    Schema<AScanInput> t;
    t.path("data", &AScanInput::data, "A-scans .npy: readings x samples, int8, int16 or float32")
        .required();
    t.path("times", &AScanInput::times, "Their time stamps: a CSV with a t column, or a .npy")
        .required();
    t.merge(&AScanInput::setup, nde::ascan_setup_schema());
    return t;
  }();
  return s;
}

}  // namespace

const Schema<FuseJob>& fuse_section_schema() {
  static const Schema<FuseJob> s = [] {
    Schema<FuseJob> t;
    t.path("poses", &FuseJob::poses,
           "Pose log CSV: t,x,y,z,qw,qx,qy,qz (s, m; T_world_tool) or t,j1..j6 (degrees, with "
           "robot:)")
        .required();
    t.path("readings", &FuseJob::readings,
           "Readings CSV: t (s) or waypoint, one column per channel, optional trigger (0/1); or "
           "give ascans");
    t.section("ascans", &FuseJob::ascans, ascan_input_schema(),
              "A-scans instead of readings: their gates' features are the channels");
    t.merge(&FuseJob::fuse, nde::fuse_options_schema());
    t.length("footprint", &FuseJob::footprint_m, Range::above(0),
             "The probe's footprint radius on the surface: nde_mesh.ply's vertices take the "
             "readings within it");
    t.section("normalization", &FuseJob::normalization, nde::normalization_schema(),
              "The normalization map: values to colours");
    return t;
  }();
  return s;
}

const Schema<nde::SimulateOptions>& simulate_section_schema() {
  return nde::simulate_options_schema();
}

Value encode_job(const Job& job) {
  Value out = job.plan ? encode_plan_job(*job.plan) : Value::map();
  if (job.toolpath) out.set("toolpath", Value::text(job.toolpath->string()));
  if (job.mesh) out.set("mesh", mesh_source_schema().encode(*job.mesh));
  if (job.reconstruct)
    out.set("reconstruct", reconstruct_section_schema().encode(*job.reconstruct));
  if (job.robot) out.set("robot", robot_section_schema().encode(*job.robot));
  if (job.post) out.set("post", post_section_schema().encode(*job.post));
  if (job.simulate) out.set("simulate", simulate_section_schema().encode(job.simulate->options));
  if (job.fuse) {
    Value fuse = fuse_section_schema().encode(*job.fuse);
    if (job.simulate) {  // the logs are the simulation's: not options
      fuse.erase("poses");
      fuse.erase("readings");
      if (Value* a = fuse.find("ascans")) {
        a->erase("data");
        a->erase("times");
      }
    }
    out.set("fuse", fuse);
  }
  return out;
}

std::vector<std::pair<std::string, std::vector<schema::Doc>>> job_options() {
  return {{"reconstruct", reconstruct_section_schema().docs("reconstruct")},
          {"mesh", mesh_source_schema().docs("mesh")},
          {"plan", plan_section_schema().docs("plan")},
          {"order", order_section_schema().docs("order")},
          {"obstacles", mesh_source_schema().docs("obstacles[]")},
          {"motion", motion_section_schema().docs("motion")},
          {"output", output_section_schema().docs("output")},
          {"robot", robot_section_schema().docs("robot")},
          {"post", post_section_schema().docs("post")},
          {"fuse", fuse_section_schema().docs("fuse")},
          {"simulate", simulate_section_schema().docs("simulate")},
          {"toolpath",
           {{"toolpath", "path", "", "",
             "nde5d check, solve, post, simulate and fuse: the toolpath to read, .npy or .csv "
             "(nde5d run: "
             "instead of plan:, to start at that path)",
             Range::any()}}},
          {"program_file",
           {{"program_file", "path", "", "",
             "nde5d check with robot: and post.format: a robot program to certify as it "
             "commands (instead of toolpath:)",
             Range::any()}}},
          {"joints",
           {{"joints", "path", "", "",
             "nde5d check with a robot: section: the path's joints.csv (nde5d solve's); without it "
             "the path "
             "is solved first",
             Range::any()}}}};
}

const schema::Doc* find_option(const std::string& path) {
  static const auto all = job_options();
  std::string key;  // `plan.approaches[0].origin` -> `plan.approaches[].origin`
  for (size_t i = 0; i < path.size(); ++i) {
    key += path[i];
    if (path[i] == '[') {
      i = path.find(']', i);
      if (i == std::string::npos) return nullptr;
      key += ']';
    }
  }
  for (const auto& [section, rows] : all)
    for (const schema::Doc& row : rows)
      if (row.key == key) return &row;
  // A part of a pose (`robot.base.xyz`, as the --base-xyz flag sets it): the pose's row.
  const size_t dot = key.rfind('.');
  if (dot == std::string::npos) return nullptr;
  const schema::Doc* parent = find_option(key.substr(0, dot));
  return parent && parent->kind == "pose" ? parent : nullptr;
}

namespace {

// A table cell's text: a `|` would end the cell.
void append_cell(std::string& out, const std::string& text, bool is_code) {
  out += ' ';
  if (is_code && !text.empty()) out += '`';
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  if (is_code && !text.empty()) out += '`';
  out += " |";
}

}  // namespace

std::string options_markdown(const std::string& section) {
  for (const auto& [name, rows] : job_options()) {
    if (name != section) continue;
    std::string out = "| key | kind | default | range | meaning |\n|---|---|---|---|---|\n";
    for (const schema::Doc& d : rows) {
      out += '|';
      append_cell(out, d.key, true);
      append_cell(out, d.kind, false);
      append_cell(out, d.default_text, true);
      append_cell(out, d.range, false);
      append_cell(out, d.help, false);
      out += '\n';
    }
    return out;
  }
  throw OptionError(section, "no such job section");
}

nlohmann::json to_json(const Value& v) {
  switch (v.type()) {
    case Value::Type::null:
      return nullptr;
    case Value::Type::scalar:
      if (v.scalar_kind() == Value::Scalar::boolean) return v.scalar() == "true";
      if (v.scalar_kind() == Value::Scalar::number) return nlohmann::json::parse(v.scalar());
      return v.scalar();
    case Value::Type::list: {
      nlohmann::json out = nlohmann::json::array();
      for (const Value& x : v.items()) out.push_back(to_json(x));
      return out;
    }
    case Value::Type::map: {
      nlohmann::json out = nlohmann::json::object();
      for (const auto& [k, x] : v.entries()) out[k] = to_json(x);
      return out;
    }
  }
  return nullptr;
}

}  // namespace nde5d::pipeline
