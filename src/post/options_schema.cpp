#include "nde5d/post/options_schema.hpp"

namespace nde5d::post {

namespace {

using schema::Range;
using schema::Schema;

const Schema<KindMotion>& kind_motion_schema() {
  static const Schema<KindMotion> s = [] {
    Schema<KindMotion> t;
    t.choice("move", &KindMotion::move, "Joint or linear move to waypoints of this kind");
    t.length("blend", &KindMotion::blend_m, Range::closed(0, 1),
             "Blend distance (0: stop exactly at the target)");
    t.integer("fanuc_cnt", &KindMotion::fanuc_cnt, -1, 100,
              "Fanuc termination: -1 FINE, else CNTn");
    return t;
  }();
  return s;
}

}  // namespace

const Schema<PostOptions>& post_options_schema() {
  static const Schema<PostOptions> s = [] {
    Schema<PostOptions> t;
    t.choice("format", &PostOptions::format, "Robot program format");
    t.text("program", &PostOptions::program_name, "Program name (each vendor's identifier rules)");
    t.integer("user_frame", &PostOptions::user_frame, 0, 99,
              "User frame number (Fanuc 0..9, KUKA base 0..32)");
    t.integer("tool_frame", &PostOptions::tool_frame, 0, 99,
              "Tool frame number (Fanuc 1..10, KUKA 1..16)");
    t.number("tool_mass", &PostOptions::tool_mass_kg, Range::above_to(0, 1000),
             "Tool mass, kg (ABB tooldata)");
    t.speed("speed", &PostOptions::speed_mps, Range::above_to(0, 2), "TCP speed on surface rows");
    t.speed("approach_speed", &PostOptions::approach_speed_mps, Range::above_to(0, 2),
            "Approach and retract TCP speed");
    t.speed("transit_speed", &PostOptions::transit_speed_mps, Range::above_to(0, 2),
            "Transit and home TCP speed");
    t.number("joint_speed", &PostOptions::joint_speed_ratio, Range::above_to(0, 1),
             "Fraction of the joints' speed for joint moves");
    t.number("max_joint_speed", &PostOptions::max_joint_speed_radps, Range::above_to(0, 20),
             "Joint speed at joint_speed 1, rad/s (UR, RoboDK)");
    t.acceleration("acceleration", &PostOptions::acceleration_mps2, Range::above_to(0, 100),
                   "TCP acceleration (UR, RoboDK)");
    t.number("joint_acceleration", &PostOptions::joint_acceleration_radps2, Range::above_to(0, 100),
             "Joint acceleration, rad/s^2 (UR, RoboDK)");
    t.integer("digital_output", &PostOptions::digital_output, -1, 9999,
              "Output on while a surface row is scanned; -1 for none");
    t.text("abb_signal", &PostOptions::abb_signal, "RAPID name of that output (default DO<n>)");
    t.integer("fanuc_max_lines", &PostOptions::fanuc_max_lines, 10, 9999,
              "TP lines per Fanuc program before it is split");
    for (const auto& [kind, name] : EnumNames<WaypointKind>::names)
      t.section(
          std::string(name),
          [k = static_cast<size_t>(kind)](PostOptions& o) -> KindMotion& { return o.motion[k]; },
          kind_motion_schema(), "Motion to " + std::string(name) + " waypoints");
    t.check([](const PostOptions& o, const std::string&) { o.validate(); });
    return t;
  }();
  return s;
}

}  // namespace nde5d::post
