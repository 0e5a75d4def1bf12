// Inverse kinematics: the all-solution OPW IK per pose beside FK per pose and
// a numerical damped-least-squares IK (one solution) measured in the same
// run, and solve_path on a 100,000-waypoint raster on 1 and 2 threads.
// Targets: all-solution IK <= 2 us per pose on one core; the 100k path
// <= 1 s on 2 cores. Prints medians (interleaved repetitions) and ratios.
// The single-thread figures are CPU time (the machine is shared, and wall
// time there measures the neighbours); the path figure is wall time.
//
//   build/bench/bench_ik [--benchmark_repetitions=N] [google-benchmark flags]

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <map>
#include <random>
#include <thread>

#include "interleaved.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/presets.hpp"
#include "nde5d/kin/robot.hpp"

namespace {

using namespace nde5d;
using namespace nde5d::kin;

constexpr int kPoses = 1024;

const RobotModel& robot() {
  static const RobotModel r = robot_preset("arcmate100ib");
  return r;
}

const std::vector<Joints>& joints() {
  static const std::vector<Joints> q = [] {
    std::mt19937_64 rng(1);
    std::vector<Joints> out(kPoses);
    for (Joints& j : out)
      for (int i = 0; i < 6; ++i)
        j[i] =
            std::uniform_real_distribution<double>(robot().lower_rad[i], robot().upper_rad[i])(rng);
    return out;
  }();
  return q;
}

const std::vector<Pose>& poses() {
  static const std::vector<Pose> p = [] {
    std::vector<Pose> out;
    for (const Joints& q : joints()) out.push_back(forward(robot(), q));
    return out;
  }();
  return p;
}

void BM_Fk(benchmark::State& state) {
  for (auto _ : state)
    for (const Joints& q : joints()) benchmark::DoNotOptimize(forward(robot(), q));
  state.SetItemsProcessed(state.iterations() * kPoses);
}

void BM_IkEightBranches(benchmark::State& state) {
  std::array<Joints, 8> b;
  for (auto _ : state)
    for (const Pose& T : poses()) {
      opw_inverse(robot().opw, T, b);
      benchmark::DoNotOptimize(b);
    }
  state.SetItemsProcessed(state.iterations() * kPoses);
}

void BM_IkAllSolutions(benchmark::State& state) {
  IkSolutions s;
  long total = 0;
  for (auto _ : state)
    for (const Pose& T : poses()) {
      inverse(robot(), T, s);
      total += s.count;
      benchmark::DoNotOptimize(s);
    }
  state.counters["solutions_per_pose"] =
      static_cast<double>(total) / static_cast<double>(state.iterations() * kPoses);
  state.SetItemsProcessed(state.iterations() * kPoses);
}

// The reference a generic solver would use: damped least squares on a
// finite-difference Jacobian, from a seed 0.1 rad off, to 1e-10, one branch.
Eigen::Matrix<double, 6, 1> pose_error(const Pose& target, const Pose& T) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.translation() - T.translation();
  const Eigen::AngleAxisd aa(target.linear() * T.linear().transpose());
  e.tail<3>() = aa.axis() * aa.angle();
  return e;
}

void BM_DampedLeastSquaresIk(benchmark::State& state) {
  long iterations = 0, converged = 0;
  for (auto _ : state) {
    for (int k = 0; k < kPoses; ++k) {
      Joints q = joints()[k];
      for (double& v : q) v += 0.1;
      const Pose& target = poses()[k];
      for (int it = 0; it < 100; ++it, ++iterations) {
        const Eigen::Matrix<double, 6, 1> e = pose_error(target, forward(robot(), q));
        if (e.norm() < 1e-10) {
          ++converged;
          break;
        }
        Eigen::Matrix<double, 6, 6> J;
        for (int j = 0; j < 6; ++j) {
          Joints qd = q;
          qd[j] += 1e-7;
          J.col(j) = -(pose_error(target, forward(robot(), qd)) - e) / 1e-7;
        }
        const Eigen::Matrix<double, 6, 6> A =
            J * J.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
        const Eigen::Matrix<double, 6, 1> dq = J.transpose() * A.ldlt().solve(e);
        for (int j = 0; j < 6; ++j) q[j] += dq[j];
      }
      benchmark::DoNotOptimize(q);
    }
  }
  const double n = static_cast<double>(state.iterations() * kPoses);
  state.counters["iters_per_pose"] = static_cast<double>(iterations) / n;
  state.counters["converged"] = static_cast<double>(converged) / n;
  state.SetItemsProcessed(state.iterations() * kPoses);
}

// 100,000 surface waypoints: 2 segments of 100 rows x 500 columns over a
// horizontal panel in front of the arm, tool z down.
const Toolpath& path_100k() {
  static const Toolpath path = [] {
    Toolpath p;
    Eigen::Matrix3d R;
    R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    for (int seg = 0; seg < 2; ++seg)
      for (int row = 0; row < 100; ++row)
        for (int col = 0; col < 500; ++col) {
          Waypoint w;
          w.T_world_tool.linear() = R;
          const int c = row % 2 ? 499 - col : col;
          w.T_world_tool.translation() =
              Eigen::Vector3d(0.5 + 0.003 * row, (seg ? 0.02 : -0.52) + 0.001 * c, 0.25);
          w.segment = seg;
          w.row = row;
          w.col = c;
          p.waypoints.push_back(w);
        }
    return p;
  }();
  return path;
}

void BM_SolvePath100k(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(state.range(0)));
  CellFrames cell;
  cell.T_flange_tool = Pose(Eigen::Translation3d(0.0, 0.0, 0.15));
  std::size_t unreachable = 0;
  for (auto _ : state) {
    const PathSolution s = solve_path(robot(), cell, path_100k(), PathSolveOptions{});
    unreachable = s.unreachable.size();
    benchmark::DoNotOptimize(s.waypoints.data());
  }
  state.counters["unreachable"] = static_cast<double>(unreachable);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(path_100k().waypoints.size()));
}

BENCHMARK(BM_Fk);
BENCHMARK(BM_IkEightBranches);
BENCHMARK(BM_IkAllSolutions);
BENCHMARK(BM_DampedLeastSquaresIk);
BENCHMARK(BM_SolvePath100k)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The median items/s of each run, for the table.
class Medians : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> items_per_s;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      const auto it = run.counters.find("items_per_second");
      if (it == run.counters.end()) continue;
      const std::string key =
          run.run_name.function_name + (run.run_name.args.empty() ? "" : "/" + run.run_name.args);
      if (run.aggregate_name == "median") items_per_s[key] = it->second.value;
      if (run.aggregate_name.empty()) items_per_s.try_emplace(key, it->second.value);
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  nde5d::bench::initialize_interleaved(argc, argv, 5);

  Medians m;
  benchmark::RunSpecifiedBenchmarks(&m);

  auto us = [&](const std::string& k) {
    return m.items_per_s[k] > 0 ? 1e6 / m.items_per_s[k] : 0.0;
  };
  std::printf("\nFanuc ARC Mate 100iB, %d random poses within limits; %u hardware threads\n",
              kPoses, std::thread::hardware_concurrency());
  std::printf("%-44s %12s %10s\n", "per pose, one core (median CPU time)", "us", "vs FK");
  const double fk = us("BM_Fk");
  for (const auto& [key, label] : std::vector<std::pair<std::string, std::string>>{
           {"BM_Fk", "forward kinematics (reference)"},
           {"BM_IkEightBranches", "OPW IK, 8 branches, no limits"},
           {"BM_IkAllSolutions", "OPW IK, all solutions within limits"},
           {"BM_DampedLeastSquaresIk", "damped least squares IK, 1 solution (ref)"}}) {
    if (!m.items_per_s.count(key)) continue;
    std::printf("%-44s %12.3f %9.1fx\n", label.c_str(), us(key), fk > 0 ? us(key) / fk : 0.0);
  }
  if (m.items_per_s.count("BM_DampedLeastSquaresIk") && m.items_per_s.count("BM_IkAllSolutions"))
    std::printf("all-solution OPW IK is %.1fx faster than one DLS solution (target <= 2 us)\n",
                us("BM_DampedLeastSquaresIk") / us("BM_IkAllSolutions"));
  for (const char* threads : {"1", "2"}) {
    const std::string key = std::string("BM_SolvePath100k/") + threads;
    if (!m.items_per_s.count(key)) continue;
    std::printf("solve_path, %zu waypoints, %s thread(s): %.3f s (target <= 1 s on 2)\n",
                path_100k().waypoints.size(), threads,
                path_100k().waypoints.size() / m.items_per_s[key]);
  }
  benchmark::Shutdown();
  return 0;
}
