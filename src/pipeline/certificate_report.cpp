// The certificate as JSON, for certificate.json, report.json and people reading them.

#include "nde5d/pipeline/certificate_report.hpp"

#include <cmath>

#include "nde5d/core/enum_names.hpp"

#include "certificate_json.hpp"

namespace nde5d::pipeline {

namespace {

nlohmann::ordered_json length_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

nlohmann::ordered_json options_json(const motion::SafetyOptions& o) {
  nlohmann::ordered_json j;
  j["probe"] = {{"radius", o.probe.radius_m},
                {"length", o.probe.length_m},
                {"tcp_offset", o.probe.tcp_offset_m}};
  j["clearance"] = o.clearance_m;
  j["sample_fraction"] = o.sample_fraction;
  j["standoff"] = o.standoff_m;
  j["standoff_tolerance"] = o.standoff_tolerance_m;
  j["report_distance"] = o.report_distance_m;
  const motion::Workspace& w = o.workspace;
  if (w.shape == motion::Workspace::Shape::box)
    j["workspace"] = {{"box", {point(w.min_m), point(w.max_m)}}};
  else if (w.shape == motion::Workspace::Shape::sphere)
    j["workspace"] = {{"sphere", {{"centre", point(w.centre_m)}, {"radius", w.radius_m}}}};
  else
    j["workspace"] = nullptr;
  return j;
}

// What the certificate of the commanded motion adds: the arm, its sampling
// bound and nearest approach per link, and the motion it assumed per move.
nlohmann::ordered_json commanded_motion_json(const motion::ArmReport& arm) {
  nlohmann::ordered_json j;
  j["links"] = arm.geometry;
  j["sampling_bound"] = arm.sampling_bound_m;
  j["joint_moves"] = arm.joint_moves;
  j["linear_moves"] = arm.linear_moves;
  j["blended"] = arm.blended;
  nlohmann::ordered_json links = nlohmann::ordered_json::array();
  for (const motion::LinkMinClearance& l : arm.links)
    links.push_back({{"link", l.link},
                     {"distance", length_or_null(l.min.distance_m)},
                     {"waypoint", l.min.waypoint},
                     {"move", l.min.is_move},
                     {"point", point(l.min.where)},
                     {"against", l.min.against}});
  j["min_clearance_per_link"] = links;
  // Per waypoint, the move into it as assumed (post writes the same).
  nlohmann::ordered_json moves = nlohmann::ordered_json::array(),
                         zones = nlohmann::ordered_json::array();
  for (const motion::CommandedMove& m : arm.moves) {
    moves.push_back(enum_name(m.move));
    zones.push_back(m.zone_m);
  }
  j["move"] = moves;
  j["zone"] = zones;
  return j;
}

}  // namespace

nlohmann::ordered_json certificate_json(const motion::Certificate& c,
                                        const motion::SafetyOptions& options) {
  nlohmann::ordered_json j;
  j["format"] = "nde5d.certificate";
  j["version"] = 1;
  j["units"] = {{"length", "m"}};
  j["ok"] = c.ok();
  j["waypoints"] = c.waypoints_checked;
  j["segments_checked"] = c.segments_checked;
  j["poses_sampled"] = c.poses_sampled;
  j["distance_queries"] = c.distance_queries;
  j["on_surface"] = c.on_surface;
  j["in_air"] = c.in_air;
  j["sampling_bound"] = c.sampling_bound_m;
  j["options"] = options_json(options);
  const motion::MinClearance& m = c.min_clearance;
  j["min_clearance"] = {{"distance", length_or_null(m.distance_m)},
                        {"waypoint", m.waypoint},
                        {"move", m.is_move},
                        {"point", point(m.where)},
                        {"against", m.against}};
  nlohmann::ordered_json by_kind = nlohmann::ordered_json::object();
  const auto counts = c.counts();
  for (int k = 0; k < motion::kViolationKinds; ++k)
    by_kind[std::string(motion::to_string(static_cast<motion::ViolationKind>(k)))] = counts[k];
  j["violations_by_kind"] = by_kind;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const motion::Violation& v : c.violations)
    list.push_back({{"waypoint", v.waypoint},
                    {"segment", v.segment},
                    {"row", v.row},
                    {"kind", motion::to_string(v.kind)},
                    {"move", v.is_move},
                    {"distance", length_or_null(v.distance_m)},
                    {"point", point(v.where)},
                    {"against", v.against},
                    {"link", v.link.empty() ? nlohmann::ordered_json(nullptr)
                                            : nlohmann::ordered_json(v.link)}});
  j["violations"] = list;
  if (c.arm) j["commanded_motion"] = commanded_motion_json(*c.arm);
  return j;
}

std::string certificate_report_text(const motion::Certificate& certificate,
                                    const motion::SafetyOptions& options) {
  return certificate_json(certificate, options).dump(2) + "\n";
}

}  // namespace nde5d::pipeline
