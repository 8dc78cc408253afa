// Paper-000 pipeline: the fast path against the straightforward OpenCV version (float arithmetic,
// cv::erode with rectangle and disk elements, cv::log), per stage and end to end, single-threaded,
// at 640x360 and 1280x720, in one run. Before timing, outputs are checked equal within the stated
// tolerance. After timing, a table of medians and ratios is printed.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "reference/underwater_reference.hpp"
#include "tidewatch/image/disk_erosion.hpp"
#include "tidewatch/image/gaussian_u8.hpp"
#include "tidewatch/image/median5_u8.hpp"
#include "tidewatch/image/min_filter.hpp"
#include "tidewatch/underwater/pipeline.hpp"
#include "underwater/scene_helpers.hpp"

namespace {
using namespace tidewatch;

const cv::Size kSizes[] = {{640, 360}, {1280, 720}};

const cv::Mat& frame_for(int w) {
  static std::map<int, cv::Mat> cache;
  auto& m = cache[w];
  if (m.empty()) m = testing::hazy_scene(w == 640 ? kSizes[0] : kSizes[1], 3, 6);
  return m;
}

// The paper preset (section II as published): what the straightforward version implements.
underwater::UnderwaterConfig config_for(int w, const std::string& preset = "paper") {
  underwater::UnderwaterConfig c;
  ParamList list = describe(c);
  apply_preset(list, underwater::UnderwaterConfig::presets(), preset);
  c.frame.width_px = w;
  c.frame.height_px = w * 9 / 16;
  return c;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Cold caches: 64 MB written between frames (untimed), as a frame meets the caches in `tidewatch
// compare` after the baseline's frame, or on a robot after decoding and other work.
void evict_caches() {
  static std::vector<unsigned char> junk(64u << 20);
  static unsigned char v = 0;
  ++v;
  for (std::size_t i = 0; i < junk.size(); i += 64) junk[i] = v;
  benchmark::DoNotOptimize(junk.data());
  benchmark::ClobberMemory();
}

// The default pipeline frame after frame, with per-stage medians (the pipeline's own stage clock, ms) as
// counters; `cold`: caches evicted before each frame.
void run_fast_pipeline(benchmark::State& st, bool cold) {
  const int w = static_cast<int>(st.range(0));
  underwater::UnderwaterPipeline p(config_for(w));
  underwater::UnderwaterFrameResult r;  // reused, as a video loop does
  const cv::Mat& f = frame_for(w);
  std::map<std::string, std::vector<double>> stage;
  for (auto _ : st) {
    if (cold) {
      st.PauseTiming();
      evict_caches();
      st.ResumeTiming();
    }
    p.process(f, r);
    stage["copy_ms"].push_back(r.times.resize_ms);
    stage["total_ms"].push_back(r.times.total_ms);
    stage["dark_ms"].push_back(r.times.dark_channel_ms);
    stage["A_ms"].push_back(r.times.global_light_ms);
    stage["depth_ms"].push_back(r.times.depth_ms);
    stage["filter_ms"].push_back(r.times.filter_ms);
    stage["erosion_ms"].push_back(r.times.erosion_ms);
    stage["rois_ms"].push_back(r.times.rois_ms);
    stage["escape_ms"].push_back(r.times.escape_ms);
  }
  for (auto& [name, v] : stage) st.counters[name] = median_of(v);
}
void BM_Pipeline_Fast(benchmark::State& st) { run_fast_pipeline(st, false); }
// The defaults (adaptive split, escape point in the RoI, structure check, robust A) beside the paper
// preset above, and the guided filter, which is an option.
void run_default_pipeline(benchmark::State& st, const std::string& key, const std::string& value) {
  const int w = static_cast<int>(st.range(0));
  auto c = config_for(w, "default");
  ParamList list = describe(c);
  if (!key.empty()) list.set(key, value);
  underwater::UnderwaterPipeline p(c);
  underwater::UnderwaterFrameResult r;
  const cv::Mat& f = frame_for(w);
  std::vector<double> filter_ms, segmentation_ms;
  for (auto _ : st) {
    p.process(f, r);
    filter_ms.push_back(r.times.filter_ms);
    segmentation_ms.push_back(r.times.segmentation_ms);
  }
  st.counters["filter_ms"] = median_of(filter_ms);
  st.counters["segmentation_ms"] = median_of(segmentation_ms);
}
void BM_Pipeline_Default(benchmark::State& st) { run_default_pipeline(st, "", ""); }
void BM_Pipeline_DefaultGuided(benchmark::State& st) { run_default_pipeline(st, "filter.refine", "guided"); }

void BM_Pipeline_FastCold(benchmark::State& st) { run_fast_pipeline(st, true); }
// frame.analysis_step = 2 / 4: the stages after the patch minimum on every 2nd / 4th pixel.
void run_pipeline_with_step(benchmark::State& st, int analysis_step) {
  const int w = static_cast<int>(st.range(0));
  auto c = config_for(w);
  c.frame.analysis_step = analysis_step;
  underwater::UnderwaterPipeline p(c);
  underwater::UnderwaterFrameResult r;
  const cv::Mat& f = frame_for(w);
  for (auto _ : st) p.process(f, r);
}
void BM_Pipeline_FastStep2(benchmark::State& st) { run_pipeline_with_step(st, 2); }
void BM_Pipeline_FastStep4(benchmark::State& st) { run_pipeline_with_step(st, 4); }
void BM_Pipeline_OpenCVCold(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const auto c = config_for(w);
  const cv::Mat& f = frame_for(w);
  for (auto _ : st) {
    st.PauseTiming();
    evict_caches();
    st.ResumeTiming();
    benchmark::DoNotOptimize(reference::reference_pipeline(f, c));
  }
}
void BM_Pipeline_OpenCV(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const auto c = config_for(w);
  const cv::Mat& f = frame_for(w);
  for (auto _ : st) benchmark::DoNotOptimize(reference::reference_pipeline(f, c));
}

using PatchMinFn = void (*)(const cv::Mat&, cv::Mat&, int, image::MinFilterBuffers*);
void run_patch_min(benchmark::State& st, PatchMinFn filter) {
  const int w = static_cast<int>(st.range(0)), k = static_cast<int>(st.range(1));
  cv::Mat src, dst;
  underwater::min_green_blue(frame_for(w), src);
  image::MinFilterBuffers buffers;
  for (auto _ : st) filter(src, dst, k, &buffers);
}
// The library's patch minimum: van Herk down the columns, doubling along the rows up to k = 31.
void BM_PatchMin_Ours(benchmark::State& st) { run_patch_min(st, image::min_filter_square); }
// Van Herk on both axes (the horizontal pass on the transpose): what min_filter_square did before the
// doubling pass, and still does above k = 31.
void BM_PatchMin_VanHerkTransposed(benchmark::State& st) { run_patch_min(st, image::min_filter_square_transposed); }
void BM_PatchMin_CvErode(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), k = static_cast<int>(st.range(1));
  cv::Mat src, dst;
  underwater::min_green_blue(frame_for(w), src);
  const cv::Mat el = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
  for (auto _ : st) cv::erode(src, dst, el);
}

cv::Mat free_mask_for(int w) {
  underwater::UnderwaterPipeline p(config_for(w));
  return p.process(frame_for(w)).free_mask;
}
void BM_DiskErosion_Meijster(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const double r = static_cast<double>(st.range(1));
  const cv::Mat m = free_mask_for(w);
  cv::Mat out;
  for (auto _ : st) image::erode_disk(m, out, r);
}
void BM_DiskErosion_CvErode(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const double r = static_cast<double>(st.range(1));
  const cv::Mat m = free_mask_for(w);
  const cv::Mat el = reference::disk_element(r);
  cv::Mat out;
  for (auto _ : st) cv::erode(m, out, el, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
}

// Step 5 on the patch-minimum output: median 5x5 and Gaussian of the patch size, on 8-bit codes with a
// depth table (fast) and on float D (straightforward).
void BM_Filter_Code(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const int g = 15 * w / 640 | 1;
  const auto t = underwater::make_udcp_tables(cv::Vec3f(190, 160, 60), 0.1);
  cv::Mat code, pc, med, d8, sm, depth;
  image::GaussianBuffers gb;
  image::Median5Buffers mb;
  underwater::normalised_code(frame_for(w), t, code);
  image::min_filter_square(code, pc, g);
  const cv::Mat lut(1, 256, CV_8UC1, const_cast<uchar*>(t.depth_u8.data()));
  for (auto _ : st) {
    image::median_5x5_u8(pc, med, &mb);
    cv::LUT(med, lut, d8);
    image::gaussian_blur_u8(d8, sm, g, &gb);
    sm.convertTo(depth, CV_32F, t.depth_scale);
  }
}
// The patch-minimum code of the test frame (A = (190, 160, 60), t_min 0.1), the input of step 5.
const cv::Mat& patch_code_for(int w) {
  static std::map<int, cv::Mat> cache;
  cv::Mat& pc = cache[w];
  if (pc.empty()) {
    const auto t = underwater::make_udcp_tables(cv::Vec3f(190, 160, 60), 0.1);
    cv::Mat code;
    underwater::normalised_code(frame_for(w), t, code);
    image::min_filter_square(code, pc, 15 * w / 640 | 1);
  }
  return pc;
}
// The 8-bit Gaussian of the patch size: this project's fixed-point one (image/gaussian_u8) against
// cv::GaussianBlur on the same 8-bit depth code, both single-threaded.
void BM_Gaussian_Q8(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const cv::Mat& pc = patch_code_for(w);
  cv::Mat out;
  image::GaussianBuffers gb;
  for (auto _ : st) image::gaussian_blur_u8(pc, out, 15 * w / 640 | 1, &gb);
}
// The 5x5 median on the 8-bit code: this project's comparator network (image/median5_u8, same output)
// against cv::medianBlur.
void BM_Median_Network(benchmark::State& st) {
  const cv::Mat& pc = patch_code_for(static_cast<int>(st.range(0)));
  cv::Mat out;
  image::Median5Buffers mb;
  for (auto _ : st) image::median_5x5_u8(pc, out, &mb);
}
void BM_Median_CvMedianBlur(benchmark::State& st) {
  const cv::Mat& pc = patch_code_for(static_cast<int>(st.range(0)));
  cv::Mat out;
  for (auto _ : st) cv::medianBlur(pc, out, 5);
}
void BM_Gaussian_CvGaussianBlur(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const int g = 15 * w / 640 | 1;
  const cv::Mat& pc = patch_code_for(w);
  cv::Mat out;
  for (auto _ : st) cv::GaussianBlur(pc, out, cv::Size(g, g), 0, 0);
}
void BM_Filter_Float(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const int g = 15 * w / 640 | 1;
  const auto t = underwater::make_udcp_tables(cv::Vec3f(190, 160, 60), 0.1);
  cv::Mat code, pc, d, med, depth;
  underwater::normalised_code(frame_for(w), t, code);
  image::min_filter_square(code, pc, g);
  underwater::transmission_from_code(pc, t, d);
  cv::log(d, d);
  d = -d;
  for (auto _ : st) {
    cv::medianBlur(d, med, 5);
    cv::GaussianBlur(med, depth, cv::Size(g, g), 0, 0);
  }
}

void BM_Depth_Lut(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const cv::Mat& f = frame_for(w);
  const auto t = underwater::make_udcp_tables(cv::Vec3f(190, 160, 60), 0.1);
  cv::Mat code, pc;
  for (auto _ : st) {
    underwater::normalised_code(f, t, code);
    image::min_filter_square(code, pc, 15 * w / 640 | 1);
  }
}
void BM_Depth_FloatLog(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0));
  const cv::Mat& f = frame_for(w);
  const int k = 15 * w / 640 | 1;
  const cv::Mat el = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
  std::vector<cv::Mat> ch;
  cv::Mat g, b, n, t, d;
  for (auto _ : st) {
    cv::split(f, ch);
    ch[1].convertTo(g, CV_32F, 1.0 / 160);
    ch[0].convertTo(b, CV_32F, 1.0 / 190);
    cv::erode(cv::min(g, b), n, el);
    t = cv::max(1.0 - n, 0.1);
    cv::log(t, d);
    d = -d;
  }
}

void Args(benchmark::internal::Benchmark* b) {
  for (int w : {640, 1280}) b->Arg(w);
  b->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);
}
void ArgsK(benchmark::internal::Benchmark* b) {
  for (int w : {640, 1280})
    for (int k : {15, 31, 61}) b->Args({w, k});
  b->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);
}
void ArgsR(benchmark::internal::Benchmark* b) {
  for (int w : {640, 1280})
    for (int r : {10, 20, 40}) b->Args({w, r});
  b->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);
}
BENCHMARK(BM_Pipeline_Fast)->Apply(Args);
BENCHMARK(BM_Pipeline_Default)->Apply(Args);
BENCHMARK(BM_Pipeline_DefaultGuided)->Apply(Args);
BENCHMARK(BM_Pipeline_FastStep2)->Apply(Args);
BENCHMARK(BM_Pipeline_FastStep4)->Apply(Args);
BENCHMARK(BM_Pipeline_OpenCV)->Apply(Args);
BENCHMARK(BM_Pipeline_FastCold)->Apply(Args);
BENCHMARK(BM_Pipeline_OpenCVCold)->Apply(Args);
BENCHMARK(BM_PatchMin_Ours)->Apply(ArgsK);
BENCHMARK(BM_PatchMin_VanHerkTransposed)->Apply(ArgsK);
BENCHMARK(BM_PatchMin_CvErode)->Apply(ArgsK);
BENCHMARK(BM_DiskErosion_Meijster)->Apply(ArgsR);
BENCHMARK(BM_DiskErosion_CvErode)->Apply(ArgsR);
BENCHMARK(BM_Filter_Code)->Apply(Args);
BENCHMARK(BM_Filter_Float)->Apply(Args);
BENCHMARK(BM_Gaussian_Q8)->Apply(Args);
BENCHMARK(BM_Median_Network)->Apply(Args);
BENCHMARK(BM_Median_CvMedianBlur)->Apply(Args);
BENCHMARK(BM_Gaussian_CvGaussianBlur)->Apply(Args);
BENCHMARK(BM_Depth_Lut)->Apply(Args);
BENCHMARK(BM_Depth_FloatLog)->Apply(Args);

// Captures medians for the ratio table.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> median_ms;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.aggregate_name == "median") median_ms[r.run_name.str()] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

bool check_outputs() {
  bool ok = true;
  for (const auto& s : kSizes) {
    const auto c = config_for(s.width);
    underwater::UnderwaterPipeline p(c);
    const auto fast = p.process(frame_for(s.width));
    const auto ref = reference::reference_pipeline(frame_for(s.width), c);
    cv::Mat diff;
    cv::absdiff(fast.depth, ref.depth, diff);
    double max_d;
    cv::minMaxLoc(diff, nullptr, &max_d);
    const double n = static_cast<double>(fast.depth.total());
    const double free_dis = cv::countNonZero(fast.free_mask != ref.free_mask) / n;
    const double safe_dis = cv::countNonZero(fast.safe_mask != ref.safe_mask) / n;
    const bool same = max_d < 0.035 && free_dis < 0.005 && safe_dis < 0.01 && (fast.selected_roi >= 0) == (ref.selected >= 0);
    std::printf("check %dx%d: max|dD| = %.4f (tol 0.035), mean|dD| = %.4f, free-mask disagreement %.4f%% (tol 0.5%%), "
                "safe-mask %.4f%% (tol 1%%), escape %s / %s -> %s\n",
                s.width, s.height, max_d, cv::mean(diff)[0], 100 * free_dis, 100 * safe_dis,
                fast.selected_roi >= 0 ? "roi" : "none", ref.selected >= 0 ? "roi" : "none", same ? "EQUAL" : "DIFFERENT");
    ok = ok && same;
  }
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the targets are stated
  benchmark::Initialize(&argc, argv);
  const bool equal = check_outputs();
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n| stage @ size | fast (ms, median) | OpenCV straightforward (ms, median) | speed-up |\n|---|---|---|---|\n");
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"BM_Pipeline_Fast", "BM_Pipeline_OpenCV"},
      {"BM_Pipeline_FastStep2", "BM_Pipeline_OpenCV"},
      {"BM_Pipeline_FastStep4", "BM_Pipeline_OpenCV"},
      {"BM_Pipeline_FastCold", "BM_Pipeline_OpenCVCold"},
      {"BM_PatchMin_Ours", "BM_PatchMin_CvErode"},
      {"BM_DiskErosion_Meijster", "BM_DiskErosion_CvErode"},
      {"BM_Depth_Lut", "BM_Depth_FloatLog"},
      {"BM_Filter_Code", "BM_Filter_Float"},
      {"BM_Gaussian_Q8", "BM_Gaussian_CvGaussianBlur"},
      {"BM_Median_Network", "BM_Median_CvMedianBlur"}};
  for (const auto& [fast, slow] : pairs) {
    for (const auto& [name, ms] : reporter.median_ms) {
      if (name.rfind(fast + "/", 0) != 0) continue;
      const std::string args = name.substr(fast.size());  // "/640/repeats:7" etc.
      const auto jt = reporter.median_ms.find(slow + args);
      if (jt == reporter.median_ms.end()) continue;
      std::printf("| %s%s | %.3f | %.3f | %.1fx |\n", fast.c_str() + 3, args.c_str(), ms, jt->second, jt->second / ms);
    }
  }
  // The defaults and the options beside the paper preset (BM_Pipeline_Fast), same frame, same run.
  std::printf("\n| pipeline @ size | ms (median) | paper preset (ms, median) | ratio to the paper preset |\n|---|---|---|---|\n");
  for (const std::string variant : {"BM_Pipeline_Default", "BM_Pipeline_DefaultGuided"}) {
    for (const auto& [name, ms] : reporter.median_ms) {
      if (name.rfind(variant + "/", 0) != 0) continue;
      const auto jt = reporter.median_ms.find("BM_Pipeline_Fast" + name.substr(variant.size()));
      if (jt == reporter.median_ms.end()) continue;
      std::printf("| %s | %.3f | %.3f | %.2fx |\n", name.c_str() + 3, ms, jt->second, ms / jt->second);
    }
  }
  // The patch minimum's two horizontal passes, side by side (the same exact result).
  std::printf("\n| patch min @ size/k | doubling along rows (ms, median) | van Herk on the transpose (ms, median) | ratio |\n|---|---|---|---|\n");
  for (const auto& [name, ms] : reporter.median_ms) {
    const std::string ours = "BM_PatchMin_Ours";
    if (name.rfind(ours + "/", 0) != 0) continue;
    const auto jt = reporter.median_ms.find("BM_PatchMin_VanHerkTransposed" + name.substr(ours.size()));
    if (jt == reporter.median_ms.end()) continue;
    std::printf("| %s | %.3f | %.3f | %.2fx |\n", name.c_str() + ours.size(), ms, jt->second, jt->second / ms);
  }
  benchmark::Shutdown();
  return equal ? 0 : 1;
}
