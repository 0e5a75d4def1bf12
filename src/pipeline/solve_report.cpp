#include "nde5d/pipeline/solve_report.hpp"

#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/core/text.hpp"
#include "nde5d/io/csv_rows.hpp"
#include "nde5d/kin/controller.hpp"
#include "solve_json.hpp"

namespace nde5d::pipeline {

constexpr double kDeg = 180.0 / std::numbers::pi;

namespace {

std::string configuration_text(const kin::Configuration& c) {
  return fmt::format("{}-{}-{}", c.is_front ? "front" : "back", c.is_up ? "up" : "down",
                     c.is_flip ? "flip" : "noflip");
}

}  // namespace

namespace {

constexpr const char* kJointsHeader =
    "index,kind,segment,row,reachable,j1,j2,j3,j4,j5,j6,c1,c2,c3,c4,c5,c6,configuration,"
    "turns,tool_z_deg,wrist_deg,limit_margin_deg,limit_margin_joint,failure,limit_joint";

}  // namespace

std::string joints_csv(const Toolpath& path, const kin::RobotModel& robot,
                       const kin::PathSolution& s) {
  std::string out = std::string(kJointsHeader) + "\n";
  for (std::size_t i = 0; i < path.waypoints.size(); ++i) {
    const Waypoint& w = path.waypoints[i];
    const kin::WaypointJoints& j = s.waypoints[i];
    out += fmt::format("{},{},{},{},{}", i, to_string(w.kind), w.segment, w.row,
                       j.is_reachable ? 1 : 0);
    if (j.is_reachable) {
      const kin::Joints c = kin::to_controller(robot, j.q);
      for (double v : j.q) out += fmt::format(",{:.6f}", v * kDeg);
      for (double v : c) out += fmt::format(",{:.6f}", v * kDeg);
      out += fmt::format(",{},{} {} {} {} {} {},{:.6f},{:.6f},{:.6f},{},{},",
                         configuration_text(j.configuration), j.configuration.turns[0],
                         j.configuration.turns[1], j.configuration.turns[2],
                         j.configuration.turns[3], j.configuration.turns[4],
                         j.configuration.turns[5], j.tool_z_rad * kDeg, j.wrist_angle_rad * kDeg,
                         j.limit_margin_rad * kDeg, j.limit_margin_joint + 1, "none");
    } else {
      out += ",,,,,,,,,,,,,,,,,,,";
      out += fmt::format("{},{}", kin::to_string(j.failure),
                         j.limit_joint >= 0 ? std::to_string(j.limit_joint + 1) : "");
    }
    out += "\n";
  }
  return out;
}

kin::PathSolution read_joints_csv(const std::string& text, const std::string& source,
                                  const Toolpath& path) {
  kin::PathSolution s;
  io::for_each_csv_row(text, source, kJointsHeader, [&](const std::string& where, const auto& f) {
    if (f.size() < 11) throw InputError(where + ": expected at least 11 fields");
    const size_t index = s.waypoints.size();
    if (io::csv_number<size_t>(f[0], where, "index") != index)
      throw InputError(cat(where, ": index ", f[0], ", expected ", std::to_string(index)));
    kin::WaypointJoints w;
    w.is_reachable = f[4] == "1";
    if (!w.is_reachable && f[4] != "0") throw InputError(where + ": reachable must be 0 or 1");
    static constexpr const char* kNames[6] = {"j1", "j2", "j3", "j4", "j5", "j6"};
    if (w.is_reachable)
      for (size_t j = 0; j < 6; ++j)
        w.q[j] = io::csv_number<double>(f[5 + j], where, kNames[j]) / kDeg;
    s.waypoints.push_back(w);
  });
  if (s.waypoints.size() != path.waypoints.size())
    throw InputError(source + ": " + std::to_string(s.waypoints.size()) + " rows for a path of " +
                     std::to_string(path.waypoints.size()) + " waypoints");
  return s;
}

nlohmann::ordered_json solve_json(const Toolpath& path, const kin::RobotModel& robot,
                                  const kin::PathSolution& s, const kin::ScanTime& t) {
  nlohmann::ordered_json j;
  j["robot"] = robot.name;
  j["joint_units"] = "deg in joints.csv; j = model (URDF) convention, c = controller's";
  const int n = static_cast<int>(path.waypoints.size());
  j["waypoints"] = n;
  j["reachable"] = n - static_cast<int>(s.unreachable.size());
  j["unreachable_count"] = s.unreachable.size();
  j["unreachable_surface"] = s.unreachable_surface;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (int i : s.unreachable) {
    const Waypoint& w = path.waypoints[i];
    nlohmann::ordered_json u;
    u["index"] = i;
    u["kind"] = to_string(w.kind);
    u["segment"] = w.segment;
    u["row"] = w.row;
    u["col"] = w.col;
    u["failure"] = kin::to_string(s.waypoints[i].failure);
    if (s.waypoints[i].limit_joint >= 0) u["limit_joint"] = s.waypoints[i].limit_joint + 1;
    list.push_back(u);
  }
  j["unreachable"] = list;
  j["near_singular"] = s.near_singular;
  j["near_limit"] = s.near_limit;
  j["joint_wraps"] = s.wraps;  // a joint stopped by its limit unwinds mid-run
  j["tool_z_turned"] = s.tool_z_turned;
  // What the whole-path choice of configurations minimised (kin::PathSolution).
  j["joint_travel_rad"] = s.joint_travel_rad;
  j["joint_move_time_s"] = s.joint_move_time_s;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (const kin::SegmentRun& r : s.runs) {
    kin::Configuration c;
    c.is_front = (r.configuration_index & 4) == 0;
    c.is_up = (r.configuration_index & 2) == 0;
    c.is_flip = (r.configuration_index & 1) != 0;
    runs.push_back({{"segment", r.segment},
                    {"first", r.first},
                    {"last", r.last},
                    {"configuration", r.configuration_index < 0 ? "none" : configuration_text(c)}});
  }
  j["segments"] = runs;
  nlohmann::ordered_json time;
  time["total_s"] = t.total_s();
  time["scan_s"] = t.scan_s;
  time["move_s"] = t.move_s;
  time["moves_estimated"] = t.moves_estimated;
  nlohmann::ordered_json segs = nlohmann::ordered_json::array();
  for (const kin::SegmentTime& g : t.segments)
    segs.push_back({{"segment", g.segment}, {"scan_s", g.scan_s}, {"move_s", g.move_s}});
  time["segments"] = segs;
  j["time"] = time;
  return j;
}

}  // namespace nde5d::pipeline
