// Synthetic underwater renderer at 640x360 (target: >= 30 frames/s on this 2-core machine).
//   BM_RenderStream       full frames of the default stream (flicker, caustics, particles, noise), OpenCV's
//                         default thread count (cv::parallel_for_ over screen-tile rows)
//   BM_RenderStream/1thr  the same on one thread
//   BM_RenderPool         the pool scene from the vehicle's start pose
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "tidewatch/sim/underwater_stream.hpp"

namespace {

using tidewatch::sim::SyntheticUnderwaterStream;
using tidewatch::sim::UnderwaterSimConfig;

void BM_RenderStream(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int saved = cv::getNumThreads();
  if (threads > 0) cv::setNumThreads(threads);
  UnderwaterSimConfig config;  // 640x360 defaults
  SyntheticUnderwaterStream stream(config);
  int index = 0;
  stream.frame(0);  // build the first chunk outside the timing
  for (auto _ : state) {
    auto frame = stream.frame(index);
    benchmark::DoNotOptimize(frame.bgr.data);
    index = (index + 37) % 9000;  // walk through varied views (chunks are rebuilt every 120 s of video)
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  cv::setNumThreads(saved);
}
BENCHMARK(BM_RenderStream)->Arg(0)->Arg(1)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderPool(benchmark::State& state) {
  UnderwaterSimConfig config;
  const tidewatch::sim::UnderwaterRenderer renderer(config);
  const auto pool = tidewatch::sim::UnderwaterWorld::pool();
  tidewatch::sim::CameraPose pose;
  pose.position_m = pool.start_m;
  int index = 0;
  for (auto _ : state) {
    pose.yaw_rad = 0.01 * index;
    auto frame = renderer.render(pool, pose, index, index / 30.0);
    ++index;
    benchmark::DoNotOptimize(frame.bgr.data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderPool)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
