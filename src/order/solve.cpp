#include <algorithm>
#include <array>
#include <chrono>
#include <numeric>
#include <random>

#include "nde5d/core/error.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {

namespace {
// Where iterated local search starts. From a nearest-neighbour tour it
// settles into deeper basins than from a random one: on pr439 the greedy
// start stays 1.86 % above the optimum for any seed and budget, a random
// start reaches it in 4 s (pcb442, pr2392, fnl4461 are 0.0-0.6 points
// better too). Above ~20,000 stops the first descent from a random tour
// costs more than the budget (array reversals are O(n)), so greedy it is.
constexpr int kRandomStartMaxN = 20000;

std::vector<int> local_search_start(const Cost& cost, int start, unsigned seed) {
  const int n = cost.size();
  if (n == 0 || n > kRandomStartMaxN) return greedy_tour(cost, start);
  std::vector<int> tour(static_cast<size_t>(n));
  std::iota(tour.begin(), tour.end(), 0);
  std::swap(tour[0], tour[static_cast<size_t>(start)]);
  std::shuffle(tour.begin() + 1, tour.end(), std::mt19937(seed));
  return tour;
}

}  // namespace

std::string_view to_string(Method method) { return enum_name(method); }

Method method_from_string(std::string_view name) {
  if (const auto method = enum_from_name<Method>(name)) return *method;
  throw InputError("unknown order method '" + std::string(name) +
                   "' (expected zigzag, line_by_line, greedy, local_search, exact or auto)");
}

TourResult solve_tour(const Cost& cost, Method method, const SolveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  TourResult result;
  const int n = cost.size();
  if (method == Method::zigzag || method == Method::line_by_line)
    throw InputError(std::string(to_string(method)) +
                     " orders grid rows; it is not a tour method for arbitrary stops");
  if (method == Method::automatic)
    method = n <= options.auto_exact_n ? Method::exact : Method::local_search;
  const int start = n > 0 ? std::clamp(options.start, 0, n - 1) : 0;
  switch (method) {
    case Method::exact:
      result.tour = exact_tour(cost, options.exact_max_n);
      break;
    case Method::greedy:
      result.tour = greedy_tour(cost, start);
      break;
    default:
      result.tour = local_search_start(cost, start, options.local_search.seed);
      improve_tour(cost, result.tour, options.local_search);
      break;
  }
  result.method = method;
  result.length = tour_length(cost, result.tour);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace nde5d::order
