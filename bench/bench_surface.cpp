// Surface detector speed at MODD2 resolution (1278x958): StereoBM, reprojection, the stages after stereo
// (target <= 5 ms/frame on one core) and the whole pipeline (target >= 15 frames/s on both cores).
// Inputs: a rendered synthetic maritime stereo pair (sim/maritime_renderer) and a ray-cast cloud with one
// point per pixel (tests/surface/ray_scene.hpp). Per-stage medians are reported as counters (ms).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <future>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "../tests/surface/ray_scene.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/surface/detector.hpp"

namespace ts = tidewatch::surface;

namespace {

struct Frames {
  std::vector<cv::Mat> left, right;
  std::vector<ts::ImuAttitude> imu;
  ts::StereoGeometry geometry;
};

const Frames& rendered_frames() {
  static const Frames frames = [] {
    Frames f;
    tidewatch::sim::MaritimeSimConfig config = tidewatch::sim::MaritimeSimConfig::scenario("open");
    config.seed = 5;
    const tidewatch::sim::MaritimeRenderer renderer(config, 8);
    const auto rect = tidewatch::io::rectification_for_rectified_input(renderer.calibration());
    f.geometry = ts::rectified_stereo_geometry(rect.image_size, rect.Q, rect.P1);
    for (int i = 0; i < 4; ++i) {
      const auto fr = renderer.render(i);
      f.left.push_back(fr.left);
      f.right.push_back(fr.right);
      f.imu.push_back({fr.imu.roll_rad, fr.imu.pitch_rad, 0.0});
    }
    return f;
  }();
  return frames;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void report_stages(benchmark::State& state, const std::map<std::string, std::vector<double>>& t) {
  for (const auto& [name, v] : t) state.counters[name] = median(v);
}

void record(std::map<std::string, std::vector<double>>& t, const ts::DetectionResult& r) {
  t["stereo_ms"].push_back(r.times.stereo_ms);
  t["reproject_ms"].push_back(r.times.reproject_ms);
  t["range_ms"].push_back(r.times.range_ms);
  t["plane_ms"].push_back(r.times.plane_ms);
  t["level_ms"].push_back(r.times.level_ms);
  t["above_ms"].push_back(r.times.above_ms);
  t["upright_ms"].push_back(r.times.upright_ms);
  t["density_ms"].push_back(r.times.density_ms);
  t["objects_ms"].push_back(r.times.objects_ms);
  t["boxes_ms"].push_back(r.times.boxes_ms);
  t["post_stereo_ms"].push_back(r.times.post_stereo_ms());
  t["total_ms"].push_back(r.times.total_ms());
}

// The stereo results (cloud and disparity) of the rendered frames (BM, 128 disparities, block 15),
// computed once.
const std::vector<ts::StereoCloudResult>& stereo_results() {
  static const std::vector<ts::StereoCloudResult> results = [] {
    const Frames& f = rendered_frames();
    ts::SurfaceConfig config;
    ts::StereoCloud stereo(config.stereo_options(), f.geometry);
    std::vector<ts::StereoCloudResult> out;
    for (std::size_t i = 0; i < f.left.size(); ++i) out.push_back(stereo.compute(f.left[i], f.right[i]));
    return out;
  }();
  return results;
}

void BM_StereoBM(benchmark::State& state) {
  const Frames& f = rendered_frames();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  ts::SurfaceConfig config;
  ts::StereoCloud stereo(config.stereo_options(), f.geometry);
  std::size_t i = 0;
  std::vector<double> match;
  for (auto _ : state) {
    auto r = stereo.compute(f.left[i % f.left.size()], f.right[i % f.left.size()]);
    match.push_back(r.match_ms);
    benchmark::DoNotOptimize(r.cloud.points.data());
    ++i;
  }
  state.counters["match_ms"] = median(match);
  cv::setNumThreads(-1);
}
BENCHMARK(BM_StereoBM)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Stages after stereo on the real stereo clouds of rendered frames (one core), side by side. Arg: 0 the
// local water level (level.enabled) off, 1 the defaults, 2 the defaults before revision 11 (one
// epsilon everywhere, no hidden-base rule), 3 revision 11's defaults (no enclosure test), 4 revision
// 12's (no thinning of near points), 5 revision 13's (no upright points below the
// cut, no flank growth), 6 revision 15's (box tops from the cuboid, one mirror residual), 7 revision
// 16's (box bottoms at the plane, no mirror height floor, no colour growth), 8 revision
// 17's (no skirt test, no occluder boxes in the bridging), 9 revision 18's
// (no two-source mix in the mirror test, no wave-crest rule). 2-4 do not thin; 2-5 have neither of 5's
// stages; 2-6 have neither of 6's; 2-7 have none of 7's; 2-8 none of 8's; 2-9 not 9's.
void BM_PostStereo_RenderedCloud(benchmark::State& state) {
  const Frames& f = rendered_frames();
  const auto& stereo = stereo_results();
  ts::SurfaceConfig config;
  config.level.enabled = state.range(0) != 0;
  if (state.range(0) == 2) {
    config.above.near_epsilon_m = config.above.epsilon_m;
    config.objects.min_hidden_below = 0.0;
  }
  if (state.range(0) == 2 || state.range(0) == 3) config.enclosed.enabled = false;
  if (state.range(0) >= 2 && state.range(0) <= 4) config.above.thin_face_points = 0.0;
  if (state.range(0) >= 2 && state.range(0) <= 5) {
    config.upright.enabled = false;
    config.flanks.enabled = false;
  }
  if (state.range(0) >= 2 && state.range(0) <= 6) {
    config.boxes.top_from_members = false;
    config.reflections.mirror_colour_residual = config.reflections.max_colour_residual;
  }
  if (state.range(0) >= 2) {
    config.reflections.mix_test = false;
    config.boxes.crest_min_aspect = 0.0;
  }
  if (state.range(0) >= 2 && state.range(0) <= 8) {
    config.skirts.enabled = false;
    config.bridge.occluder_boxes = false;
  }
  if (state.range(0) >= 2 && state.range(0) <= 7) {
    config.boxes.bottom_at_water_level = false;
    config.reflections.min_mirror_height_fraction = 0.0;
    config.colour_growth.enabled = false;
  }
  ts::SurfaceDetector detector(config, f.geometry);
  std::map<std::string, std::vector<double>> t;
  std::size_t i = 0;
  long points = 0;
  for (auto _ : state) {
    const auto r = detector.detect_stereo_result(stereo[i % stereo.size()], f.imu[i % stereo.size()], f.left[i % stereo.size()]);
    record(t, r);
    points = r.input_points;
    benchmark::DoNotOptimize(r.obstacles.data());
    ++i;
  }
  report_stages(state, t);
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_PostStereo_RenderedCloud)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Arg(5)->Arg(6)->Arg(7)->Arg(8)->Arg(9)
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Stages after stereo on a ray-cast cloud with one point per pixel of 1278x958 and obstacles, plus a
// pier wall that puts a large share of the points above the water (worst case for the density grid).
void BM_PostStereo_RayCloud(benchmark::State& state) {
  namespace tt = ts::testing;
  tt::RayCamera cam;
  cam.width = 1278;
  cam.height = 958;
  cam.f = 933;
  cam.cx = 638.5;
  cam.cy = 478.5;
  tt::RayScene scene;
  scene.pitch_rad = 0.03;
  for (int k = 0; k < 6; ++k) {
    const double x = -6 + 2.4 * k, y = 5 + 2.5 * k;
    scene.boxes.push_back({{x, y, -0.2}, {x + 0.6, y + 0.6, 1.0}});
  }
  if (state.range(0)) scene.boxes.push_back({{-30, 14, -1}, {30, 16, 4}});  // a pier across the view
  tt::RayCloudOptions o;
  o.max_range_m = 60;  // everything the rays hit, the detector applies its own 20 m limit
  // Sky pixels give no points; add the remaining pixels as far background so the input has ~1.2 M points.
  const auto rc = tt::ray_cast(scene, cam, o);
  tidewatch::PointCloud cloud;
  cloud.points = rc.points;
  while (cloud.points.size() < static_cast<std::size_t>(cam.width) * cam.height) {
    cloud.points.emplace_back(0.0f, -5.0f, 80.0f);
  }
  ts::SurfaceDetector detector(ts::SurfaceConfig{},
                               ts::ideal_stereo_geometry({cam.width, cam.height}, cam.f, cam.cx, cam.cy, 0.2));
  std::map<std::string, std::vector<double>> t;
  long above = 0;
  for (auto _ : state) {
    const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{0.0, 0.03, 0.0});
    record(t, r);
    above = static_cast<long>(r.above_water.size());
    benchmark::DoNotOptimize(r.obstacles.data());
  }
  report_stages(state, t);
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["above_water"] = static_cast<double>(above);
}
BENCHMARK(BM_PostStereo_RayCloud)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole pipeline, StereoBM on both cores.
void BM_FullPipeline(benchmark::State& state) {
  const Frames& f = rendered_frames();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  ts::SurfaceDetector detector(ts::SurfaceConfig{}, f.geometry);
  std::map<std::string, std::vector<double>> t;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto r = detector.detect_stereo(f.left[i % f.left.size()], f.right[i % f.left.size()], f.imu[i % f.left.size()]);
    record(t, r);
    benchmark::DoNotOptimize(r.obstacles.data());
    ++i;
  }
  report_stages(state, t);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(i), benchmark::Counter::kIsRate);
  cv::setNumThreads(-1);
}
BENCHMARK(BM_FullPipeline)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole pipeline on both cores as a two-stage pipeline: StereoBM + reprojection of frame i+1 (one
// OpenCV thread, on a second thread) overlaps the stages after stereo of frame i (main thread). Latency
// is one frame longer; the rate is bounded by the slower stage (StereoBM on one core).
void BM_FullPipelineOverlapped(benchmark::State& state) {
  const Frames& f = rendered_frames();
  cv::setNumThreads(1);
  ts::SurfaceConfig config;
  ts::StereoCloud stereo(config.stereo_options(), f.geometry);
  ts::SurfaceDetector detector(config, f.geometry);
  const std::size_t n = f.left.size();
  std::size_t i = 0;
  auto next = std::async(std::launch::async, [&] { return stereo.compute(f.left[0], f.right[0]); });
  std::vector<double> post, stereo_ms;
  for (auto _ : state) {
    ts::StereoCloudResult current = next.get();
    const std::size_t j = (i + 1) % n;
    next = std::async(std::launch::async, [&, j] { return stereo.compute(f.left[j], f.right[j]); });
    const auto r = detector.detect_stereo_result(current, f.imu[i % n], f.left[i % n]);
    post.push_back(r.times.post_stereo_ms());
    stereo_ms.push_back(current.rectify_ms + current.match_ms + current.reproject_ms);
    benchmark::DoNotOptimize(r.obstacles.data());
    ++i;
  }
  next.get();
  state.counters["post_stereo_ms"] = median(post);
  state.counters["stereo_ms"] = median(stereo_ms);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(i), benchmark::Counter::kIsRate);
  cv::setNumThreads(-1);
}
BENCHMARK(BM_FullPipelineOverlapped)->Unit(benchmark::kMillisecond)->UseRealTime();

// The support-test sample's grouping by bearing (60000 points, the sample's size until revision 10;
// 30000 now; in cloud order, where neighbours mostly
// share a bin), on the same input:
//   - ts::bin_support_sample: four interleaved counting sorts, each destination's next cache line
//     prefetched;
//   - the same without the prefetch (as the library did before);
//   - one counting sort with one counter per bin, the obvious version.
// Arg 0: the buffers stay in cache between iterations. Arg 1: 32 MB are written between iterations
// (not timed), as in the detector, where the destination was last touched a frame ago.
struct BinningInput {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> tangents;
};
const BinningInput& binning_input() {
  static const BinningInput in = [] {
    BinningInput b;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> noise(-0.002f, 0.002f);
    // Rows of a 1278-wide image: the tangent sweeps across each row, forward range grows by row.
    for (int row = 0; b.points.size() < 60000; ++row) {
      const float forward = 2.0f + 0.4f * static_cast<float>(row);
      for (int col = 0; col < 1278 && b.points.size() < 60000; col += 21) {
        const float t = -0.8f + 1.6f * static_cast<float>(col) / 1278.0f + noise(rng);
        b.points.emplace_back(t * forward, forward, 0.01f * noise(rng));
        b.tangents.push_back(t);
      }
    }
    return b;
  }();
  return in;
}
// Evicts the caches between iterations when the benchmark's argument is 1.
void evict_if_cold(benchmark::State& state) {
  if (state.range(0) == 0) return;
  static std::vector<std::uint8_t> big(32u << 20);
  state.PauseTiming();
  for (std::size_t i = 0; i < big.size(); i += 64) big[i] = static_cast<std::uint8_t>(big[i] + 1);
  benchmark::DoNotOptimize(big.data());
  state.ResumeTiming();
}
void BM_SupportBinning_Interleaved(benchmark::State& state) {
  const BinningInput& in = binning_input();
  ts::SupportInput support;
  std::vector<Eigen::Vector3f> binned;
  std::vector<std::uint8_t> scratch;
  for (auto _ : state) {
    evict_if_cold(state);
    ts::bin_support_sample(in.points, in.tangents, 256, support, binned, scratch);
    benchmark::DoNotOptimize(binned.data());
  }
}
BENCHMARK(BM_SupportBinning_Interleaved)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(7)->ReportAggregatesOnly(true);
// The bins and their starts as ts::bin_support_sample makes them (the range of the tangents, 256 bins),
// for the two versions below.
void bin_starts(const BinningInput& in, std::size_t bins, ts::SupportInput& support, std::vector<std::uint8_t>& bin) {
  float tmin = std::numeric_limits<float>::infinity(), tmax = -tmin;
  for (const float t : in.tangents) tmin = std::min(tmin, t), tmax = std::max(tmax, t);
  support.bin_start.assign(bins + 1, 0);
  support.tangent_min = tmin;
  support.bin_width = std::max(1e-6f, (tmax - tmin) / static_cast<float>(bins)) * 1.0001f;
  support.bins_per_tangent = 1.0f / support.bin_width;
  bin.resize(in.points.size());
}
void BM_SupportBinning_InterleavedNoPrefetch(benchmark::State& state) {
  const BinningInput& in = binning_input();
  ts::SupportInput support;
  std::vector<Eigen::Vector3f> binned;
  std::vector<std::uint8_t> bin;
  constexpr std::size_t kBins = 256, kLanes = 4;
  for (auto _ : state) {
    evict_if_cold(state);
    bin_starts(in, kBins, support, bin);
    binned.resize(in.points.size());
    std::vector<std::array<std::uint32_t, kLanes>> next(kBins, std::array<std::uint32_t, kLanes>{});
    for (std::size_t i = 0; i < in.points.size(); ++i) {
      bin[i] = static_cast<std::uint8_t>(support.bin_of(in.tangents[i]));
      ++next[bin[i]][i % kLanes];
    }
    std::uint32_t start = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      support.bin_start[b] = start;
      for (std::size_t lane = 0; lane < kLanes; ++lane) {
        const std::uint32_t c = next[b][lane];
        next[b][lane] = start;
        start += c;
      }
    }
    support.bin_start[kBins] = start;
    for (std::size_t i = 0; i < in.points.size(); ++i) binned[next[bin[i]][i % kLanes]++] = in.points[i];
    benchmark::DoNotOptimize(binned.data());
  }
}
BENCHMARK(BM_SupportBinning_InterleavedNoPrefetch)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(7)->ReportAggregatesOnly(true);
void BM_SupportBinning_OneCounter(benchmark::State& state) {
  const BinningInput& in = binning_input();
  ts::SupportInput support;
  std::vector<Eigen::Vector3f> binned;
  std::vector<std::uint8_t> bin;
  constexpr std::size_t kBins = 256;
  for (auto _ : state) {
    evict_if_cold(state);
    bin_starts(in, kBins, support, bin);
    binned.resize(in.points.size());
    for (std::size_t i = 0; i < in.points.size(); ++i) {
      bin[i] = static_cast<std::uint8_t>(support.bin_of(in.tangents[i]));
      ++support.bin_start[bin[i] + 1u];
    }
    for (std::size_t b = 0; b < kBins; ++b) support.bin_start[b + 1] += support.bin_start[b];
    std::vector<std::uint32_t> fill(support.bin_start.begin(), support.bin_start.end() - 1);
    for (std::size_t i = 0; i < in.points.size(); ++i) binned[fill[bin[i]]++] = in.points[i];
    benchmark::DoNotOptimize(binned.data());
  }
}
BENCHMARK(BM_SupportBinning_OneCounter)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(7)->ReportAggregatesOnly(true);

}  // namespace

// The local water level's fit alone (water_level.hpp) on 60 000 plane-frame points in pixel order (rows of
// one forward distance, as the support sample of a stereo cloud), 90 % water within 0.3 m of the plane;
// reading all of them (level.max_points = 0, /0) and about 30 000 (the default, /1).
void BM_WaterLevelFit(benchmark::State& state) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.04f);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> pts;
  for (int row = 0; row < 240; ++row) {
    const float forward = 1.5f + 18.5f * static_cast<float>(row) / 240.0f;
    for (int col = 0; col < 250; ++col) {
      const float h = u01(rng) < 0.9f ? noise(rng) : 0.3f + u01(rng);
      pts.emplace_back(-5.0f + 0.04f * static_cast<float>(col), forward, h);
    }
  }
  ts::WaterLevelOptions options;
  if (state.range(0) == 0) options.max_points = 0;
  for (auto _ : state) {
    const auto r = ts::fit_water_level(pts, 20.0, options);
    benchmark::DoNotOptimize(r.c0);
  }
  state.counters["points"] = static_cast<double>(pts.size());
  const std::size_t step = options.max_points > 0 ? pts.size() / static_cast<std::size_t>(options.max_points) : 1;
  state.counters["read"] = static_cast<double>((pts.size() + step - 1) / step);
}
BENCHMARK(BM_WaterLevelFit)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
