#include "nde5d/kin/options_schema.hpp"

#include <numbers>

namespace nde5d::kin {

using schema::Range;
using schema::Schema;

const Schema<CellFrames>& cell_frames_schema() {
  static const Schema<CellFrames> s = [] {
    Schema<CellFrames> t;
    t.pose("base", &CellFrames::T_world_base, "Robot base_link in the part's (world) frame");
    t.pose("tool", &CellFrames::T_flange_tool,
           "Probe TCP on the flange (tool0), z along the probe");
    t.check([](const CellFrames& c, const std::string&) { c.validate(); });
    return t;
  }();
  return s;
}

namespace {

const Schema<PathSolveOptions>& tool_z_schema() {
  static const Schema<PathSolveOptions> s = [] {
    Schema<PathSolveOptions> t;
    t.boolean("free", &PathSolveOptions::is_tool_z_free,
              "The probe may turn about its own axis when that helps");
    t.angle("range", &PathSolveOptions::tool_z_range_rad, Range::closed(0, std::numbers::pi),
            "Largest turn either way");
    t.angle("step", &PathSolveOptions::tool_z_step_rad, Range::above(0), "Search step");
    return t;
  }();
  return s;
}

}  // namespace

const Schema<PathSolveOptions>& path_solve_options_schema() {
  static const Schema<PathSolveOptions> s = [] {
    Schema<PathSolveOptions> t;
    t.angle("wrist_margin", &PathSolveOptions::wrist_margin_rad, Range::at_least(0),
            "Near the wrist singularity when |J5| is below this");
    t.angle("joint_margin", &PathSolveOptions::joint_margin_rad, Range::at_least(0),
            "Near a joint limit when closer than this");
    t.section(
        "tool_z", [](PathSolveOptions& o) -> PathSolveOptions& { return o; }, tool_z_schema(),
        "Turning the tool about its axis near the wrist singularity");
    t.check([](const PathSolveOptions& o, const std::string&) { o.validate(); });
    return t;
  }();
  return s;
}

const Schema<TimingOptions>& timing_options_schema() {
  static const Schema<TimingOptions> s = [] {
    Schema<TimingOptions> t;
    t.speed("scan_speed", &TimingOptions::scan_speed_mps, Range::above(0),
            "TCP speed along surface rows");
    t.number("joint_speed_scale", &TimingOptions::joint_speed_scale, Range::above_to(0, 1),
             "Fraction of the joints' speeds for moves");
    t.check([](const TimingOptions& o, const std::string&) { o.validate(); });
    return t;
  }();
  return s;
}

}  // namespace nde5d::kin
