#pragma once
// Closed tours over a Cost: construction (greedy), improvement (local
// search), exact solution (Held-Karp), and the dispatcher the CLI's
// `nde5d tsp` and the toolpath organizer share.

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/order/cost.hpp"

namespace nde5d::order {

enum class Method { zigzag, line_by_line, greedy, local_search, exact, automatic };
std::string_view to_string(Method method);
/// Accepts zigzag, line_by_line, greedy, local_search, exact, auto. Throws InputError.
Method method_from_string(std::string_view name);

/// Nearest-neighbour tour from `start`, nearest by position (k-d tree,
/// O(n log n)); exact for the Euclidean cost, a proxy for others.
std::vector<int> greedy_tour(const Cost& cost, int start);

struct LocalSearchOptions {
  double time_limit_s = 1.0;  ///< wall-clock budget, first descent included (<= 0: none)
  long max_kicks = -1;        ///< kick budget (< 0: unlimited); a fixed count is deterministic
  unsigned seed = 1;
  int neighbours = 10;  ///< candidate-list length
};

struct LocalSearchStats {
  double start_length = 0.0;
  double length = 0.0;
  long kicks = 0;
  long improving_moves = 0;
  double seconds = 0.0;
};

/// Improves a closed tour in place: 2-opt and Or-opt moves over k-nearest
/// candidate lists with don't-look bits, then iterated local search with
/// segment-local double-bridge kicks, keeping a kick only when it shortens
/// the tour. Never lengthens the tour. `candidates` may be empty (then it
/// is built from the cost's points).
LocalSearchStats improve_tour(const Cost& cost, std::vector<int>& tour,
                              const LocalSearchOptions& options,
                              std::vector<std::vector<int>> candidates = {});

/// Optimal closed tour by Held-Karp dynamic programming, O(2^n n^2) time,
/// O(2^n n) memory (n = 20: 0.3 s, 80 MB), starting at stop 0. Tables are
/// double up to 20 stops and float for 21-24 (optimal to float precision).
/// Throws InputError when n > max_n or max_n > 24.
std::vector<int> exact_tour(const Cost& cost, int max_n = 20);

struct SolveOptions {
  LocalSearchOptions local_search;
  int exact_max_n = 20;   ///< exact is used (auto) or allowed (exact) up to this size
  int auto_exact_n = 12;  ///< auto solves exactly up to this size
  int start = 0;          ///< greedy's first stop
};

struct TourResult {
  std::vector<int> tour;
  double length = 0.0;
  Method method = Method::automatic;  ///< the method that produced `tour`
  double seconds = 0.0;
};

/// A closed tour by `method` (zigzag and line_by_line are not tour methods
/// here: InputError). `local_search` starts from a seeded random tour up to
/// 20,000 stops (it escapes deeper basins from there than from greedy) and
/// from the greedy tour above. `automatic`: exact up to auto_exact_n, else
/// local search.
TourResult solve_tour(const Cost& cost, Method method, const SolveOptions& options);

}  // namespace nde5d::order

template <>
struct nde5d::EnumNames<nde5d::order::Method> {
  static constexpr std::array<std::pair<nde5d::order::Method, std::string_view>, 6> names{
      {{nde5d::order::Method::zigzag, "zigzag"},
       {nde5d::order::Method::line_by_line, "line_by_line"},
       {nde5d::order::Method::greedy, "greedy"},
       {nde5d::order::Method::local_search, "local_search"},
       {nde5d::order::Method::exact, "exact"},
       {nde5d::order::Method::automatic, "auto"}}};
};
