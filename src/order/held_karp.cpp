// Held-Karp over the n-1 stops other than stop 0. dp[mask][j] is the cheapest
// open path that leaves stop 0, visits exactly the stops in `mask` and ends at
// stop j+1. Each row holds every j, with +inf for j outside the mask, so the
// inner minimum runs branch-free over contiguous memory (Eigen vectorises it).
// Masks are processed in increasing numeric order: mask ^ bit < mask, so each
// predecessor row is final before it is read.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {
namespace {

constexpr int hard_max_n = 24;

// Doubles keep the optimum exact to the cost's own rounding up to 20 stops
// (80 MB); above that the table would reach 1.5 GB, so floats halve it at
// the price of ties within ~1e-6 relative being broken arbitrarily.
constexpr int max_n_double = 20;

template <typename T>
std::vector<int> held_karp(const Cost& cost, int n) {
  using Row = Eigen::Array<T, Eigen::Dynamic, 1>;
  using ConstRowMap = Eigen::Map<const Row>;
  const int m = n - 1;  // stops 1..n-1 become bits 0..m-1
  const auto mu = static_cast<size_t>(m);
  const T inf = std::numeric_limits<T>::infinity();

  // into[j*m + k] = cost of the move from stop k+1 to stop j+1, so the
  // minimum for a fixed j reads one contiguous row.
  std::vector<T> into(mu * mu);
  std::vector<T> from_home(mu), to_home(mu);
  for (int j = 0; j < m; ++j) {
    from_home[static_cast<size_t>(j)] = static_cast<T>(cost(0, j + 1));
    to_home[static_cast<size_t>(j)] = static_cast<T>(cost(j + 1, 0));
    for (int k = 0; k < m; ++k)
      into[static_cast<size_t>(j) * mu + static_cast<size_t>(k)] =
          static_cast<T>(cost(k + 1, j + 1));
  }

  const std::uint32_t full = (std::uint32_t{1} << m) - 1;
  std::vector<T> dp;
  try {
    dp.resize((static_cast<size_t>(full) + 1) * mu);
  } catch (const std::bad_alloc&) {
    throw InputError("exact: " + std::to_string(n) + " stops need " +
                     std::to_string((static_cast<size_t>(full) + 1) * mu * sizeof(T) >> 20) +
                     " MiB for Held-Karp, more than is available; use local_search");
  }
  std::fill_n(dp.begin(), mu, inf);  // mask 0: no path ends anywhere

  for (std::uint32_t mask = 1; mask <= full; ++mask) {
    T* row = dp.data() + static_cast<size_t>(mask) * mu;
    if ((mask & (mask - 1)) == 0) {  // a single stop, reached straight from home
      for (int j = 0; j < m; ++j)
        row[j] = (mask >> j) & 1u ? from_home[static_cast<size_t>(j)] : inf;
      continue;
    }
    for (int j = 0; j < m; ++j) {
      if (!((mask >> j) & 1u)) {
        row[j] = inf;
        continue;
      }
      const std::uint32_t prev = mask ^ (std::uint32_t{1} << j);
      const ConstRowMap prev_row(dp.data() + static_cast<size_t>(prev) * mu, m);
      const ConstRowMap in_row(into.data() + static_cast<size_t>(j) * mu, m);
      row[j] = (prev_row + in_row).minCoeff();
    }
  }

  // Walk back from the full mask, re-deriving each argmin from the table
  // (cheaper than storing parents, which would double the memory). The
  // first candidate in the mask seeds each search, so a NaN cost still
  // yields a permutation.
  std::vector<int> tour(static_cast<size_t>(n));
  tour[0] = 0;
  std::uint32_t mask = full;
  int last = -1;
  {
    T best = inf;
    for (int j = 0; j < m; ++j) {
      const T v = dp[static_cast<size_t>(full) * mu + static_cast<size_t>(j)] +
                  to_home[static_cast<size_t>(j)];
      if (last < 0 || v < best) {
        best = v;
        last = j;
      }
    }
  }
  for (int pos = n - 1; pos >= 1; --pos) {
    tour[static_cast<size_t>(pos)] = last + 1;
    mask ^= std::uint32_t{1} << last;
    if (mask == 0) break;
    const T* prev_row = dp.data() + static_cast<size_t>(mask) * mu;
    const T* in_row = into.data() + static_cast<size_t>(last) * mu;
    int best_k = -1;
    T best = inf;
    for (int k = 0; k < m; ++k) {
      if (!((mask >> k) & 1u)) continue;
      const T v = prev_row[k] + in_row[k];
      if (best_k < 0 || v < best) {
        best = v;
        best_k = k;
      }
    }
    last = best_k;
  }
  NDE5D_ASSERT(is_permutation_of(tour, n));
  return tour;
}

}  // namespace

std::vector<int> exact_tour(const Cost& cost, int max_n) {
  const int n = cost.size();
  if (max_n > hard_max_n)
    throw InputError("exact: a limit of " + std::to_string(max_n) + " stops exceeds the most of " +
                     std::to_string(hard_max_n) +
                     " Held-Karp supports (it needs 2^n n memory); use local_search");
  if (n > max_n)
    throw InputError("exact: " + std::to_string(n) + " stops exceed the limit of " +
                     std::to_string(max_n) + " (Held-Karp needs 2^n n memory); use local_search");
  // Up to three stops every closed tour has the same length (the cost is
  // symmetric), so the identity is optimal.
  if (n <= 3) {
    std::vector<int> tour(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) tour[static_cast<size_t>(i)] = i;
    return tour;
  }
  return n <= max_n_double ? held_karp<double>(cost, n) : held_karp<float>(cost, n);
}

}  // namespace nde5d::order
