#include "nde5d/pipeline/robot_stage.hpp"

#include <cmath>

#include "job_schema.hpp"
#include "job_tree.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/kin/timing.hpp"
#include "nde5d/kin/urdf_chain.hpp"
#include "nde5d/motion/arm.hpp"
#include "solve_json.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

namespace fs = std::filesystem;

RobotPathJob load(const std::optional<fs::path>& job_file, const std::vector<Override>& overrides,
                  bool with_post) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  RobotPathJob job = decode_naming_file(job_file, [&] {
    RobotPathJob j;
    j.toolpath = decode_toolpath(root, ctx);
    const Value* r = root.find("robot");
    if (!r) throw OptionError("robot.model", "is required");
    j.robot = robot_section_schema().decode(*r, "robot", ctx);
    if (with_post)
      if (const Value* o = root.find("post"))
        j.post = post_section_schema().decode(*o, "post", ctx);
    return j;
  });
  decode_naming_file(job_file, [&] { load_robot_model(job.robot); });
  return job;
}

nlohmann::json options_json(const RobotPathJob& job, bool with_post) {
  Value v = Value::map();
  v.set("toolpath", Value::text(job.toolpath.string()));
  v.set("robot", robot_section_schema().encode(job.robot));
  if (with_post) v.set("post", post_section_schema().encode(job.post));
  return to_json(v);
}

struct Solved {
  Toolpath path;
  kin::PathSolution solution;
  RobotPathSummary summary;
};

Solved solve(const RobotPathJob& job, Timings& timings, nlohmann::json& report) {
  timings.start("load");
  Solved s;
  s.path = io::read_toolpath(job.toolpath);
  report["inputs"]["toolpath"] = describe_input(job.toolpath);
  timings.start("solve");
  const RobotJob& r = job.robot;
  s.solution = kin::solve_path(r.robot, r.cell, s.path, r.solve);
  RobotPathSummary& m = s.summary;
  m.robot = r.robot.name;
  m.waypoints = s.path.waypoints.size();
  m.unreachable = s.solution.unreachable.size();
  m.unreachable_surface = static_cast<size_t>(s.solution.unreachable_surface);
  m.tool_z_turned = static_cast<size_t>(s.solution.tool_z_turned);
  m.near_singular = s.solution.near_singular.size();
  m.near_limit = s.solution.near_limit.size();
  return s;
}

// The arm whose links are the URDF's collision meshes, posed along its own
// chain; refused when that chain is not the robot model's.
motion::ArmModel arm_of_urdf(const RobotJob& r, const fs::path& urdf,
                             const motion::ProbeModel& probe) {
  const kin::UrdfChain chain = kin::read_urdf_chain(urdf.string(), "base_link", "tool0");
  if (chain.actuated_count() != 6)
    throw OptionError("robot.collision_urdf",
                      urdf.string() + ": the chain base_link to tool0 has " +
                          std::to_string(chain.actuated_count()) + " joints, expected 6");
  // The same arm: its tool0 where the model's flange is, over a spread of joints.
  for (int k = 0; k < 16; ++k) {
    kin::Joints q;
    for (int j = 0; j < 6; ++j)
      q[j] = r.robot.lower_rad[j] + (r.robot.upper_rad[j] - r.robot.lower_rad[j]) *
                                        std::fmod(0.37 * (k + 1) * (j + 2), 1.0);
    const double error =
        (kin::urdf_forward(chain, q).translation() - kin::forward(r.robot, q).translation()).norm();
    if (error > 1e-6)
      throw OptionError("robot.collision_urdf",
                        urdf.string() + ": its chain is not robot.model's (the flange differs by " +
                            std::to_string(error) + " m)");
  }
  std::vector<Mesh> meshes;
  for (const kin::UrdfJoint& j : chain.joints) {
    if (j.is_fixed) continue;
    Mesh link;
    for (const kin::UrdfCollisionMesh& m : j.child_meshes) {
      Mesh part = io::read_mesh(m.path);
      for (Eigen::Vector3d& v : part.vertices) v = m.T_link_mesh * v.cwiseProduct(m.scale);
      const int base = static_cast<int>(link.vertices.size());
      link.vertices.insert(link.vertices.end(), part.vertices.begin(), part.vertices.end());
      for (const Eigen::Vector3i& t : part.triangles)
        link.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
    meshes.push_back(std::move(link));
  }
  return motion::arm_from_meshes(chain, meshes, r.cell, probe, r.allowed_collisions);
}

}  // namespace

motion::ArmModel certified_arm(const RobotJob& r, const motion::ProbeModel& probe) {
  return r.collision_urdf
             ? arm_of_urdf(r, *r.collision_urdf, probe)
             : motion::arm_from_kinematics(r.robot, r.cell, probe, r.allowed_collisions);
}

motion::CommandedPath commanded_path(const RobotJob& r, const post::PostOptions& post,
                                     const Toolpath& path, const kin::PathSolution& solution,
                                     const motion::SafetyOptions& safety) {
  motion::CommandedPath c;
  c.arm = certified_arm(r, safety.probe);
  c.robot = r.robot;
  for (const kin::WaypointJoints& w : solution.waypoints)
    c.q.push_back(w.is_reachable ? std::optional(w.q) : std::nullopt);
  c.moves = motion::commanded_moves(path, post.motion, post.digital_output >= 0,
                                    post::zone_rule(post.format));
  c.arm_spacing_m = r.arm_sample_spacing_m;
  return c;
}

RobotPathJob load_solve_job(const std::optional<fs::path>& job_file,
                            const std::vector<Override>& overrides) {
  return load(job_file, overrides, false);
}

RobotPathJob load_post_job(const std::optional<fs::path>& job_file,
                           const std::vector<Override>& overrides) {
  return load(job_file, overrides, true);
}

RobotPathSummary run_solve(const RobotPathJob& job, const fs::path& out_dir, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = {
      {"command", "solve"}, {"software", software()}, {"options", options_json(job, false)}};
  Solved s = solve(job, timings, report);
  const RobotJob& r = job.robot;
  const kin::ScanTime time = kin::estimate_time(r.robot, s.path, s.solution, r.timing);
  s.summary.scan_time_s = time.total_s();
  s.summary.scan_s = time.scan_s;
  s.summary.move_s = time.move_s;
  const nlohmann::ordered_json solved = solve_json(s.path, r.robot, s.solution, time);
  report["robot"] = solved;
  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    out.stage("joints.csv", joints_csv(s.path, r.robot, s.solution));
    out.stage("solve.json", solved.dump(2) + "\n");
  });
  s.summary.files = {"joints.csv", "solve.json", "report.json"};
  return s.summary;
}

RobotPathSummary run_post(const RobotPathJob& job, const fs::path& out_dir, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = {
      {"command", "post"}, {"software", software()}, {"options", options_json(job, true)}};
  Solved s = solve(job, timings, report);
  timings.start("post");
  const post::ProgramFiles program = write_robot_program(s.path, s.solution, job.robot, job.post);
  report["post"] = program_report(job.post, program);
  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    for (const auto& [name, text] : program) {
      out.stage(name, text);
      s.summary.files.push_back(name);
    }
  });
  s.summary.files.push_back("report.json");
  return s.summary;
}

}  // namespace nde5d::pipeline
