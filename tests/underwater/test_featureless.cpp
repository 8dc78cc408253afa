// A frame without structure (one uniform mid-tone, with or without sensor noise) must not fly: any rule
// relative to the global light A sees it as open water, since A is then the frame's own colour. The
// default refuses it (neutral thrust); the paper preset, which has no such check, takes it for open water.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "scene_helpers.hpp"
#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::underwater {
namespace {

cv::Mat uniform_frame(cv::Scalar bgr, double noise_sigma, unsigned seed) {
  cv::Mat f(360, 640, CV_8UC3, bgr);
  if (noise_sigma > 0) {
    cv::Mat noise(f.size(), CV_16SC3);
    cv::theRNG().state = seed;
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(noise_sigma));
    cv::Mat wide;
    f.convertTo(wide, CV_16SC3);
    wide += noise;
    wide.convertTo(f, CV_8UC3);
  }
  return f;
}

struct Featureless {
  const char* name;
  cv::Scalar bgr;
  double noise;
};
class FeaturelessFrame : public ::testing::TestWithParam<Featureless> {};

TEST_P(FeaturelessFrame, DefaultGivesNeutralThrust) {
  UnderwaterPipeline pipeline(UnderwaterConfig{});
  const auto r = pipeline.process(uniform_frame(GetParam().bgr, GetParam().noise, 7));
  EXPECT_EQ(r.control.source, EscapeSource::kNeutral) << GetParam().name << ": " << to_string(r.control.source);
  EXPECT_FALSE(r.processed);
  EXPECT_NE(r.failure.find("featureless"), std::string::npos) << r.failure;
  EXPECT_EQ(r.control.thrusters.pwm_us, (std::vector<int>{1500, 1500, 1500}));
  EXPECT_DOUBLE_EQ(r.control.setpoints.surge, 0.0);
  EXPECT_LT(r.segmentation.contrast_N, 0.02) << "far below segmentation.min_contrast, not at its edge";
  std::printf("%s: N spread %.4f\n", GetParam().name, r.segmentation.contrast_N);
}

TEST_P(FeaturelessFrame, PaperPresetTakesItForOpenWater) {
  UnderwaterConfig cfg;
  ParamList list = describe(cfg);
  apply_preset(list, UnderwaterConfig::presets(), "paper");
  UnderwaterPipeline pipeline(cfg);
  const auto r = pipeline.process(uniform_frame(GetParam().bgr, GetParam().noise, 7));
  EXPECT_TRUE(r.valid_escape()) << GetParam().name << ": the paper's rule has no structure check";
  EXPECT_GT(r.control.setpoints.surge, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Tones, FeaturelessFrame,
                         ::testing::Values(Featureless{"grey", {128, 128, 128}, 0}, Featureless{"teal", {128, 128, 0}, 0},
                                           Featureless{"rock", {70, 90, 110}, 0}, Featureless{"noisy grey", {128, 128, 128}, 3},
                                           Featureless{"noisy teal", {140, 120, 20}, 3}));

TEST(FeaturelessFrame, AFrameWithStructureStillEscapes) {
  UnderwaterPipeline pipeline(UnderwaterConfig{});
  const auto r = pipeline.process(testing::hazy_scene({640, 360}, 12, 4));
  ASSERT_TRUE(r.processed) << r.failure;
  EXPECT_TRUE(r.valid_escape());
  EXPECT_GT(r.segmentation.contrast_N, 0.2);
}

}  // namespace
}  // namespace tidewatch::underwater
