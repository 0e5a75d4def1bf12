#include "nde5d/order/segment_order.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::order {
namespace {

constexpr int max_exact_segments = 12;
constexpr double inf = std::numeric_limits<double>::infinity();

// A segment as the ordering sees it: its two ends. A 1-stop segment has a
// single end and is never marked reversed (a closed loop, first == last, may
// still run either way).
struct Ends {
  int first = 0;
  int last = 0;
  bool is_single = false;
  [[nodiscard]] int entry(bool reversed) const { return reversed ? last : first; }
  [[nodiscard]] int exit(bool reversed) const { return reversed ? first : last; }
};

void check_stop(int stop, int n, const std::string& what) {
  if (stop < 0 || stop >= n)
    throw InputError("order_segments: " + what + " " + std::to_string(stop) +
                     " is outside the cost's " + std::to_string(n) + " stops");
}

std::vector<Ends> validated_ends(const Cost& cost, const std::vector<std::vector<int>>& segments,
                                 std::optional<int> start) {
  const int n = cost.size();
  if (start) check_stop(*start, n, "start stop");
  std::vector<Ends> ends;
  ends.reserve(segments.size());
  for (size_t s = 0; s < segments.size(); ++s) {
    const std::vector<int>& seg = segments[s];
    if (seg.empty()) throw InputError("order_segments: segment " + std::to_string(s) + " is empty");
    for (int stop : seg) check_stop(stop, n, "segment " + std::to_string(s) + " holds stop");
    ends.push_back(Ends{seg.front(), seg.back(), seg.size() == 1});
  }
  return ends;
}

double transit_of(const Cost& cost, const std::vector<Ends>& ends, const SegmentOrder& r,
                  std::optional<int> start) {
  double sum = 0.0;
  std::optional<int> at = start;
  for (size_t p = 0; p < r.order.size(); ++p) {
    const Ends& e = ends[static_cast<size_t>(r.order[p])];
    if (at) sum += cost(*at, e.entry(r.reversed[p]));
    at = e.exit(r.reversed[p]);
  }
  return sum;
}

// dp[mask * 2k + s * 2 + d]: least transit that visits the segments in
// `mask` and ends having run segment s in direction d (1 = reversed, so it
// left by its first stop). The end stops' cost matrix is built once.
SegmentOrder exact_order(const Cost& cost, const std::vector<Ends>& ends,
                         std::optional<int> start) {
  const int k = static_cast<int>(ends.size());
  const auto ku = static_cast<size_t>(k);
  // A state (s, d) names the end a segment is left by; its entry is the
  // other end. move[(s*2+d) * 2k + (t*2+e)] = exit of (s,d) to entry of (t,e).
  auto entry = [&](int s, int d) { return ends[static_cast<size_t>(s)].entry(d != 0); };
  auto exit = [&](int s, int d) { return ends[static_cast<size_t>(s)].exit(d != 0); };
  // A 1-stop segment has one direction only.
  auto allowed = [&](int s, int d) { return d == 0 || !ends[static_cast<size_t>(s)].is_single; };
  const size_t states = 2 * ku;
  std::vector<double> move(states * states), first(states, 0.0);
  for (int s = 0; s < k; ++s)
    for (int d = 0; d < 2; ++d) {
      const size_t a = static_cast<size_t>(s) * 2 + static_cast<size_t>(d);
      if (start) first[a] = cost(*start, entry(s, d));
      for (int t = 0; t < k; ++t)
        for (int e = 0; e < 2; ++e)
          move[a * states + static_cast<size_t>(t) * 2 + static_cast<size_t>(e)] =
              cost(exit(s, d), entry(t, e));
    }

  const size_t masks = size_t{1} << k;
  std::vector<double> dp(masks * states, inf);
  std::vector<int> parent(masks * states, -1);
  for (int s = 0; s < k; ++s)
    for (int d = 0; d < 2; ++d)
      if (allowed(s, d))
        dp[(size_t{1} << s) * states + static_cast<size_t>(s) * 2 + static_cast<size_t>(d)] =
            first[static_cast<size_t>(s) * 2 + static_cast<size_t>(d)];

  for (size_t mask = 1; mask < masks; ++mask)
    for (size_t a = 0; a < states; ++a) {
      const double here = dp[mask * states + a];
      if (here == inf) continue;
      for (int t = 0; t < k; ++t) {
        if (mask >> t & 1u) continue;
        const size_t next = mask | size_t{1} << t;
        for (int e = 0; e < 2; ++e) {
          if (!allowed(t, e)) continue;
          const size_t b = static_cast<size_t>(t) * 2 + static_cast<size_t>(e);
          const double v = here + move[a * states + b];
          if (v < dp[next * states + b]) {
            dp[next * states + b] = v;
            parent[next * states + b] = static_cast<int>(a);
          }
        }
      }
    }

  const size_t full = masks - 1;
  size_t best = 0;
  for (size_t a = 1; a < states; ++a)
    if (dp[full * states + a] < dp[full * states + best]) best = a;
  // No finite end state only if the costs are infinite or NaN: keep the input order.
  SegmentOrder r;
  r.order.resize(ku);
  r.reversed.resize(ku);
  if (!(dp[full * states + best] < inf)) {
    for (int s = 0; s < k; ++s) r.order[static_cast<size_t>(s)] = s;
    return r;
  }
  size_t mask = full;
  auto a = static_cast<int>(best);
  for (int pos = k - 1; pos >= 0; --pos) {
    r.order[static_cast<size_t>(pos)] = a / 2;
    r.reversed[static_cast<size_t>(pos)] = a % 2 != 0;
    const int p = parent[mask * states + static_cast<size_t>(a)];
    mask ^= size_t{1} << (a / 2);
    a = p;
  }
  NDE5D_ASSERT(mask == 0 && a == -1);
  return r;
}

// Greedy by nearest free end: from where the tool is, enter the unvisited
// segment whose nearer end is closest, at that end. Without a start the
// first segment in the input is entered forward.
SegmentOrder greedy_order(const Cost& cost, const std::vector<Ends>& ends,
                          std::optional<int> start) {
  const size_t k = ends.size();
  SegmentOrder r;
  std::vector<unsigned char> used(k, 0);
  std::optional<int> at = start;
  for (size_t step = 0; step < k; ++step) {
    size_t best = k;
    bool best_reversed = false;
    if (!at) {
      best = 0;
    } else {
      double best_cost = inf;
      for (size_t s = 0; s < k; ++s) {
        if (used[s]) continue;
        for (bool rev : {false, true}) {
          if (rev && ends[s].is_single) continue;
          const double c = cost(*at, ends[s].entry(rev));
          if (best == k || c < best_cost) {
            best = s;
            best_reversed = rev;
            best_cost = c;
          }
        }
      }
    }
    used[best] = 1;
    r.order.push_back(static_cast<int>(best));
    r.reversed.push_back(best_reversed);
    at = ends[best].exit(best_reversed);
  }
  return r;
}

// 2-opt over the sequence: reversing positions i..j runs each of those
// segments the other way, so only the two boundary moves change (the cost is
// symmetric). i == j is a single segment's direction flip. First
// improvement, repeated until a full pass finds none.
void improve_order(const Cost& cost, const std::vector<Ends>& ends, SegmentOrder& r,
                   std::optional<int> start) {
  const int k = static_cast<int>(r.order.size());
  auto entry = [&](int p) {
    return ends[static_cast<size_t>(r.order[static_cast<size_t>(p)])].entry(
        r.reversed[static_cast<size_t>(p)]);
  };
  auto exit = [&](int p) {
    return ends[static_cast<size_t>(r.order[static_cast<size_t>(p)])].exit(
        r.reversed[static_cast<size_t>(p)]);
  };
  // The pass cap bounds the O(k^2) passes for a cost that is not exactly
  // symmetric, where computed gains need not add up; 2-opt on a symmetric
  // cost settles in far fewer passes.
  const double eps = 1e-12;
  for (int pass = 0, cap = 100 + 10 * k; pass < cap; ++pass) {
    bool improved = false;
    for (int i = 0; i < k; ++i) {
      const bool has_prev = i > 0 || start.has_value();
      const int prev_stop = i > 0 ? exit(i - 1) : (start ? *start : -1);
      for (int j = i; j < k; ++j) {
        const bool has_next = j + 1 < k;
        double before = 0.0, after = 0.0;
        if (has_prev) {
          before += cost(prev_stop, entry(i));
          after += cost(prev_stop, exit(j));
        }
        if (has_next) {
          before += cost(exit(j), entry(j + 1));
          after += cost(entry(i), entry(j + 1));
        }
        if (after < before - eps * (1.0 + before)) {
          std::reverse(r.order.begin() + i, r.order.begin() + j + 1);
          std::reverse(r.reversed.begin() + i, r.reversed.begin() + j + 1);
          for (int p = i; p <= j; ++p) {
            const auto pu = static_cast<size_t>(p);
            r.reversed[pu] = !ends[static_cast<size_t>(r.order[pu])].is_single && !r.reversed[pu];
          }
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
}

}  // namespace

SegmentOrder order_segments(const Cost& cost, const std::vector<std::vector<int>>& segments,
                            std::optional<int> start) {
  const std::vector<Ends> ends = validated_ends(cost, segments, start);
  const int k = static_cast<int>(segments.size());
  SegmentOrder r;
  if (k == 0) return r;
  if (k <= max_exact_segments) {
    r = exact_order(cost, ends, start);
  } else {
    r = greedy_order(cost, ends, start);
    improve_order(cost, ends, r, start);
    r.transit = transit_of(cost, ends, r, start);
    // From greedy, 2-opt can settle in a local optimum worse than an input
    // order that was already good (rows written in scan order); improve
    // that too and keep the better, so the result is never worse than the
    // input order.
    SegmentOrder given;
    given.order.resize(segments.size());
    given.reversed.assign(segments.size(), false);
    for (int s = 0; s < k; ++s) given.order[static_cast<size_t>(s)] = s;
    improve_order(cost, ends, given, start);
    given.transit = transit_of(cost, ends, given, start);
    if (given.transit < r.transit) r = std::move(given);
  }
  r.transit = transit_of(cost, ends, r, start);
  return r;
}

std::vector<int> flatten(const std::vector<std::vector<int>>& segments,
                         const SegmentOrder& result) {
  if (result.reversed.size() != result.order.size())
    throw InputError("flatten: " + std::to_string(result.order.size()) + " segments ordered but " +
                     std::to_string(result.reversed.size()) + " directions given");
  std::vector<int> stops;
  for (size_t p = 0; p < result.order.size(); ++p) {
    const int s = result.order[p];
    if (s < 0 || static_cast<size_t>(s) >= segments.size())
      throw InputError("flatten: segment index " + std::to_string(s) + " outside the " +
                       std::to_string(segments.size()) + " segments");
    const std::vector<int>& seg = segments[static_cast<size_t>(s)];
    if (result.reversed[p])
      stops.insert(stops.end(), seg.rbegin(), seg.rend());
    else
      stops.insert(stops.end(), seg.begin(), seg.end());
  }
  return stops;
}

}  // namespace nde5d::order
