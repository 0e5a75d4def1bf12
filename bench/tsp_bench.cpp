// Tour quality and speed. Table 1: TSPLIB instances against their published
// optima (the reference measured beside each figure). Table 2: uniform random
// points in a unit cube, local search against the greedy tour it starts from.
//
//   bench_tsp [--time S] [--max-n N]
//     --time S   local-search budget per instance and per random set (default 10)
//     --max-n N  skip instances and random sets with more than N stops

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nde5d/order/tour.hpp"
#include "nde5d/order/tsplib.hpp"

namespace {

namespace fs = std::filesystem;
using nde5d::order::Cost;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Args {
  double time_s = 10.0;
  long max_n = -1;  // < 0: no limit
};

bool parse_args(int argc, char** argv, Args& args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--time" || a == "--max-n") && i + 1 < argc) {
      char* end = nullptr;
      const char* v = argv[++i];
      if (a == "--time") {
        args.time_s = std::strtod(v, &end);
        if (*end != '\0' || !(args.time_s > 0.0)) return false;
      } else {
        args.max_n = std::strtol(v, &end, 10);
        if (*end != '\0' || args.max_n < 1) return false;
      }
    } else {
      return false;
    }
  }
  return true;
}

bool too_big(const Args& args, long n) { return args.max_n >= 0 && n > args.max_n; }

void tsplib_table(const Args& args) {
  const fs::path dir = fs::path(NDE5D_SHARED_DATA_DIR) / "tsplib";
  const fs::path table = dir / "optimal.tsv";
  std::printf("TSPLIB instances, method auto, %.1f s local-search budget, seed 1\n", args.time_s);
  if (!fs::exists(table)) {
    std::printf("  skipped: %s not found\n\n", table.string().c_str());
    return;
  }
  std::printf("  %-10s %7s %10s %10s %7s %-12s %8s\n", "instance", "n", "optimum", "ours", "gap %",
              "method", "seconds");
  std::ifstream in(table);
  std::string line;
  std::getline(in, line);  // header
  double gap_sum = 0.0, worst_gap = 0.0;
  int solved = 0;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string name, type;
    long n = 0;
    double optimum = 0.0;
    if (!(fields >> name >> n >> type >> optimum)) continue;
    const fs::path file = dir / (name + ".tsp");
    if (too_big(args, n)) continue;
    if (!fs::exists(file)) {
      std::printf("  %-10s %7ld  (file absent)\n", name.c_str(), n);
      continue;
    }
    const nde5d::order::TsplibInstance inst = nde5d::order::read_tsplib(file);
    nde5d::order::SolveOptions options;
    options.local_search.time_limit_s = args.time_s;
    options.local_search.seed = 1;
    const auto t0 = std::chrono::steady_clock::now();
    const nde5d::order::TourResult r =
        nde5d::order::solve_tour(inst.cost, nde5d::order::Method::automatic, options);
    const double s = seconds_since(t0);
    const double gap = 100.0 * (r.length - optimum) / optimum;
    gap_sum += gap;
    worst_gap = std::max(worst_gap, gap);
    ++solved;
    std::printf("  %-10s %7ld %10.0f %10.0f %7.2f %-12s %8.2f\n", name.c_str(), n, optimum,
                r.length, gap, std::string(nde5d::order::to_string(r.method)).c_str(), s);
    std::fflush(stdout);
  }
  if (solved > 0)
    std::printf("  %d instances: mean gap %.2f %%, worst %.2f %%\n", solved, gap_sum / solved,
                worst_gap);
  std::printf("\n");
}

void random_table(const Args& args) {
  std::printf(
      "Uniform random points in the unit cube (seed 42): greedy, then improve_tour (%.1f s)\n",
      args.time_s);
  std::printf("  %9s %10s %12s %10s %12s %9s %10s\n", "n", "greedy s", "greedy len", "ls s",
              "ls len", "improv %", "kicks");
  for (const long n : {10'000L, 100'000L, 1'000'000L}) {
    if (too_big(args, n)) continue;
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Eigen::Vector3d> points(static_cast<size_t>(n));
    for (Eigen::Vector3d& p : points) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Cost cost = Cost::euclidean(std::move(points));

    auto t0 = std::chrono::steady_clock::now();
    std::vector<int> tour = nde5d::order::greedy_tour(cost, 0);
    const double greedy_s = seconds_since(t0);
    const double greedy_length = nde5d::order::tour_length(cost, tour);

    nde5d::order::LocalSearchOptions options;
    options.time_limit_s = args.time_s;
    options.seed = 1;
    t0 = std::chrono::steady_clock::now();
    const nde5d::order::LocalSearchStats stats = nde5d::order::improve_tour(cost, tour, options);
    const double ls_s = seconds_since(t0);
    const double ls_length = nde5d::order::tour_length(cost, tour);
    std::printf(
        "  %9ld %10.3f %12.3f %10.3f %12.3f %9.2f %10ld%s\n", n, greedy_s, greedy_length, ls_s,
        ls_length, 100.0 * (greedy_length - ls_length) / greedy_length, stats.kicks,
        nde5d::order::is_permutation_of(tour, static_cast<int>(n)) ? "" : "  NOT A PERMUTATION");
    std::fflush(stdout);
  }
}

// Held-Karp on 16, 18 and 20 random points, beside local search on the same
// points (the exact length may never exceed it).
void exact_table() {
  std::printf("Held-Karp exact vs local search (0.5 s), random points in the unit cube\n");
  std::printf("  %4s %10s %12s %12s\n", "n", "exact s", "exact len", "ls len");
  for (const int n : {16, 18, 20}) {
    std::mt19937 rng(static_cast<unsigned>(n));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng), u(rng));
    const nde5d::order::Cost cost = nde5d::order::Cost::euclidean(points);
    const auto t = std::chrono::steady_clock::now();
    const std::vector<int> tour = nde5d::order::exact_tour(cost, 20);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    nde5d::order::SolveOptions o;
    o.local_search.time_limit_s = 0.5;
    const double ls = nde5d::order::solve_tour(cost, nde5d::order::Method::local_search, o).length;
    std::printf("  %4d %10.3f %12.6f %12.6f\n", n, seconds, nde5d::order::tour_length(cost, tour),
                ls);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse_args(argc, argv, args)) {
    std::fprintf(stderr, "usage: %s [--time SECONDS] [--max-n N]\n", argv[0]);
    return 2;
  }
  std::printf("bench_tsp: hardware_concurrency %u\n\n", std::thread::hardware_concurrency());
  try {
    tsplib_table(args);
    exact_table();
    random_table(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_tsp: %s\n", e.what());
    return 1;
  }
  return 0;
}
