#include "nde5d/order/segment_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::order {
namespace {

using Segments = std::vector<std::vector<int>>;

// Random stops cut into `k` segments of 1..max_len stops each (some of
// length 1), stop indices shuffled so segments are not index runs.
struct Fixture {
  std::vector<Eigen::Vector3d> points;
  Segments segments;
};

Fixture random_segments(int k, int max_len, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::uniform_int_distribution<int> len(1, max_len);
  Fixture f;
  std::vector<int> lengths;
  int n = 0;
  for (int s = 0; s < k; ++s) n += lengths.emplace_back(len(rng));
  for (int i = 0; i < n + 1; ++i) f.points.emplace_back(u(rng), u(rng), u(rng));  // +1: a home
  std::vector<int> ids(static_cast<size_t>(n));
  std::iota(ids.begin(), ids.end(), 0);
  std::shuffle(ids.begin(), ids.end(), rng);
  size_t next = 0;
  for (int l : lengths) {
    std::vector<int>& seg = f.segments.emplace_back();
    for (int i = 0; i < l; ++i) seg.push_back(ids[next++]);
  }
  return f;
}

// `rows` parallel rows along x, 1 m apart, each written left to right.
Fixture parallel_rows(int rows, int cols) {
  Fixture f;
  for (int r = 0; r < rows; ++r) {
    std::vector<int>& seg = f.segments.emplace_back();
    for (int c = 0; c < cols; ++c) {
      seg.push_back(static_cast<int>(f.points.size()));
      f.points.emplace_back(c, r, 0.0);
    }
  }
  return f;
}

// Transit recomputed from the segments' ends, independent of the library.
double transit_of(const Cost& cost, const Segments& segments, const std::vector<int>& order,
                  const std::vector<bool>& reversed, std::optional<int> start) {
  double sum = 0.0;
  std::optional<int> at = start;
  for (size_t p = 0; p < order.size(); ++p) {
    const std::vector<int>& seg = segments[static_cast<size_t>(order[p])];
    const int entry = reversed[p] ? seg.back() : seg.front();
    if (at) sum += cost(*at, entry);
    at = reversed[p] ? seg.front() : seg.back();
  }
  return sum;
}

double brute_force_transit(const Cost& cost, const Segments& segments, std::optional<int> start) {
  const int k = static_cast<int>(segments.size());
  std::vector<int> order(static_cast<size_t>(k));
  std::iota(order.begin(), order.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    for (unsigned dirs = 0; dirs < (1u << k); ++dirs) {
      std::vector<bool> reversed(static_cast<size_t>(k));
      for (int p = 0; p < k; ++p) reversed[static_cast<size_t>(p)] = (dirs >> p) & 1u;
      best = std::min(best, transit_of(cost, segments, order, reversed, start));
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return best;
}

// A valid result visits every segment once, never reverses a 1-stop one,
// reports its own transit, and `flatten` holds each segment contiguously in
// its own inner order, forward or reversed as the result says.
void expect_valid(const Cost& cost, const Segments& segments, const SegmentOrder& r,
                  std::optional<int> start) {
  const int k = static_cast<int>(segments.size());
  ASSERT_TRUE(is_permutation_of(r.order, k));
  ASSERT_EQ(r.reversed.size(), r.order.size());
  for (size_t p = 0; p < r.order.size(); ++p)
    if (segments[static_cast<size_t>(r.order[p])].size() == 1) {
      EXPECT_FALSE(r.reversed[p]) << p;
    }
  EXPECT_NEAR(r.transit, transit_of(cost, segments, r.order, r.reversed, start), 1e-9);

  const std::vector<int> stops = flatten(segments, r);
  size_t at = 0;
  for (size_t p = 0; p < r.order.size(); ++p) {
    std::vector<int> seg = segments[static_cast<size_t>(r.order[p])];
    if (r.reversed[p]) std::reverse(seg.begin(), seg.end());
    ASSERT_LE(at + seg.size(), stops.size());
    EXPECT_TRUE(std::equal(seg.begin(), seg.end(), stops.begin() + static_cast<long>(at)))
        << "segment " << r.order[p] << " at position " << p;
    at += seg.size();
  }
  EXPECT_EQ(at, stops.size());
}

TEST(SegmentOrder, KeepsInnerOrderExactAndHeuristic) {
  for (int k : {1, 5, 12, 13, 40}) {
    const Fixture f = random_segments(k, 6, 100u + static_cast<unsigned>(k));
    const Cost cost = Cost::euclidean(f.points);
    expect_valid(cost, f.segments, order_segments(cost, f.segments), std::nullopt);
    const int home = cost.size() - 1;
    expect_valid(cost, f.segments, order_segments(cost, f.segments, home), home);
  }
}

TEST(SegmentOrder, ExactMatchesBruteForceOverOrdersAndDirections) {
  for (int k = 1; k <= 6; ++k)
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const Fixture f = random_segments(k, 4, seed * 31 + static_cast<unsigned>(k));
      const Cost cost = Cost::euclidean(f.points);
      for (std::optional<int> start : {std::optional<int>{}, std::optional<int>{cost.size() - 1}}) {
        const SegmentOrder r = order_segments(cost, f.segments, start);
        expect_valid(cost, f.segments, r, start);
        EXPECT_NEAR(r.transit, brute_force_transit(cost, f.segments, start), 1e-9)
            << "k=" << k << " seed=" << seed << " start=" << start.has_value();
      }
    }
}

TEST(SegmentOrder, OneStopSegmentsAreAnOpenPath) {
  // Every segment a single stop: transit is the open path's length, and a
  // single stop is never counted as entered and left at different ends.
  const Fixture f = random_segments(7, 1, 5);
  const Cost cost = Cost::euclidean(f.points);
  const SegmentOrder r = order_segments(cost, f.segments);
  expect_valid(cost, f.segments, r, std::nullopt);
  EXPECT_NEAR(r.transit, path_length(cost, flatten(f.segments, r)), 1e-12);
  EXPECT_NEAR(r.transit, brute_force_transit(cost, f.segments, std::nullopt), 1e-9);
}

TEST(SegmentOrder, RecoversZigzagFromLineByLineRows) {
  // Rows written left to right: the best transit enters every other row
  // reversed, one row spacing (1 m) per move. From a home just left of row
  // 0 the zig-zag starting at row 0 is the unique optimum; the heuristic
  // (20 rows) must find it too.
  for (int rows : {8, 20}) {
    Fixture f = parallel_rows(rows, 10);
    f.points.emplace_back(-1.0, 0.0, 0.0);
    const Cost cost = Cost::euclidean(f.points);
    const int home = cost.size() - 1;
    const SegmentOrder r = order_segments(cost, f.segments, home);
    expect_valid(cost, f.segments, r, home);
    EXPECT_NEAR(r.transit, 1.0 + (rows - 1) * 1.0, 1e-9) << rows;
    for (int p = 0; p < rows; ++p) {
      EXPECT_EQ(r.order[static_cast<size_t>(p)], p) << rows;
      EXPECT_EQ(r.reversed[static_cast<size_t>(p)], p % 2 == 1) << rows;
    }
    std::vector<int> line_by_line(static_cast<size_t>(rows));
    std::iota(line_by_line.begin(), line_by_line.end(), 0);
    EXPECT_LT(r.transit, transit_of(cost, f.segments, line_by_line,
                                    std::vector<bool>(static_cast<size_t>(rows), false), home));
  }
}

TEST(SegmentOrder, HeuristicIsNoWorseThanTheInputOrder) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Fixture f = random_segments(30 + 10 * static_cast<int>(seed), 5, seed);
    const Cost cost = Cost::euclidean(f.points);
    const int k = static_cast<int>(f.segments.size());
    std::vector<int> given(static_cast<size_t>(k));
    std::iota(given.begin(), given.end(), 0);
    const std::vector<bool> forward(static_cast<size_t>(k), false);
    for (std::optional<int> start : {std::optional<int>{}, std::optional<int>{cost.size() - 1}}) {
      const SegmentOrder r = order_segments(cost, f.segments, start);
      expect_valid(cost, f.segments, r, start);
      EXPECT_LE(r.transit, transit_of(cost, f.segments, given, forward, start) + 1e-9) << seed;
    }
  }
  // An input already in zig-zag order (rows pre-reversed) stays optimal.
  Fixture f = parallel_rows(16, 6);
  for (size_t r = 1; r < f.segments.size(); r += 2)
    std::reverse(f.segments[r].begin(), f.segments[r].end());
  const Cost cost = Cost::euclidean(f.points);
  const SegmentOrder r = order_segments(cost, f.segments);
  expect_valid(cost, f.segments, r, std::nullopt);
  EXPECT_NEAR(r.transit, 15.0, 1e-9);
}

TEST(SegmentOrder, HeuristicIsDeterministic) {
  const Fixture f = random_segments(50, 4, 77);
  const Cost cost = Cost::euclidean(f.points);
  const SegmentOrder a = order_segments(cost, f.segments, cost.size() - 1);
  const SegmentOrder b = order_segments(cost, f.segments, cost.size() - 1);
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.reversed, b.reversed);
  EXPECT_EQ(a.transit, b.transit);
}

TEST(SegmentOrder, StartStopIsHonoured) {
  // Three rows; the home sits just past the right end of row 2, so the
  // first move is to that end (0.5 m) and row 2 runs reversed.
  for (int rows : {3, 14}) {
    Fixture f = parallel_rows(rows, 5);
    f.points.emplace_back(4.5, rows - 1, 0.0);
    const Cost cost = Cost::euclidean(f.points);
    const int home = cost.size() - 1;
    const SegmentOrder r = order_segments(cost, f.segments, home);
    expect_valid(cost, f.segments, r, home);
    EXPECT_EQ(r.order.front(), rows - 1);
    EXPECT_TRUE(r.reversed.front());
    EXPECT_NEAR(r.transit, 0.5 + (rows - 1) * 1.0, 1e-9);
    // Without the home the transit is the same rows minus the first move.
    EXPECT_NEAR(order_segments(cost, f.segments).transit, (rows - 1) * 1.0, 1e-9);
  }
}

TEST(SegmentOrder, EmptyInputGivesEmptyOrder) {
  const Cost cost = Cost::euclidean({Eigen::Vector3d::Zero()});
  const SegmentOrder r = order_segments(cost, {}, 0);
  EXPECT_TRUE(r.order.empty());
  EXPECT_TRUE(r.reversed.empty());
  EXPECT_EQ(r.transit, 0.0);
  EXPECT_TRUE(flatten({}, r).empty());
}

TEST(SegmentOrder, BadSegmentsThrow) {
  const Fixture f = parallel_rows(3, 4);
  const Cost cost = Cost::euclidean(f.points);
  try {
    (void)order_segments(cost, {{0, 1}, {}, {2}});
    FAIL() << "an empty segment was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("segment 1 is empty"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)order_segments(cost, {{0, 1}, {2, 12}}), InputError);
  EXPECT_THROW((void)order_segments(cost, {{0, -1}}), InputError);
  EXPECT_THROW((void)order_segments(cost, {{0, 1}}, 12), InputError);
  // The same checks hold above the exact limit.
  Segments many(20, std::vector<int>{0});
  many[17].clear();
  EXPECT_THROW((void)order_segments(cost, many), InputError);
}

}  // namespace
}  // namespace nde5d::order
