#include <array>
#include <chrono>

#include "nde5d/core/error.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {

namespace {
constexpr std::array<std::string_view, 6> kMethodNames = {"zigzag",       "line_by_line", "greedy",
                                                          "local_search", "exact",        "auto"};
}  // namespace

std::string_view to_string(Method method) { return kMethodNames.at(static_cast<size_t>(method)); }

Method method_from_string(std::string_view name) {
  for (size_t i = 0; i < kMethodNames.size(); ++i)
    if (kMethodNames[i] == name) return static_cast<Method>(i);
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
      result.tour = greedy_tour(cost, start);
      improve_tour(cost, result.tour, options.local_search);
      break;
  }
  result.method = method;
  result.length = tour_length(cost, result.tour);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace nde5d::order
