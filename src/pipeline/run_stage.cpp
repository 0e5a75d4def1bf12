#include "nde5d/pipeline/run_stage.hpp"

#include <xxhash.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>

#include "job_schema.hpp"
#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/motion/arm.hpp"
#include "nde5d/motion/arm_check.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/motion/joint_transit.hpp"
#include "nde5d/post/from_path.hpp"
#include "solve_json.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

namespace fs = std::filesystem;

// A stage run into `from` (a scratch folder of the run's staging) gives its
// files but report.json to the run's output (`staged`: name -> staged path);
// its report is returned.
nlohmann::json adopt(const fs::path& from, const std::vector<std::string>& files,
                     io::StagedOutput& out, std::map<std::string, fs::path>& staged) {
  for (const std::string& name : files)
    if (name != "report.json") {
      staged[name] = out.stage_path(name);
      fs::rename(from / name, staged[name]);
    }
  return nlohmann::json::parse(io::read_text_file(from / "report.json"));
}

// A stage's warnings join the run's.
void take_warnings(const nlohmann::json& stage_report, nlohmann::json& report) {
  if (stage_report.contains("warnings"))
    for (const nlohmann::json& w : stage_report["warnings"]) report["warnings"].push_back(w);
}

// Stage reuse. A reusable stage's key hashes what decides its files: its
// options, the bytes of its inputs and the keys of the stages it takes
// from. When the last run in the folder recorded the same key, its files
// are still there and the stage comes before --from, they are linked into
// this run's staging instead of being made again.
std::string key_of(std::vector<std::string> parts) {
  parts.push_back(software().dump());  // another build makes its files again
  XXH3_state_t* state = XXH3_createState();
  XXH3_64bits_reset(state);
  for (const std::string& p : parts) {
    const std::uint64_t n = p.size();  // each part's length first: no two splits collide
    XXH3_64bits_update(state, &n, sizeof n);
    XXH3_64bits_update(state, p.data(), p.size());
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(XXH3_64bits_digest(state)));
  XXH3_freeState(state);
  return hex;
}

// Every file under `path` (or the file), by name and content hash.
std::string tree_hash(const fs::path& path) {
  if (!fs::exists(path)) return "missing:" + path.string();
  if (!fs::is_directory(path)) return describe_input(path).value("xxh3_64", "");
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(path))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<std::string> parts;
  for (const fs::path& f : files) {
    parts.push_back(fs::relative(f, path).string());
    parts.push_back(describe_input(f).value("xxh3_64", ""));
  }
  return key_of(parts);
}

class StageCache {
 public:
  StageCache(const fs::path& dir, std::optional<RunStage> from) : dir_(dir), from_(from) {
    const fs::path file = dir / "report.json";
    if (!fs::exists(file)) return;
    try {
      last_ = nlohmann::json::parse(io::read_text_file(file)).value("stages", nlohmann::json());
    } catch (const nlohmann::json::exception&) {
      last_ = nlohmann::json();  // not ours, or cut short: nothing is reused
    }
  }
  /// The last run's record of `stage` if it can be reused with `key`.
  [[nodiscard]] const nlohmann::json* reusable(RunStage stage, const std::string& key) const {
    if (from_ && stage >= *from_) return nullptr;
    const std::string name(enum_name(stage));
    if (!last_.is_object() || !last_.contains(name)) return nullptr;
    const nlohmann::json& r = last_[name];
    // A record of another shape (an edited report) is not reused.
    if (!r.is_object() || !r.contains("key") || !r["key"].is_string() ||
        r["key"].get<std::string>() != key || !r.contains("report") || !r.contains("files") ||
        !r["files"].is_array())
      return nullptr;
    for (const nlohmann::json& f : r["files"])
      if (!f.is_string() || !fs::exists(dir_ / f.get<std::string>())) return nullptr;
    return &r;
  }
  /// The last run's files of `record` into this run's staging (name ->
  /// staged path): hard links where the file system allows, copies elsewhere.
  void adopt(const nlohmann::json& record, io::StagedOutput& out,
             std::map<std::string, fs::path>& staged) const {
    for (const nlohmann::json& f : record["files"]) {
      const std::string name = f.get<std::string>();
      staged[name] = out.stage_path(name);
      std::error_code ec;
      fs::create_hard_link(dir_ / name, staged[name], ec);
      if (ec) fs::copy_file(dir_ / name, staged[name], fs::copy_options::overwrite_existing, ec);
      if (ec) throw FileError((dir_ / name).string(), "cannot reuse (" + ec.message() + ")");
    }
  }

 private:
  fs::path dir_;
  std::optional<RunStage> from_;
  nlohmann::json last_;
};

// What report.json keeps of a stage for the next run: its section and
// its warnings.
nlohmann::json stage_record(const std::string& key, bool reused, const nlohmann::json& report,
                            const std::vector<std::string>& files,
                            const nlohmann::json& warnings = nlohmann::json::array()) {
  nlohmann::json names = nlohmann::json::array();
  for (const std::string& f : files)
    if (f != "report.json") names.push_back(f);
  return {{"key", key},
          {"reused", reused},
          {"files", names},
          {"report", report},
          {"warnings", warnings}};
}

// The plan's part of report.json (its counts, the mesh's, the order's,
// the links' and the certificate's sections) joins the run's at the top.
void merge_plan_section(const nlohmann::json& section, nlohmann::json& report) {
  for (const auto& [name, value] : section.items()) {
    if (name == "inputs")
      for (const auto& [input, description] : value.items()) report["inputs"][input] = description;
    else
      report[name] = value;
  }
}

// Every joint move of `path` (by post's motion table) between two solved
// waypoints that is not clear gets the via-points of a joint-space transit
// (motion::plan_joint_transit), inserted as transit waypoints. Returns how
// many moves were re-planned.
size_t add_joint_transits(Toolpath& path, const kin::PathSolution& solution,
                          const motion::ArmModel& arm, const RobotJob& r,
                          const post::PostOptions& post, const motion::Cell& cell,
                          const motion::SafetyOptions& safety) {
  const std::vector<motion::CommandedMove> moves = motion::commanded_moves(
      path, post.motion, post.digital_output >= 0, motion::ZoneRule::exact_stop);
  Toolpath out;
  size_t added = 0;
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    out.waypoints.push_back(path.waypoints[i]);
    if (i + 1 == path.waypoints.size() || moves[i + 1].move != motion::MoveType::joint) continue;
    const kin::WaypointJoints &a = solution.waypoints[i], &b = solution.waypoints[i + 1];
    if (!a.is_reachable || !b.is_reachable ||
        motion::is_joint_move_clear(arm, cell, safety, a.q, b.q, r.arm_sample_spacing_m))
      continue;
    const auto via =
        motion::plan_joint_transit(arm, r.robot, cell, safety, a.q, b.q, r.arm_sample_spacing_m);
    if (!via || via->empty()) continue;  // the certificate reports the move
    for (const kin::Joints& q : *via) {
      Waypoint w = path.waypoints[i + 1];
      w.kind = WaypointKind::transit;
      w.T_world_tool = motion::world_tool_pose(arm, q);
      w.normal = Eigen::Vector3d::Zero();
      w.face = -1;
      out.waypoints.push_back(w);
    }
    ++added;
  }
  if (added > 0) path = std::move(out);
  return added;
}

// A reused plan's summary: its path as toolpath.npy holds it, its counts
// as its report section gives them.
PlanSummary reused_plan_summary(const nlohmann::json& section, Toolpath path) {
  PlanSummary s;
  s.path = std::move(path);
  s.length = path_length(s.path);
  s.rays = section.value("rays", 0L);
  s.hits = section.value("hits", 0L);
  s.misses = section.value("misses", 0L);
  s.back_faces = section.value("back_faces", 0L);
  s.is_linked = section.contains("link");
  s.is_checked = section.contains("certificate");
  if (s.is_checked) s.violations = section["certificate"].value("violation_count", size_t{0});
  if (section.contains("coverage")) {
    s.coverage = section["coverage"].value("fraction", 0.0);
    if (section["coverage"].contains("min_coverage"))
      s.min_coverage = section["coverage"]["min_coverage"].get<double>();
  }
  return s;
}

// simulate -> fuse on the planned path, each run as its command runs it, in
// scratch folders whose files join the run's (all or none, as the rest).
void scan_stages(const Job& job, const std::string& robot_options, const StageCache& cache,
                 io::StagedOutput& out, nlohmann::json& report, Timings& timings,
                 Progress* progress, RunSummary& summary) {
  if (job.plan ? !job.plan->mesh && !job.reconstruct : !job.mesh)
    throw OptionError(job.simulate ? "simulate" : "fuse",
                      "needs the part's mesh (mesh: or reconstruct:)");
  const fs::path work = out.scratch_path("scan");
  fs::create_directories(work);
  MeshSource mesh;
  if (const auto& given = job.plan ? job.plan->mesh : job.mesh)
    mesh = *given;
  else  // the reconstruction's, as mesh.ply holds it
    mesh.path = out.staged("mesh.ply");
  const fs::path toolpath = out.staged("toolpath.npy");
  std::map<std::string, fs::path> staged;
  // The part as read (its bytes and units, not where it is), the path,
  // and the robot (its options and, from a file, the file's bytes).
  const std::string mesh_hash = tree_hash(mesh.path) + mesh.units;
  const std::string path_hash = tree_hash(toolpath);
  // The last run's files and report section of `stage` when its key is
  // unchanged (recorded either way); null when the stage must run.
  auto reuse = [&](RunStage stage, const std::string& key,
                   const char* section) -> const nlohmann::json* {
    const nlohmann::json* last = cache.reusable(stage, key);
    if (!last) return nullptr;
    cache.adopt(*last, out, staged);
    report[section] = (*last)["report"];
    take_warnings(*last, report);
    std::vector<std::string> files;
    for (const nlohmann::json& f : (*last)["files"]) files.push_back(f.get<std::string>());
    report["stages"][std::string(enum_name(stage))] = stage_record(
        key, true, report[section], files, last->value("warnings", nlohmann::json::array()));
    return last;
  };
  std::optional<SimulateSummary> simulated;
  std::string simulate_key;
  if (job.simulate) {
    timings.start("simulate");
    simulate_key =
        key_of({"simulate", to_json(simulate_section_schema().encode(job.simulate->options)).dump(),
                robot_options, mesh_hash, path_hash});
    if (const nlohmann::json* last = reuse(RunStage::simulate, simulate_key, "simulate")) {
      const nlohmann::json& r = report["simulate"];
      SimulateSummary s;
      s.poses = r.value("poses", size_t{0});
      s.readings = r.value("readings", size_t{0});
      s.defects = r.value("defects", size_t{0});
      s.duration_s = r.value("duration_s", 0.0);
      s.files = (*last)["files"].get<std::vector<std::string>>();
      simulated = s;
    } else {
      SimulateJob s = *job.simulate;
      s.mesh = mesh;
      s.toolpath = toolpath;
      s.robot = job.robot;
      simulated = run_simulate(s, work / "simulate", progress);
      const nlohmann::json sub = adopt(work / "simulate", simulated->files, out, staged);
      report["simulate"] = sub["simulate"];
      take_warnings(sub, report);
      report["stages"]["simulate"] =
          stage_record(simulate_key, false, report["simulate"], simulated->files,
                       sub.value("warnings", nlohmann::json::array()));
    }
    summary.simulate = simulated;
  }
  if (job.fuse) {
    timings.start("fuse");
    // Its key: its options as the job gives them, and its logs: the
    // simulation's (by its key) or the bytes of the files it names.
    std::vector<std::string> parts = {"fuse",
                                      to_json(fuse_section_schema().encode(*job.fuse)).dump(),
                                      robot_options, mesh_hash, path_hash};
    if (simulated) {
      parts.push_back(simulate_key);
    } else {
      parts.push_back(tree_hash(job.fuse->poses));
      if (job.fuse->readings) parts.push_back(tree_hash(*job.fuse->readings));
      if (job.fuse->ascans)
        parts.insert(parts.end(),
                     {tree_hash(job.fuse->ascans->data), tree_hash(job.fuse->ascans->times)});
    }
    const std::string key = key_of(parts);
    if (const nlohmann::json* last = reuse(RunStage::fuse, key, "nde")) {
      const nlohmann::json& r = report["nde"];
      FuseSummary s;
      s.readings_in = r.value("readings_in", size_t{0});
      s.imaged = r.value("imaged", size_t{0});
      s.set_aside = s.readings_in - s.imaged;
      s.clock.offset_s = r.value("clock_offset_s", 0.0);
      s.clock.uncertainty_s = r.value("clock_offset_uncertainty_s", 0.0);
      if (r.contains("clock")) s.clock.method = r["clock"].value("method", "");
      s.files = (*last)["files"].get<std::vector<std::string>>();
      summary.fuse = s;
    } else {
      FuseJob f = *job.fuse;
      f.mesh = mesh;
      f.toolpath = toolpath;
      f.robot = job.robot;
      if (simulated) {  // the logs just staged
        f.poses = staged.at("poses.csv");
        if (f.ascans) {
          f.ascans->data = staged.at("ascans.npy");
          f.ascans->times = staged.at("ascan_t.csv");
        } else {
          f.readings = staged.at("readings.csv");
        }
      }
      const FuseSummary fused = run_fuse(f, work / "fuse", progress);
      const nlohmann::json sub = adopt(work / "fuse", fused.files, out, staged);
      report["nde"] = sub["nde"];
      take_warnings(sub, report);
      report["stages"]["fuse"] = stage_record(key, false, report["nde"], fused.files,
                                              sub.value("warnings", nlohmann::json::array()));
      summary.fuse = fused;
    }
  }
}

}  // namespace

RunSummary run_job(const Job& job, const std::filesystem::path& out_dir, Progress* progress,
                   const RunControl& control) {
  Timings timings(progress);
  nlohmann::json report = {
      {"command", "run"}, {"software", software()}, {"options", to_json(encode_job(job))}};
  RunSummary summary;
  const StageCache cache(out_dir, control.from);
  report["stages"] = nlohmann::json::object();
  // The robot's options and, from a file, the file's bytes: part of every
  // key the robot decides.
  std::string robot_options;
  if (job.robot) {
    robot_options = to_json(robot_section_schema().encode(*job.robot)).dump();
    if (fs::is_regular_file(job.robot->model)) robot_options += tree_hash(job.robot->model);
    if (job.robot->collision_urdf)  // the URDF and its meshes beside it
      robot_options += tree_hash(job.robot->collision_urdf->parent_path());
  }
  // Each stage's files: made by this run, or the last run's when reused.
  std::vector<std::function<void(io::StagedOutput&, std::map<std::string, fs::path>&)>> files;
  auto adopt_later = [&](const nlohmann::json& record) {
    files.emplace_back(
        [&cache, &record](io::StagedOutput& out, std::map<std::string, fs::path>& staged) {
          cache.adopt(record, out, staged);
        });
  };

  std::optional<ReconstructOutcome> reconstruction;
  std::string reconstruct_key;
  if (job.reconstruct) {
    const ReconstructJob& r = *job.reconstruct;
    std::vector<std::string> parts = {"reconstruct",
                                      to_json(reconstruct_section_schema().encode(r)).dump(),
                                      tree_hash(r.capture)};
    if (r.empty_scene) parts.push_back(tree_hash(*r.empty_scene));
    if (r.reference) parts.push_back(tree_hash(*r.reference));
    reconstruct_key = key_of(parts);
    const nlohmann::json* last = cache.reusable(RunStage::reconstruct, reconstruct_key);
    if (last) {
      // The mesh as mesh.ply holds it (float coordinates).
      timings.start("load");
      ReconstructSummary s;
      s.mesh = io::read_mesh(out_dir / "mesh.ply");
      report["reconstruct"] = (*last)["report"];
      s.views_used = report["reconstruct"].value("views_used", size_t{0});
      s.views_refused = report["reconstruct"].value("views_refused", size_t{0});
      s.points = report["reconstruct"].value("points", size_t{0});
      summary.reconstruct = std::move(s);
      adopt_later(*last);
    } else {
      nlohmann::json section = nlohmann::json::object();
      reconstruction = reconstruct_part(r, timings, section);
      report["reconstruct"] = std::move(section);
      summary.reconstruct = reconstruction->summary;
      files.emplace_back([&reconstruction](io::StagedOutput& out, auto&) {
        stage_reconstruction(out, *reconstruction);
      });
    }
    report["stages"]["reconstruct"] = stage_record(
        reconstruct_key, last != nullptr, report["reconstruct"], {"mesh.ply", "cloud.ply"});
  }

  std::optional<PlanOutcome> planned;
  std::string path_key;  // what the path is: the plan's key, or the given file's bytes
  if (job.toolpath) {    // a path planned before: the chain starts here
    timings.start("load");
    PlanOutcome given;
    given.summary.path = io::read_toolpath(*job.toolpath);
    report["inputs"]["toolpath"] = describe_input(*job.toolpath);
    if (job.mesh) report["inputs"]["mesh"] = describe_input(job.mesh->path);
    report["waypoints"] = given.summary.path.waypoints.size();
    planned = std::move(given);
    path_key = tree_hash(*job.toolpath);
    files.emplace_back([&planned, &job](io::StagedOutput& out, auto&) {
      stage_toolpath(out, *planned, job.files);
    });
  }
  if (job.plan) {
    const PlanJob& p = *job.plan;
    std::vector<std::string> parts = {"plan", to_json(encode_plan_job(p)).dump()};
    parts.push_back(p.mesh ? tree_hash(p.mesh->path) : reconstruct_key);
    for (const MeshSource& o : p.obstacles) parts.push_back(tree_hash(o.path));
    for (const plan::Approach& a : p.plan.approaches) {  // regions' files
      if (a.region_mesh) parts.push_back(tree_hash(a.region_mesh->path));
      if (!a.faces_file.empty()) parts.push_back(tree_hash(a.faces_file));
    }
    const bool timed = p.organize && p.organize->weight == order::Weight::time && job.robot;
    if (timed) parts.push_back(robot_options);
    // With a robot, the certificate is of the commanded motion, made after solving.
    const bool certify = !job.robot;
    parts.push_back(certify ? "certified" : "certified after solving");
    path_key = key_of(parts);
    nlohmann::json section = nlohmann::json::object();
    if (const nlohmann::json* last = cache.reusable(RunStage::plan, path_key)) {
      // The path as toolpath.npy holds it; the counts as the last run reported them.
      timings.start("load");
      PlanOutcome reused;
      reused.summary =
          reused_plan_summary((*last)["report"], io::read_toolpath(out_dir / "toolpath.npy"));
      planned = std::move(reused);
      section = (*last)["report"];
      take_warnings(*last, report);
      report["stages"]["plan"] =
          stage_record(path_key, true, section, (*last)["files"].get<std::vector<std::string>>(),
                       last->value("warnings", nlohmann::json::array()));
      adopt_later(*last);
    } else {
      // A job with its own mesh plans on that; otherwise on the reconstruction.
      std::optional<Mesh> mesh;
      if (!p.mesh && summary.reconstruct) mesh = summary.reconstruct->mesh;
      // With a robot, `order.weight: time` weighs moves by the arm's travel time.
      TimeWeight time_weight;
      if (job.robot)
        time_weight = [&r = *job.robot](const Toolpath& rows) {
          return kin::time_weight(r.robot, r.cell, rows, r.solve, r.timing);
        };
      planned = plan_part(p, std::move(mesh), time_weight, timings, section, certify);
      const nlohmann::json warnings = section.value("warnings", nlohmann::json::array());
      section.erase("warnings");
      take_warnings({{"warnings", warnings}}, report);
      std::vector<std::string> names = p.files.names(planned->summary.path.waypoints.size());
      if (!planned->certificate_json.empty()) names.push_back("certificate.json");
      if (planned->coverage_part) names.push_back("coverage.ply");
      report["stages"]["plan"] = stage_record(path_key, false, section, names, warnings);
      files.emplace_back([&planned, &p, certify](io::StagedOutput& out, auto&) {
        stage_toolpath(out, *planned, p.files, certify);
      });
    }
    merge_plan_section(section, report);
    summary.plan = planned->summary;
  }

  // solve -> post. A reused solve gives no joint solution to post from, so
  // it is reused only with its program (or without a post: section).
  std::optional<kin::PathSolution> solution;
  post::ProgramFiles program;
  if (job.robot && planned) {
    const post::PostOptions post_options = job.post ? *job.post : post::PostOptions{};
    // The commanded motion (what post writes) decides the certificate.
    const std::string solve_key =
        key_of({"solve", robot_options, path_key,
                to_json(post_section_schema().encode(post_options)).dump()});
    std::string post_key;
    const nlohmann::json* last_post = nullptr;
    if (job.post) {
      post_key =
          key_of({"post", to_json(post_section_schema().encode(*job.post)).dump(), solve_key});
      last_post = cache.reusable(RunStage::post, post_key);
    }
    const nlohmann::json* last_solve = cache.reusable(RunStage::solve, solve_key);
    if (job.post && !last_post) last_solve = nullptr;
    // The solve's files: joints.csv and, with a part to certify against,
    // the certificate of the commanded motion.
    const bool certify = job.plan && (job.plan->mesh || summary.reconstruct);
    std::vector<std::string> names = {"joints.csv"};
    if (certify) names.push_back("certificate.json");
    nlohmann::json section;
    if (last_solve) {
      section = (*last_solve)["report"];
      report["robot"] = section["robot"];
      for (const char* key : {"joint_transits", "waypoints", "path_length_m"})
        if (section.contains(key)) report[key] = section[key];
      if (section.contains("certificate")) {
        report["certificate"] = section["certificate"];
        summary.plan->is_checked = true;
        summary.plan->violations = section["certificate"].value("violation_count", size_t{0});
      }
      adopt_later(*last_solve);
    } else {
      const RobotJob& r = *job.robot;
      const Toolpath& path = planned->summary.path;
      // With a part, the cell is built first: the solve keeps joint moves
      // that would hit it out of its choice, and the certificate checks it.
      std::optional<motion::Cell> cell;
      const motion::SafetyOptions safety =
          job.plan ? safety_of(*job.plan) : motion::SafetyOptions{};
      std::optional<motion::ArmModel> arm;
      kin::PathSolveOptions solve = r.solve;
      if (certify) {
        timings.start("load");
        Mesh part = job.plan->mesh ? io::read_mesh(job.plan->mesh->path,
                                                   {units::length_scale(job.plan->mesh->units)})
                                   : summary.reconstruct->mesh;
        cell.emplace(part_cell(*job.plan, std::move(part), timings));
        arm.emplace(certified_arm(r, safety.probe));
        solve.is_joint_move_clear = [&](const kin::Joints& a, const kin::Joints& b) {
          return motion::is_joint_move_clear(*arm, *cell, safety, a, b, r.arm_sample_spacing_m);
        };
      }
      timings.start("solve");
      solution = kin::solve_path(r.robot, r.cell, path, solve);
      if (certify) {
        // Joint moves that no branch makes clear go through via-points
        // planned in joint space; the path is solved again with them.
        timings.start("transits");
        const size_t added = add_joint_transits(planned->summary.path, *solution, *arm, r,
                                                post_options, *cell, safety);
        if (added > 0) {
          solution = kin::solve_path(r.robot, r.cell, path, solve);
          summary.plan->path = path;
          summary.plan->length = path_length(path);
          report["waypoints"] = path.waypoints.size();
          report["path_length_m"] = {{"surface", summary.plan->length.surface_m},
                                     {"transit", summary.plan->length.transit_m},
                                     {"total", summary.plan->length.total_m()}};
        }
        report["joint_transits"] = added;
        // The path's counts change with the via-points: the next run that
        // reuses this stage restores them with it.
        for (const char* key : {"joint_transits", "waypoints", "path_length_m"})
          section[key] = report[key];
      }
      const kin::ScanTime time = kin::estimate_time(r.robot, path, *solution, r.timing);
      report["robot"] = solve_json(path, r.robot, *solution, time);
      report["robot"]["model"] = r.model;
      section["robot"] = report["robot"];
      if (certify) {
        timings.start("check");
        const motion::CommandedPath commanded =
            commanded_path(r, post_options, path, *solution, safety);
        // The probe body runs from its face back to the flange: a tool frame
        // that puts the flange elsewhere makes one of the two wrong (the
        // default probe of a job without motion: is a guess either way).
        const double flange_a = -r.cell.T_flange_tool.inverse().translation().z();
        const double body_end = safety.probe.tcp_offset_m + safety.probe.length_m;
        if (job.plan->motion && std::abs(flange_a - body_end) > 0.005) {
          char text[300];
          std::snprintf(text, sizeof text,
                        "the probe body (motion.probe.tcp_offset + length = %.0f mm) does not end "
                        "at the flange, which robot.tool puts %.0f mm behind the TCP: the "
                        "certificate checks the body as given",
                        body_end * 1e3, flange_a * 1e3);
          report["warnings"].push_back(text);
        }
        record_certificate(motion::check_path(path, *cell, safety, &commanded), *job.plan, *planned,
                           report);
        summary.plan->is_checked = true;
        summary.plan->violations = planned->summary.violations;
        section["certificate"] = report["certificate"];
      }
      files.emplace_back([&, certify](io::StagedOutput& out, auto&) {
        out.stage("joints.csv", joints_csv(planned->summary.path, job.robot->robot, *solution));
        if (certify) out.stage("certificate.json", planned->certificate_json);
      });
    }
    report["stages"]["solve"] = stage_record(solve_key, last_solve != nullptr, section, names);
    summary.robot = true;
    summary.scan_time_s = report["robot"]["time"].value("total_s", 0.0);
    summary.unreachable = report["robot"].value("unreachable_count", size_t{0});
    if (last_post) {
      report["post"] = (*last_post)["report"];
      adopt_later(*last_post);
    } else if (job.post) {
      timings.start("post");
      program = write_robot_program(planned->summary.path, *solution, *job.robot, *job.post);
      report["post"] = program_report(*job.post, program);
      files.emplace_back([&program](io::StagedOutput& out, auto&) {
        for (const auto& [name, text] : program) out.stage(name, text);
      });
    }
    if (job.post) {
      std::vector<std::string> names;
      for (const nlohmann::json& f : report["post"]["files"]) names.push_back(f.get<std::string>());
      report["stages"]["post"] =
          stage_record(post_key, last_post != nullptr, report["post"], names);
    }
  }

  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    std::map<std::string, fs::path> staged;
    for (const auto& stage_files : files) stage_files(out, staged);
    if (job.simulate || job.fuse)
      scan_stages(job, robot_options, cache, out, report, timings, progress, summary);
  });
  for (const auto& w : report.value("warnings", nlohmann::json::array()))
    summary.warnings.push_back(w.get<std::string>());
  return summary;
}

post::ProgramFiles write_robot_program(const Toolpath& path, const kin::PathSolution& solution,
                                       const RobotJob& robot, post::PostOptions options) {
  post::set_cell_frames(options, robot.robot, robot.cell);
  return post::write_program(post::program_from_solution(path, solution, robot.robot), options);
}

nlohmann::json program_report(const post::PostOptions& options, const post::ProgramFiles& files) {
  nlohmann::json out = {{"format", post::to_string(options.format)},
                        {"program", options.program_name},
                        {"files", nlohmann::json::array()}};
  for (const auto& [name, text] : files) out["files"].push_back(name);
  return out;
}

}  // namespace nde5d::pipeline
