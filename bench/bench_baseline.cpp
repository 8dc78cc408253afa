// Per-frame time of the superpixel baseline at 640x360 (paper 000, Table I: 0.7604 s per frame for their
// implementation of [12]; NOTES: OpenCV SLICO, region 20, 10 iterations ~120 ms). Report the median of the
// repetitions. Single thread (cv::setNumThreads(1)), as `tidewatch compare` times it.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <map>
#include <random>

#include "tidewatch/baseline/detector.hpp"
#include "tidewatch/baseline/training.hpp"

namespace {

using namespace tidewatch::baseline;

// An underwater-looking 640x360 frame: a vertical blue-green gradient, sand-coloured blobs with texture, noise.
struct Frame {
  cv::Mat bgr;
  cv::Mat free_mask;
};

Frame synthetic_frame(std::uint32_t seed) {
  std::mt19937 rng(seed);
  Frame f;
  f.bgr.create(360, 640, CV_8UC3);
  for (int y = 0; y < 360; ++y) {
    const double t = y / 359.0;
    f.bgr.row(y).setTo(cv::Scalar(170 - 40 * t, 120 - 20 * t, 30 + 10 * t));
  }
  f.free_mask = cv::Mat(360, 640, CV_8U, cv::Scalar(255));
  std::uniform_int_distribution<int> ux(0, 639), uy(120, 359), ur(20, 90), shade(-30, 30);
  for (int i = 0; i < 8; ++i) {
    const cv::Point c(ux(rng), uy(rng));
    const int r = ur(rng);
    const int s = shade(rng);
    cv::ellipse(f.bgr, c, {r, r * 2 / 3}, 10.0 * i, 0, 360, cv::Scalar(70 + s, 130 + s, 180 + s), cv::FILLED);
    cv::ellipse(f.free_mask, c, {r, r * 2 / 3}, 10.0 * i, 0, 360, cv::Scalar(0), cv::FILLED);
  }
  std::normal_distribution<double> noise(0.0, 8.0);
  for (int y = 0; y < f.bgr.rows; ++y) {
    for (int x = 0; x < f.bgr.cols; ++x) {
      auto& p = f.bgr.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<unsigned char>(p[c] + noise(rng));
    }
  }
  return f;
}

SuperpixelDetector make_detector(const SuperpixelConfig& config) {
  const Frame train = synthetic_frame(1);
  const WaterModel model = train_water_model({{train.bgr, train.free_mask, "synthetic"}}, config).model;
  return SuperpixelDetector(config, model);
}

void run_frames(benchmark::State& state, const SuperpixelConfig& config) {
  cv::setNumThreads(1);
  const SuperpixelDetector detector = make_detector(config);
  const Frame frame = synthetic_frame(2);
  std::map<std::string, double> stage_ms;
  long frames = 0;
  for (auto _ : state) {
    SuperpixelFrameResult r = detector.process(frame.bgr);
    benchmark::DoNotOptimize(r.frame.escape_px);
    for (const auto& t : r.frame.times) stage_ms[t.stage] += t.ms;
    ++frames;
  }
  for (const auto& [stage, ms] : stage_ms) state.counters[stage + "_ms"] = ms / static_cast<double>(frames);
}

void BM_SuperpixelFrame_640x360(benchmark::State& state) { run_frames(state, SuperpixelConfig{}); }

void BM_SuperpixelFrame_640x360_SLIC(benchmark::State& state) {
  SuperpixelConfig c;
  c.slic.algorithm = "SLIC";
  run_frames(state, c);
}

void BM_SuperpixelFrame_640x360_HalfResSlic(benchmark::State& state) {
  SuperpixelConfig c;
  c.slic.scale = 0.5;
  c.slic.region_size_px = 10;
  run_frames(state, c);
}

}  // namespace

BENCHMARK(BM_SuperpixelFrame_640x360)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_SuperpixelFrame_640x360_SLIC)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_SuperpixelFrame_640x360_HalfResSlic)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
