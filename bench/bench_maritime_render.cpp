// Render time of the synthetic maritime stereo pair (both views + ground truth), by image width and
// OpenCV thread count. Goal: a few frames per second at 1278x958 with both cores.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "tidewatch/sim/maritime_renderer.hpp"

namespace {

void BM_MaritimeRender(benchmark::State& state) {
  tidewatch::sim::MaritimeSimConfig config = tidewatch::sim::MaritimeSimConfig::scenario("open");
  config.camera.width_px = static_cast<int>(state.range(0));
  config.camera.height_px = config.camera.width_px * 958 / 1278;
  const int threads_before = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(1)));
  const tidewatch::sim::MaritimeRenderer renderer(config, 1000);
  int index = 0;
  for (auto _ : state) {
    auto frame = renderer.render(index++ % 1000);
    benchmark::DoNotOptimize(frame.left.data);
  }
  cv::setNumThreads(threads_before);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MaritimeRender)->Args({640, 1})->Args({640, 2})->Args({1278, 1})->Args({1278, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MaritimeTruthOnly(benchmark::State& state) {
  tidewatch::sim::MaritimeSimConfig config = tidewatch::sim::MaritimeSimConfig::scenario("reflections");
  const tidewatch::sim::MaritimeRenderer renderer(config, 1000);
  int index = 0;
  for (auto _ : state) {
    auto truth = renderer.truth(index++ % 1000);
    benchmark::DoNotOptimize(truth.obstacles.data());
  }
}
BENCHMARK(BM_MaritimeTruthOnly)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
