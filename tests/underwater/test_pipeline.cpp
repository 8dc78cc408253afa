#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "reference/underwater_reference.hpp"
#include "scene_helpers.hpp"
#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::underwater {
namespace {

void expect_finite(const UnderwaterFrameResult& r) {
  for (double v : {r.control.errors.e_x, r.control.errors.e_y, r.control.errors.e_z, r.control.setpoints.surge,
                   r.control.setpoints.yaw, r.control.setpoints.heave, r.control.escape_px.x, r.control.escape_px.y}) {
    EXPECT_TRUE(std::isfinite(v));
  }
  for (double t : r.control.thrusters.thrust) EXPECT_TRUE(std::isfinite(t));
  if (!r.depth.empty()) {
    EXPECT_TRUE(cv::checkRange(r.depth));
  }
}

struct RefCase {
  int width, height;
  unsigned seed;
  std::string light;
};
class PipelineVsReference : public ::testing::TestWithParam<RefCase> {};

// The fast path (8-bit codes, van Herk, Meijster erosion) against the straightforward float OpenCV
// version: D within quantisation tolerance, masks nearly identical, same escape decision.
TEST_P(PipelineVsReference, OutputsAgreeWithinTolerance) {
  const auto c = GetParam();
  UnderwaterConfig cfg;
  cfg.frame.width_px = c.width;
  cfg.frame.height_px = c.height;
  cfg.udcp.global_light = c.light;
  // The reference is the paper's section II: the fixed fraction of A and the centre of mass.
  cfg.segmentation.rule = "fraction_of_A";
  cfg.roi.escape_point = "centroid";
  const cv::Mat img = testing::hazy_scene({c.width, c.height}, c.seed, 5);
  UnderwaterPipeline pipeline(cfg);
  const auto fast = pipeline.process(img);
  ASSERT_TRUE(fast.processed) << fast.failure;
  expect_finite(fast);
  if (c.light == "brightest") {
    const auto ref = reference::reference_pipeline(img, cfg);
    EXPECT_EQ(fast.global_light.A, ref.A);
    EXPECT_EQ(cv::countNonZero(fast.dark_channel != ref.dark), 0);
    cv::Mat diff;
    cv::absdiff(fast.depth, ref.depth, diff);
    double max_diff;
    cv::minMaxLoc(diff, nullptr, &max_diff);
    // Stated tolerance: code step/t_min/2 + two u8 depth steps (LUT rounding, fixed-point Gaussian).
    EXPECT_LT(max_diff, 0.035);
    EXPECT_LT(cv::mean(diff)[0], 0.01);
    const double n = static_cast<double>(img.total());
    EXPECT_LT(cv::countNonZero(fast.free_mask != ref.free_mask) / n, 0.005);
    EXPECT_LT(cv::countNonZero(fast.safe_mask != ref.safe_mask) / n, 0.01);
    EXPECT_EQ(fast.selected_roi >= 0, ref.selected >= 0);
    if (fast.selected_roi >= 0 && ref.selected >= 0) {
      const auto p = fast.rois[fast.selected_roi].centroid_px;
      EXPECT_LT(std::hypot(p.x - ref.escape.x, p.y - ref.escape.y), 3.0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Grid, PipelineVsReference,
                         ::testing::Values(RefCase{640, 360, 1, "brightest"}, RefCase{640, 360, 2, "brightest"},
                                           RefCase{320, 180, 3, "brightest"}, RefCase{1280, 720, 4, "brightest"},
                                           RefCase{640, 360, 5, "robust"}));

TEST(Pipeline, ResizesToWorkingResolution) {
  UnderwaterConfig cfg;
  UnderwaterPipeline pipeline(cfg);
  const auto r = pipeline.process(testing::hazy_scene({1280, 720}, 9, 3));
  ASSERT_TRUE(r.processed);
  EXPECT_EQ(r.depth.size(), cv::Size(640, 360));
  EXPECT_EQ(r.sizes.patch_px, 15);
  EXPECT_EQ(scaled_sizes(cfg, 1280).patch_px, 31);
  EXPECT_DOUBLE_EQ(scaled_sizes(cfg, 1280).radius_px, 40.0);
}

TEST(Pipeline, UnusableFramesGiveNeutralThrust) {
  UnderwaterConfig cfg;
  UnderwaterPipeline pipeline(cfg);
  const std::vector<std::pair<std::string, cv::Mat>> frames = {
      {"empty", cv::Mat()},
      {"black", cv::Mat(360, 640, CV_8UC3, cv::Scalar(0, 0, 0))},
      {"saturated", cv::Mat(360, 640, CV_8UC3, cv::Scalar(255, 255, 255))},
      {"grey", cv::Mat(360, 640, CV_8UC1, cv::Scalar(128))},
      {"A=0 in blue", cv::Mat(360, 640, CV_8UC3, cv::Scalar(0, 200, 200))},
  };
  for (const auto& [name, f] : frames) {
    const auto r = pipeline.process(f);
    EXPECT_FALSE(r.processed) << name;
    EXPECT_FALSE(r.failure.empty()) << name;
    EXPECT_EQ(r.control.source, EscapeSource::kNeutral) << name;
    EXPECT_EQ(r.control.thrusters.pwm_us, (std::vector<int>{1500, 1500, 1500})) << name;
    expect_finite(r);
  }
}

// check_frame stops scanning early; against a brute-force count over whole frames whose few non-black
// (non-saturated) pixels sit anywhere, also all in the last row, around the 99.5% limit.
TEST(Pipeline, CheckFrameMatchesBruteForceAroundTheLimit) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const bool black = trial % 2 == 0;
    cv::Mat f(60, 100, CV_8UC3, black ? cv::Scalar(1, 2, 0) : cv::Scalar(255, 254, 255));
    const int n = static_cast<int>(f.total());
    const int odd = std::uniform_int_distribution<int>(0, 2 * n / 200)(rng);  // 0 .. 1% of the pixels
    const bool last_row = trial % 4 < 2;
    for (int k = 0; k < odd; ++k) {
      const int i = last_row ? (n - 1 - k % f.cols) : std::uniform_int_distribution<int>(0, n - 1)(rng);
      f.at<cv::Vec3b>(i / f.cols, i % f.cols) = cv::Vec3b(120, 130, 140);
    }
    long dark = 0, saturated = 0;
    for (int y = 0; y < f.rows; ++y)
      for (int x = 0; x < f.cols; ++x) {
        const cv::Vec3b p = f.at<cv::Vec3b>(y, x);
        dark += std::max(p[0], p[1]) <= 2;
        saturated += std::min(p[0], p[1]) >= 254;
      }
    const std::string expected = dark >= 0.995 * n ? "all black frame" : saturated >= 0.995 * n ? "all saturated frame" : "";
    EXPECT_EQ(check_frame(f), expected) << "trial " << trial << ", " << odd << " odd pixels";
  }
}

TEST(Pipeline, NoFreeRegionEscapesUpward) {
  // Obstacles everywhere except one small window of water, smaller than the safety circle.
  cv::Mat img = testing::hazy_scene({640, 360}, 4, 0, 0.7, 0.7);
  const cv::Mat water = testing::hazy_scene({640, 360}, 4, 0, 12.0, 12.0);
  water(cv::Rect(300, 160, 24, 24)).copyTo(img(cv::Rect(300, 160, 24, 24)));
  // The paper: no RoI, so the upward fallback.
  UnderwaterConfig paper;
  ParamList list = describe(paper);
  apply_preset(list, UnderwaterConfig::presets(), "paper");
  UnderwaterPipeline pipeline(paper);
  const auto r = pipeline.process(img);
  ASSERT_TRUE(r.processed) << r.failure;
  EXPECT_EQ(r.selected_roi, -1);
  EXPECT_EQ(r.control.source, EscapeSource::kUpwardFallback);
  EXPECT_EQ(r.control.setpoints.surge, 0.0);
  EXPECT_GT(r.control.setpoints.heave, 0.0);
  expect_finite(r);
  // The default: a rock face filling 99.7 % of the view has hardly any structure once filtered, so it is
  // either refused (neutral) or falls back; never an escape, never forward.
  UnderwaterPipeline defaults(UnderwaterConfig{});
  const auto d = defaults.process(img);
  EXPECT_FALSE(d.valid_escape()) << d.failure;
  EXPECT_EQ(d.control.setpoints.surge, 0.0);
  expect_finite(d);
}

TEST(Pipeline, OpenWaterOnOneSideSteersThere) {
  UnderwaterConfig cfg;
  UnderwaterPipeline pipeline(cfg);
  cv::Mat img = testing::hazy_scene({640, 360}, 4, 0, 0.7, 0.7);
  const cv::Mat water = testing::hazy_scene({640, 360}, 5, 0, 12.0, 12.0);
  water(cv::Rect(400, 0, 240, 360)).copyTo(img(cv::Rect(400, 0, 240, 360)));
  const auto r = pipeline.process(img);
  ASSERT_TRUE(r.valid_escape());
  EXPECT_GT(r.control.escape_px.x, 400);
  EXPECT_GT(r.control.setpoints.yaw, 0.0);  // turn right
  EXPECT_GT(r.control.thrusters.thrust[0], r.control.thrusters.thrust[1]);
}

TEST(Pipeline, IlluminationChangeKeepsTheSegmentation) {
  UnderwaterConfig cfg;
  UnderwaterPipeline pipeline(cfg);
  const cv::Mat img = testing::hazy_scene({640, 360}, 12, 4);
  cv::Mat dim;
  img.convertTo(dim, -1, 0.55);
  const auto a = pipeline.process(img);
  const auto b = pipeline.process(dim);
  ASSERT_TRUE(a.processed && b.processed);
  EXPECT_LT(cv::countNonZero(a.free_mask != b.free_mask) / static_cast<double>(img.total()), 0.02);
}

TEST(Pipeline, RejectsInconsistentConfig) {
  UnderwaterConfig cfg;
  cfg.segmentation.free_fraction_of_A = 0.95;
  cfg.udcp.t_min = 0.1;
  EXPECT_THROW(UnderwaterPipeline{cfg}, ConfigError);
  UnderwaterConfig bad;
  bad.thrusters.allocation = {1, 2, 3, 4};
  EXPECT_THROW(UnderwaterPipeline{bad}, ConfigError);
}

}  // namespace
}  // namespace tidewatch::underwater
