#include "nde5d/order/organizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "nde5d/core/error.hpp"
#include "nde5d/order/raster_order.hpp"

namespace nde5d::order {
namespace {

// A wavy grid of surface waypoints, rows x cols, some rays missed.
Toolpath grid(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.002, 0.002);
  Toolpath p;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if ((r * 5 + c * 3) % 13 == 0) continue;
      Waypoint w;
      w.row = r;
      w.col = c;
      w.T_world_tool.translation() =
          Eigen::Vector3d(0.02 * r + jitter(rng), 0.01 * c, 0.05 * std::sin(0.3 * c + 0.2 * r));
      p.waypoints.push_back(w);
    }
  return p;
}

Toolpath scattered(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Toolpath p;
  for (int i = 0; i < n; ++i) {
    Waypoint w;
    w.col = i;
    w.T_world_tool.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    w.T_world_tool.linear() =
        Eigen::AngleAxisd(u(rng) * 3, Eigen::Vector3d(u(rng), u(rng), 1).normalized()).matrix();
    p.waypoints.push_back(w);
  }
  return p;
}

std::vector<std::tuple<int, int, int>> keys(const Toolpath& p) {
  std::vector<std::tuple<int, int, int>> k;
  for (const Waypoint& w : p.waypoints) k.emplace_back(w.segment, w.row, w.col);
  std::sort(k.begin(), k.end());
  return k;
}

double length(const Toolpath& p) { return path_length(p).total_m(); }

TEST(Organizer, EveryMethodReturnsAPermutation) {
  const Toolpath in = grid(9, 14, 1);
  for (Method m : {Method::zigzag, Method::line_by_line, Method::greedy, Method::local_search,
                   Method::automatic}) {
    OrderOptions o;
    o.method = m;
    o.solve.local_search.time_limit_s = 0.2;
    OrderReport report;
    const Toolpath out = organize(in, o, &report);
    EXPECT_EQ(keys(out), keys(in)) << to_string(m);
    EXPECT_NEAR(report.cost, length(out), 1e-9) << to_string(m);
    EXPECT_EQ(out.waypoints.front().row, 0) << "keep_start holds for " << to_string(m);
    EXPECT_EQ(out.waypoints.front().col, in.waypoints.front().col);
  }
}

TEST(Organizer, AutoIsNeverLongerThanZigzagAndSaysWhy) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Toolpath in = grid(6 + static_cast<int>(seed), 10, seed);
    OrderOptions o;
    o.solve.local_search.time_limit_s = 0.2;
    OrderReport report;
    const Toolpath out = organize(in, o, &report);
    const double zigzag = length(order_rows(in, RowOrder::zigzag));
    EXPECT_LE(length(out), zigzag + 1e-12);
    ASSERT_GE(report.candidates.size(), 2u);
    EXPECT_EQ(report.candidates[0].method, Method::zigzag);
    EXPECT_NEAR(report.candidates[0].cost, zigzag, 1e-12);
  }
}

TEST(Organizer, ExactOpenPathEqualsBruteForce) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Toolpath in = scattered(8, seed);
    OrderOptions o;
    o.method = Method::exact;
    const double exact = length(organize(in, o));
    std::vector<int> rest = {1, 2, 3, 4, 5, 6, 7};
    double brute = 1e300;
    do {
      double l =
          (in.waypoints[0].position() - in.waypoints[static_cast<size_t>(rest[0])].position())
              .norm();
      for (size_t i = 1; i < rest.size(); ++i)
        l += (in.waypoints[static_cast<size_t>(rest[i - 1])].position() -
              in.waypoints[static_cast<size_t>(rest[i])].position())
                 .norm();
      brute = std::min(brute, l);
    } while (std::next_permutation(rest.begin(), rest.end()));
    EXPECT_NEAR(exact, brute, 1e-12) << seed;
  }
}

TEST(Organizer, FixedEndsAndClosedTours) {
  const Toolpath in = scattered(60, 3);
  OrderOptions o;
  o.method = Method::local_search;
  o.solve.local_search.time_limit_s = 0.1;
  o.keep_end = true;
  Toolpath out = organize(in, o);
  EXPECT_EQ(out.waypoints.front().col, 0);
  EXPECT_EQ(out.waypoints.back().col, 59);
  o.keep_end = false;
  o.keep_start = false;
  OrderReport free_report;
  out = organize(in, o, &free_report);
  EXPECT_EQ(keys(out), keys(in));
  o.closed = true;
  OrderReport closed_report;
  out = organize(in, o, &closed_report);
  EXPECT_EQ(out.waypoints.front().col, 0);
  EXPECT_NEAR(
      closed_report.cost,
      length(out) + (out.waypoints.back().position() - out.waypoints.front().position()).norm(),
      1e-9);
  EXPECT_LE(free_report.cost, closed_report.cost);
}

TEST(Organizer, PoseAndTimeWeights) {
  const Toolpath in = scattered(40, 5);
  OrderOptions o;
  o.method = Method::local_search;
  o.solve.local_search.time_limit_s = 0.1;
  o.weight = Weight::time;
  EXPECT_THROW(organize(in, o), OptionError);
  // A robot whose joints make x three times slower than y and z.
  o.time_cost = [&](int i, int j) {
    const Eigen::Vector3d d = in.waypoints[static_cast<size_t>(i)].position() -
                              in.waypoints[static_cast<size_t>(j)].position();
    return std::abs(3 * d.x()) + std::abs(d.y()) + std::abs(d.z());
  };
  OrderReport time_report;
  const Toolpath by_time = organize(in, o, &time_report);
  EXPECT_EQ(keys(by_time), keys(in));
  o.weight = Weight::distance;
  const Toolpath by_distance = organize(in, o);
  double t_time = 0, t_dist = 0;
  for (size_t i = 1; i < in.waypoints.size(); ++i) {
    const auto idx = [&](const Toolpath& p, size_t k) { return p.waypoints[k].col; };
    t_time += o.time_cost(idx(by_time, i - 1), idx(by_time, i));
    t_dist += o.time_cost(idx(by_distance, i - 1), idx(by_distance, i));
  }
  EXPECT_NEAR(t_time, time_report.cost, 1e-9);
  EXPECT_LT(t_time, t_dist);  // optimising the time weight pays off in time
  o.weight = Weight::pose;
  o.lambda_m_per_rad = 0.5;
  EXPECT_EQ(keys(organize(in, o)), keys(in));
}

TEST(Organizer, KeepingRowsTurnsLineByLineIntoZigzag) {
  const Toolpath in = order_rows(grid(8, 12, 2), RowOrder::line_by_line);
  OrderOptions o;
  o.keep = OrderOptions::Keep::rows;
  OrderReport report;
  const Toolpath out = organize(in, o, &report);
  EXPECT_EQ(keys(out), keys(in));
  // Rows stay whole (one run each) and in their own order or reversed.
  int runs = 1;
  std::vector<int> direction;  // per run: +1 ascending cols, -1 descending
  for (size_t i = 1; i < out.waypoints.size(); ++i) {
    const Waypoint& a = out.waypoints[i - 1];
    const Waypoint& b = out.waypoints[i];
    if (a.row != b.row) {
      ++runs;
      continue;
    }
    const int d = b.col > a.col ? 1 : -1;
    if (direction.size() < static_cast<size_t>(runs))
      direction.resize(static_cast<size_t>(runs), d);
    EXPECT_EQ(direction[static_cast<size_t>(runs - 1)], d)
        << "row " << b.row << " is not monotonic";
  }
  EXPECT_EQ(runs, 8);
  EXPECT_LE(length(out), length(order_rows(in, RowOrder::zigzag)) + 1e-9);
  EXPECT_LT(length(out), length(in));
}

TEST(Organizer, RefusesImpossibleRequests) {
  OrderOptions o;
  o.method = Method::exact;
  EXPECT_THROW(organize(scattered(30, 1), o), InputError);
  Toolpath mixed = grid(3, 3, 1);
  mixed.waypoints[2].kind = WaypointKind::transit;
  o.method = Method::zigzag;
  EXPECT_THROW(organize(mixed, o), OptionError);
  o.method = Method::automatic;
  EXPECT_EQ(organize(mixed, o).waypoints.size(), mixed.waypoints.size());
  EXPECT_TRUE(organize(Toolpath{}, o).waypoints.empty());
}

}  // namespace
}  // namespace nde5d::order
