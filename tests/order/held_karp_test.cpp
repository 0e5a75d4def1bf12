#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {
namespace {

std::vector<Eigen::Vector3d> random_points(int n, unsigned seed, bool is_3d) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng), z = u(rng);
    p.emplace_back(x, y, is_3d ? z : 0.0);
  }
  return p;
}

// Optimum by enumerating every tour that starts at stop 0.
double brute_force_length(const Cost& cost) {
  const int n = cost.size();
  if (n < 2) return 0.0;
  std::vector<int> tour(static_cast<size_t>(n));
  std::iota(tour.begin(), tour.end(), 0);
  double best = tour_length(cost, tour);
  while (std::next_permutation(tour.begin() + 1, tour.end()))
    best = std::min(best, tour_length(cost, tour));
  return best;
}

// Nearest neighbour from stop 0, then 2-opt until no move shortens it.
std::vector<int> nn_two_opt(const Cost& cost) {
  const int n = cost.size();
  std::vector<int> tour{0};
  std::vector<bool> used(static_cast<size_t>(n), false);
  used[0] = true;
  for (int step = 1; step < n; ++step) {
    int best = -1;
    for (int j = 0; j < n; ++j)
      if (!used[static_cast<size_t>(j)] &&
          (best < 0 || cost(tour.back(), j) < cost(tour.back(), best)))
        best = j;
    used[static_cast<size_t>(best)] = true;
    tour.push_back(best);
  }
  for (bool improved = true; improved;) {
    improved = false;
    for (int i = 1; i + 1 < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const int a = tour[static_cast<size_t>(i - 1)], b = tour[static_cast<size_t>(i)];
        const int c = tour[static_cast<size_t>(j)], d = tour[static_cast<size_t>((j + 1) % n)];
        if (cost(a, c) + cost(b, d) < cost(a, b) + cost(c, d) - 1e-12) {
          std::reverse(tour.begin() + i, tour.begin() + j + 1);
          improved = true;
        }
      }
  }
  return tour;
}

void expect_valid(const std::vector<int>& tour, int n) {
  EXPECT_TRUE(is_permutation_of(tour, n));
  if (n > 0) {
    EXPECT_EQ(tour.front(), 0);
  }
}

TEST(ExactTour, TrivialSizes) {
  for (int n = 0; n <= 3; ++n) {
    const Cost cost = Cost::euclidean(random_points(n, 5, true));
    const std::vector<int> tour = exact_tour(cost);
    expect_valid(tour, n);
    EXPECT_NEAR(tour_length(cost, tour), brute_force_length(cost), 1e-12) << n;
  }
}

TEST(ExactTour, MatchesBruteForceIn2DAnd3D) {
  for (bool is_3d : {false, true})
    for (int n = 2; n <= 9; ++n)
      for (unsigned seed = 1; seed <= 3; ++seed) {
        const Cost cost = Cost::euclidean(random_points(n, seed * 100 + n, is_3d));
        const std::vector<int> tour = exact_tour(cost);
        expect_valid(tour, n);
        EXPECT_NEAR(tour_length(cost, tour), brute_force_length(cost), 1e-9)
            << "n=" << n << " seed=" << seed << " 3d=" << is_3d;
      }
}

TEST(ExactTour, MatchesBruteForceWithCustomManhattanCost) {
  for (int n = 4; n <= 9; ++n) {
    const std::vector<Eigen::Vector3d> p = random_points(n, 40 + n, true);
    const Cost cost = Cost::custom(p, [p](int i, int j) {
      return (p[static_cast<size_t>(i)] - p[static_cast<size_t>(j)]).cwiseAbs().sum();
    });
    const std::vector<int> tour = exact_tour(cost);
    expect_valid(tour, n);
    EXPECT_NEAR(tour_length(cost, tour), brute_force_length(cost), 1e-9) << n;
  }
}

TEST(ExactTour, KnownOptimumOnAShuffledCircle) {
  // Points on a circle: the optimum visits them by angle, length = perimeter
  // of the inscribed polygon.
  const int n = 14;
  std::vector<int> angle_of(static_cast<size_t>(n));
  std::iota(angle_of.begin(), angle_of.end(), 0);
  std::shuffle(angle_of.begin(), angle_of.end(), std::mt19937(9));
  std::vector<Eigen::Vector3d> p;
  const double pi = std::acos(-1.0);
  for (int a : angle_of) p.emplace_back(std::cos(2 * pi * a / n), std::sin(2 * pi * a / n), 0.0);
  const Cost cost = Cost::euclidean(p);
  const std::vector<int> tour = exact_tour(cost);
  expect_valid(tour, n);
  EXPECT_NEAR(tour_length(cost, tour), n * 2.0 * std::sin(pi / n), 1e-9);
}

TEST(ExactTour, TwentyStopsNoLongerThanNearestNeighbourTwoOpt) {
  for (unsigned seed : {11u, 12u}) {
    const Cost cost = Cost::euclidean(random_points(20, seed, seed % 2 == 0));
    const std::vector<int> tour = exact_tour(cost, 20);
    expect_valid(tour, 20);
    const std::vector<int> heuristic = nn_two_opt(cost);
    ASSERT_TRUE(is_permutation_of(heuristic, 20));
    EXPECT_LE(tour_length(cost, tour), tour_length(cost, heuristic) + 1e-9) << seed;
  }
}

TEST(ExactTour, RefusesAboveItsLimitWithAClearMessage) {
  const Cost cost = Cost::euclidean(random_points(30, 3, true));
  try {
    (void)exact_tour(cost, 20);
    FAIL() << "30 stops were accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "exact: 30 stops exceed the limit of 20 (Held-Karp needs 2^n n memory); use "
              "local_search");
  }
  const Cost small = Cost::euclidean(random_points(8, 3, true));
  EXPECT_THROW((void)exact_tour(small, 7), InputError);
  EXPECT_THROW((void)exact_tour(small, 25), InputError);
  EXPECT_NO_THROW((void)exact_tour(small, 24));  // the limit, not the size, is 24
}

}  // namespace
}  // namespace nde5d::order
