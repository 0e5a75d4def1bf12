#include "nde5d/core/error.hpp"
#include "nde5d/order/kd_tree.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {

// The thesis' greedy (Algorithms 4.3-4.4) scanned every unvisited point per
// step, O(n^2); the k-d tree finds the nearest unvisited one in O(log n).
std::vector<int> greedy_tour(const Cost& cost, int start) {
  const int n = cost.size();
  if (n == 0) return {};
  if (start < 0 || start >= n)
    throw InputError("greedy: start stop " + std::to_string(start) + " is not one of the " +
                     std::to_string(n) + " stops");
  KdTree tree(cost.points());
  std::vector<int> tour;
  tour.reserve(static_cast<size_t>(n));
  int current = start;
  tree.remove(current);
  tour.push_back(current);
  for (int step = 1; step < n; ++step) {
    current = tree.nearest_remaining(cost.points()[static_cast<size_t>(current)]);
    tree.remove(current);
    tour.push_back(current);
  }
  return tour;
}

}  // namespace nde5d::order
