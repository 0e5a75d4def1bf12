#pragma once
// The organizer: surface waypoints in, the order the probe visits them out.

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/order/cost.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {

enum class Weight {
  distance,  ///< metres between tool origins
  pose,      ///< metres + lambda * radians between tool orientations
  time,      ///< seconds, from OrderOptions::time_cost (a robot model provides it)
};

struct OrderOptions {
  Method method = Method::automatic;
  Weight weight = Weight::distance;
  double lambda_m_per_rad = 0.05;
  /// With Weight::time: travel time between waypoints i and j of the input path.
  Cost::Function time_cost;
  bool closed = false;     ///< return to the first waypoint at the end
  bool keep_start = true;  ///< the first waypoint stays first (open paths)
  bool keep_end = false;   ///< the last waypoint stays last (open paths)
  /// Runs that stay intact and are ordered as units (each entered at either end).
  enum class Keep { nothing, segments, rows } keep = Keep::nothing;
  SolveOptions solve;
};

struct Candidate {
  Method method;
  double cost = 0.0;
  double seconds = 0.0;
};

struct OrderReport {
  Method chosen = Method::automatic;
  double cost = 0.0;                  ///< of the chosen order, in the weight's unit
  std::vector<Candidate> candidates;  ///< every order tried, for report.json
};

/// Orders `path` by `options`. Open paths (the default) start at the first
/// waypoint when `keep_start` and end at the last when `keep_end`; closed
/// tours return to the start. `automatic` tries zig-zag (when the waypoints
/// are grid-born: all surface) and the tour methods, and keeps the cheapest,
/// so it is never worse than zig-zag. With `keep` set, whole segments or
/// rows are ordered and oriented (order_segments) and `method` is unused.
/// Throws OptionError for an impossible request (time weight without a
/// cost, exact above its limit, zig-zag of waypoints that are not surface).
Toolpath organize(Toolpath path, const OrderOptions& options, OrderReport* report = nullptr);

}  // namespace nde5d::order

template <>
struct nde5d::EnumNames<nde5d::order::Weight> {
  static constexpr std::array<std::pair<nde5d::order::Weight, std::string_view>, 3> names{
      {{nde5d::order::Weight::distance, "distance"},
       {nde5d::order::Weight::pose, "pose"},
       {nde5d::order::Weight::time, "time"}}};
};
template <>
struct nde5d::EnumNames<nde5d::order::OrderOptions::Keep> {
  static constexpr std::array<std::pair<nde5d::order::OrderOptions::Keep, std::string_view>, 3>
      names{{{nde5d::order::OrderOptions::Keep::nothing, "nothing"},
             {nde5d::order::OrderOptions::Keep::segments, "segments"},
             {nde5d::order::OrderOptions::Keep::rows, "rows"}}};
};
