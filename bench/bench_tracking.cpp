// Timing of the tracker: one step with 20, 100 and 1000 obstacles, and the assignment solvers on
// dense random cost matrices (goal: 1000 x 1000 Hungarian <= 50 ms on one core). Report medians:
//   build/bench_tracking --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "tidewatch/tracking/assignment.hpp"
#include "tidewatch/tracking/tracker.hpp"

namespace {

using tidewatch::tracking::CostMatrix;
using tidewatch::tracking::Detection;

CostMatrix random_costs(int n, int m, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  CostMatrix c(n, m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) c(i, j) = u(rng);
  }
  return c;
}

void BM_HungarianDense(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const CostMatrix c = random_costs(n, n, 42);
  tidewatch::tracking::HungarianSolver solver;
  for (auto _ : state) {
    auto r = solver.solve(c);
    benchmark::DoNotOptimize(r.total_cost);
  }
}
BENCHMARK(BM_HungarianDense)->Arg(100)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_HungarianDenseRectangular(benchmark::State& state) {
  const CostMatrix c = random_costs(700, 1000, 43);
  tidewatch::tracking::HungarianSolver solver;
  for (auto _ : state) {
    auto r = solver.solve(c);
    benchmark::DoNotOptimize(r.total_cost);
  }
}
BENCHMARK(BM_HungarianDenseRectangular)->Unit(benchmark::kMillisecond);

void BM_GreedyDense(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const CostMatrix c = random_costs(n, n, 42);
  tidewatch::tracking::GreedySolver solver;
  for (auto _ : state) {
    auto r = solver.solve(c);
    benchmark::DoNotOptimize(r.total_cost);
  }
}
BENCHMARK(BM_GreedyDense)->Arg(1000)->Unit(benchmark::kMillisecond);

/// `n` obstacles scattered over a 200 m x 100 m area ahead of the vessel, each with 200 member
/// points, jittered by 0.1 m per frame.
std::vector<Detection> scene(int n, std::mt19937& rng, const std::vector<Eigen::Vector2d>& positions) {
  std::normal_distribution<double> jitter(0.0, 0.1);
  std::normal_distribution<float> depth(0.0f, 0.5f);
  std::vector<Detection> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    Detection d;
    d.centre_m = Eigen::Vector3d(positions[static_cast<std::size_t>(k)].x() + jitter(rng), 0.0,
                                 positions[static_cast<std::size_t>(k)].y() + jitter(rng));
    d.min_m = d.centre_m - Eigen::Vector3d::Constant(0.5);
    d.max_m = d.centre_m + Eigen::Vector3d::Constant(0.5);
    d.range_m = d.centre_m.norm();
    d.box_px = cv::Rect2d(10.0 * k, 100.0, 20.0, 20.0);
    d.point_depths_m.resize(200);
    for (float& z : d.point_depths_m) z = static_cast<float>(d.centre_m.z()) + depth(rng);
    out.push_back(std::move(d));
  }
  return out;
}

void BM_TrackerStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool kalman = state.range(1) != 0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-100.0, 100.0), z(2.0, 102.0);
  std::vector<Eigen::Vector2d> positions(static_cast<std::size_t>(n));
  for (auto& p : positions) p = Eigen::Vector2d(x(rng), z(rng));
  tidewatch::tracking::TrackerConfig config;
  config.kalman.enabled = kalman;
  tidewatch::tracking::Tracker tracker(config);
  // Warm up so that the objects are tracked (stage 1 does the work).
  for (int i = 0; i < 8; ++i) tracker.step(scene(n, rng, positions));
  std::vector<std::vector<Detection>> frames;
  for (int i = 0; i < 16; ++i) frames.push_back(scene(n, rng, positions));
  std::size_t i = 0;
  for (auto _ : state) {
    auto r = tracker.step(frames[i++ % frames.size()]);
    benchmark::DoNotOptimize(r.tracks.data());
  }
  state.SetLabel(kalman ? "kalman" : "paper");
}
BENCHMARK(BM_TrackerStep)
    ->Args({20, 0})
    ->Args({100, 0})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
