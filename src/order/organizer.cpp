#include "nde5d/order/organizer.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>

#include "nde5d/core/error.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/order/segment_order.hpp"

namespace nde5d::order {

namespace {

using Clock = std::chrono::steady_clock;

Cost make_cost(const Toolpath& path, const OrderOptions& o) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(path.waypoints.size());
  for (const Waypoint& w : path.waypoints) points.push_back(w.position());
  switch (o.weight) {
    case Weight::distance:
      return Cost::euclidean(std::move(points));
    case Weight::pose: {
      std::vector<Pose> poses;
      for (const Waypoint& w : path.waypoints) poses.push_back(w.T_world_tool);
      return Cost::pose(poses, o.lambda_m_per_rad);
    }
    case Weight::time:
      if (!o.time_cost) throw OptionError("order.weight", "time needs a robot's travel-time model");
      return Cost::custom(std::move(points), o.time_cost);
  }
  return Cost::euclidean({});
}

// Cost of visiting `order` as the options define it (open or closed).
double cost_of(const Cost& cost, const std::vector<int>& order, bool closed) {
  return closed ? tour_length(cost, order) : path_length(cost, order);
}

// An open path as a closed tour: a dummy stop n joined at no cost to the
// fixed ends and at a constant `barrier` to every other stop (at no cost to
// all when neither end is fixed). Every tour with the fixed ends beside the
// dummy pays the same barriers, one that does not pays one more, so the best
// tour is the best path. Tours are cut open at the dummy.
Cost open_path_cost(const Cost& base, std::optional<int> start, std::optional<int> end,
                    double barrier) {
  const int n = base.size();
  std::vector<Eigen::Vector3d> points = base.points();
  points.push_back(start ? base.points()[static_cast<size_t>(*start)] : Eigen::Vector3d::Zero());
  return Cost::custom(std::move(points), [base, n, start, end, barrier](int i, int j) {
    if (i == j) return 0.0;
    if (i != n && j != n) return base(i, j);
    const int other = i == n ? j : i;
    if (!start && !end) return 0.0;
    if ((start && other == *start) || (end && other == *end)) return 0.0;
    return barrier;
  });
}

// The order of the input's indices for a tour method.
std::vector<int> tour_order(const Cost& cost, Method method, const OrderOptions& o) {
  const int n = cost.size();
  if (n <= 2) {
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    return order;
  }
  SolveOptions solve = o.solve;
  if (o.closed) {
    solve.start = 0;
    std::vector<int> tour = solve_tour(cost, method, solve).tour;
    std::rotate(tour.begin(), std::find(tour.begin(), tour.end(), 0), tour.end());
    return tour;
  }
  const std::optional<int> start = o.keep_start ? std::optional(0) : std::nullopt;
  const std::optional<int> end = o.keep_end ? std::optional(n - 1) : std::nullopt;
  // The barrier must exceed any path's cost: ten greedy paths will do.
  const double barrier = 10.0 * path_length(cost, greedy_tour(cost, 0)) + 1.0;
  const Cost augmented = open_path_cost(cost, start, end, barrier);
  solve.start = n;  // greedy from the dummy: its nearest stop is the fixed start
  if (method == Method::exact && n + 1 > o.solve.exact_max_n)
    throw OptionError("order.method", "exact: " + std::to_string(n) +
                                          " waypoints exceed the limit of " +
                                          std::to_string(o.solve.exact_max_n - 1) +
                                          " for an open path; use local_search");
  std::vector<int> tour = solve_tour(augmented, method, solve).tour;
  // Cut at the dummy; run from the fixed start (or toward the fixed end).
  std::rotate(tour.begin(), std::find(tour.begin(), tour.end(), n), tour.end());
  tour.erase(tour.begin());
  if ((start && tour.front() != *start) || (!start && end && tour.front() == *end))
    std::reverse(tour.begin(), tour.end());
  return tour;
}

std::vector<std::vector<int>> runs(const Toolpath& path, OrderOptions::Keep keep) {
  std::vector<std::vector<int>> out;
  for (int i = 0; i < static_cast<int>(path.waypoints.size()); ++i) {
    const Waypoint& w = path.waypoints[static_cast<size_t>(i)];
    const bool same = !out.empty() && [&] {
      const Waypoint& p = path.waypoints[static_cast<size_t>(out.back().back())];
      return p.segment == w.segment && (keep == OrderOptions::Keep::segments || p.row == w.row);
    }();
    if (same)
      out.back().push_back(i);
    else
      out.push_back({i});
  }
  return out;
}

}  // namespace

Toolpath organize(Toolpath path, const OrderOptions& o, OrderReport* report) {
  OrderReport local;
  OrderReport& r = report ? *report : local;
  r = {};
  const int n = static_cast<int>(path.waypoints.size());
  const Cost cost = make_cost(path, o);
  const bool is_grid =
      std::all_of(path.waypoints.begin(), path.waypoints.end(),
                  [](const Waypoint& w) { return w.kind == WaypointKind::surface; });

  std::vector<int> best;
  const auto consider = [&](Method method, std::vector<int> order, Clock::time_point since) {
    const double c = cost_of(cost, order, o.closed);
    r.candidates.push_back(
        {method, c, std::chrono::duration<double>(Clock::now() - since).count()});
    if (best.empty() || c < r.cost - 1e-12) {
      best = std::move(order);
      r.cost = c;
      r.chosen = method;
    }
  };

  if (o.keep != OrderOptions::Keep::nothing) {
    const auto t = Clock::now();
    const auto segments = runs(path, o.keep);
    consider(Method::automatic, flatten(segments, order_segments(cost, segments)), t);
  } else {
    const bool wants_raster = o.method == Method::zigzag || o.method == Method::line_by_line;
    if (wants_raster && !is_grid)
      throw OptionError("order.method", std::string(to_string(o.method)) +
                                            " orders surface rows; the path has other waypoints");
    // Raster orders as permutations of the input's indices.
    const auto raster = [&](RowOrder kind) {
      Toolpath indexed = path;
      for (int i = 0; i < n; ++i) indexed.waypoints[static_cast<size_t>(i)].face = i;
      const Toolpath ordered = order_rows(std::move(indexed), kind);
      std::vector<int> order;
      for (const Waypoint& w : ordered.waypoints) order.push_back(w.face);
      return order;
    };
    if (o.method == Method::zigzag || (o.method == Method::automatic && is_grid && n > 0)) {
      const auto t = Clock::now();
      consider(Method::zigzag, raster(RowOrder::zigzag), t);
    }
    if (o.method == Method::line_by_line) {
      const auto t = Clock::now();
      consider(Method::line_by_line, raster(RowOrder::line_by_line), t);
    }
    if (!wants_raster) {
      const auto t = Clock::now();
      Method m = o.method;
      if (m == Method::automatic)
        m = n + (o.closed ? 0 : 1) <= o.solve.auto_exact_n ? Method::exact : Method::local_search;
      consider(m, tour_order(cost, m, o), t);
    }
  }

  Toolpath out;
  out.waypoints.reserve(path.waypoints.size());
  for (int i : best) out.waypoints.push_back(std::move(path.waypoints[static_cast<size_t>(i)]));
  return out;
}

}  // namespace nde5d::order
