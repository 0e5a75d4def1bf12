#pragma once
// What `nde5d check`, `nde5d plan` and `nde5d run` write about a path's certificate.

#include <string>

#include "nde5d/motion/check.hpp"
#include "nde5d/motion/safety.hpp"

namespace nde5d::pipeline {

/// certificate.json (lengths in metres, +inf written as null):
/// {"format": "nde5d.certificate", "version": 1, "units": {"length": "m"},
///  "ok", "waypoints", "segments_checked", "poses_sampled", "distance_queries",
///  "on_surface", "in_air", "sampling_bound", "options": {"probe": {"radius", "length",
///  "tcp_offset"}, "clearance", "sample_fraction", "standoff", "standoff_tolerance",
///  "report_distance", "workspace": {"box": [min, max]} | {"sphere": {"centre", "radius"}} |
///  null}, "min_clearance": {"distance", "waypoint", "move", "point", "against"},
///  "violations_by_kind": {kind: count, ...}, "violations": [{"waypoint", "segment", "row",
///  "kind", "move", "distance", "point", "against"}, ...]}
/// Throws a std::exception that is not an nde5d::Error when an obstacle's name
/// is not valid UTF-8.
std::string certificate_report_text(const motion::Certificate& certificate,
                                    const motion::SafetyOptions& options);

}  // namespace nde5d::pipeline
