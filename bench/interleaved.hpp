#pragma once
// Google Benchmark set up for this project's shared, noisy machines: unless
// the command line says otherwise, `repetitions` interleaved repetitions
// reported as aggregates, so a burst of load hits a figure and its reference
// alike and their medians' ratio holds.

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

namespace nde5d::bench {

inline void initialize_interleaved(int argc, char** argv, int repetitions) {
  static std::vector<std::string> extra;
  static std::vector<char*> args;
  args.assign(argv, argv + argc);
  bool has_reps = false;
  for (char* a : args) has_reps |= std::string(a).rfind("--benchmark_repetitions", 0) == 0;
  if (!has_reps) {
    extra = {"--benchmark_repetitions=" + std::to_string(repetitions),
             "--benchmark_report_aggregates_only=true",
             "--benchmark_enable_random_interleaving=true"};
    for (std::string& e : extra) args.push_back(e.data());
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
}

}  // namespace nde5d::bench
