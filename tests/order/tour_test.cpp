#include <gtest/gtest.h>

#include <random>

#include "nde5d/core/error.hpp"
#include "nde5d/order/kd_tree.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {
namespace {

std::vector<Eigen::Vector3d> random_points(int n, unsigned seed, bool flat = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(rng), u(rng), flat ? 0.0 : u(rng));
  return p;
}

TEST(KdTree, NearestMatchesBruteForce) {
  const auto pts = random_points(500, 3);
  const KdTree tree(pts);
  for (int i = 0; i < 500; i += 37) {
    std::vector<int> brute;
    for (int j = 0; j < 500; ++j)
      if (j != i) brute.push_back(j);
    std::sort(brute.begin(), brute.end(), [&](int a, int b) {
      return (pts[static_cast<size_t>(a)] - pts[static_cast<size_t>(i)]).squaredNorm() <
             (pts[static_cast<size_t>(b)] - pts[static_cast<size_t>(i)]).squaredNorm();
    });
    brute.resize(8);
    EXPECT_EQ(tree.nearest(i, 8), brute) << i;
  }
}

TEST(KdTree, NearestRemainingSkipsRemovedPoints) {
  const auto pts = random_points(300, 5);
  KdTree tree(pts);
  std::vector<unsigned char> gone(300, 0);
  std::mt19937 rng(1);
  for (int step = 0; step < 300; ++step) {
    const Eigen::Vector3d q = random_points(1, static_cast<unsigned>(step + 100))[0];
    int best = -1;
    for (int j = 0; j < 300; ++j)
      if (!gone[static_cast<size_t>(j)] &&
          (best < 0 || (pts[static_cast<size_t>(j)] - q).squaredNorm() <
                           (pts[static_cast<size_t>(best)] - q).squaredNorm()))
        best = j;
    ASSERT_EQ(tree.nearest_remaining(q), best);
    tree.remove(best);
    gone[static_cast<size_t>(best)] = 1;
  }
  EXPECT_EQ(tree.nearest_remaining({0, 0, 0}), -1);
}

TEST(Tour, GreedyIsThePlainNearestNeighbourTour) {
  const auto pts = random_points(400, 9);
  const Cost cost = Cost::euclidean(pts);
  const std::vector<int> tour = greedy_tour(cost, 17);
  ASSERT_TRUE(is_permutation_of(tour, 400));
  EXPECT_EQ(tour.front(), 17);
  // The O(n^2) nearest-neighbour scan of the thesis (Algorithm 4.3) gives the same tour.
  std::vector<unsigned char> used(400, 0);
  int cur = 17;
  used[17] = 1;
  for (size_t k = 1; k < tour.size(); ++k) {
    int best = -1;
    for (int j = 0; j < 400; ++j)
      if (!used[static_cast<size_t>(j)] && (best < 0 || cost(cur, j) < cost(cur, best))) best = j;
    ASSERT_EQ(tour[k], best) << k;
    used[static_cast<size_t>(best)] = 1;
    cur = best;
  }
  EXPECT_THROW(greedy_tour(cost, 400), InputError);
}

TEST(Tour, LocalSearchNeverLengthensAndKeepsAPermutation) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const int n = 50 + 70 * static_cast<int>(seed);
    const Cost cost = Cost::euclidean(random_points(n, seed, seed % 2 == 0));
    for (const bool from_greedy : {true, false}) {
      std::vector<int> tour(static_cast<size_t>(n));
      std::iota(tour.begin(), tour.end(), 0);
      if (from_greedy) tour = greedy_tour(cost, 0);
      const double before = tour_length(cost, tour);
      LocalSearchOptions o;
      o.time_limit_s = 0;
      o.max_kicks = 200;
      o.seed = seed;
      const LocalSearchStats s = improve_tour(cost, tour, o);
      ASSERT_TRUE(is_permutation_of(tour, n));
      EXPECT_LE(s.length, before + 1e-12);
      EXPECT_NEAR(s.length, tour_length(cost, tour), 1e-9);
      EXPECT_EQ(s.kicks, 200);
    }
  }
}

// Random uniform points: a 2-opt + Or-opt local optimum with kicks beats
// greedy by well over 10 % (greedy is ~25 % above optimal on such sets).
TEST(Tour, LocalSearchImprovesGreedySubstantially) {
  const Cost cost = Cost::euclidean(random_points(2000, 42, true));
  std::vector<int> tour = greedy_tour(cost, 0);
  LocalSearchOptions o;
  o.time_limit_s = 0;
  o.max_kicks = 20000;
  const LocalSearchStats s = improve_tour(cost, tour, o);
  EXPECT_LT(s.length, 0.85 * s.start_length);
  // Beardwood-Halton-Hammersley: the optimum is about 0.7124 sqrt(n A).
  EXPECT_LT(s.length, 1.06 * 0.7124 * std::sqrt(2000.0));
}

TEST(Tour, DeterministicForASeedAndAKickBudget) {
  const Cost cost = Cost::euclidean(random_points(300, 8));
  LocalSearchOptions o;
  o.time_limit_s = 0;
  o.max_kicks = 500;
  o.seed = 5;
  std::vector<int> a = greedy_tour(cost, 0), b = a;
  improve_tour(cost, a, o);
  improve_tour(cost, b, o);
  EXPECT_EQ(a, b);
}

TEST(Tour, EveryMethodReturnsAPermutation) {
  for (int n : {0, 1, 2, 3, 5, 9, 40}) {
    const Cost cost = Cost::euclidean(random_points(n, static_cast<unsigned>(n) + 1));
    for (Method m : {Method::greedy, Method::local_search, Method::exact, Method::automatic}) {
      if (m == Method::exact && n > 20) continue;
      SolveOptions o;
      o.local_search.time_limit_s = 0.05;
      const TourResult r = solve_tour(cost, m, o);
      EXPECT_TRUE(is_permutation_of(r.tour, n)) << to_string(m) << " n=" << n;
      EXPECT_NEAR(r.length, tour_length(cost, r.tour), 1e-12);
    }
  }
  EXPECT_THROW(solve_tour(Cost::euclidean(random_points(4, 1)), Method::zigzag, {}), InputError);
  EXPECT_EQ(method_from_string("auto"), Method::automatic);
  EXPECT_THROW(method_from_string("christofides"), InputError);
}

TEST(Tour, PoseAndCustomCosts) {
  std::vector<Pose> poses(3, Pose::Identity());
  poses[1].translation() = Eigen::Vector3d(1, 0, 0);
  poses[2].linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  const Cost pose = Cost::pose(poses, 0.1);
  EXPECT_NEAR(pose(0, 1), 1.0, 1e-15);
  EXPECT_NEAR(pose(0, 2), 0.1 * M_PI / 2, 1e-12);
  const Cost manhattan =
      Cost::custom({{0, 0, 0}, {1, 2, 0}}, [](int a, int b) { return a == b ? 0.0 : 3.0; });
  EXPECT_DOUBLE_EQ(manhattan(0, 1), 3.0);
}

}  // namespace
}  // namespace nde5d::order
