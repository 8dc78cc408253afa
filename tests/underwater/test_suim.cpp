// The pipeline on the real SUIM test photographs (../shared/data/suim-test): it must run on all of them,
// and the default must not do worse there than the paper preset, judged as `tidewatch eval-free-space`
// judges it (an escape is in open water when its whole safety circle lies in BW pixels).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>

#include "tidewatch/io/frame_source.hpp"
#include "tidewatch/underwater/free_space_eval.hpp"
#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::underwater {
namespace {
namespace fs = std::filesystem;

const std::string kSuim = std::string(TIDEWATCH_SOURCE_DIR) + "/../shared/data/suim-test";

/// SUIM masks: each channel thresholded at 128; (R,G,B) = 000 is BW, background water.
cv::Mat open_water(const cv::Mat& mask_bgr) {
  cv::Mat out(mask_bgr.size(), CV_8UC1);
  for (int y = 0; y < mask_bgr.rows; ++y)
    for (int x = 0; x < mask_bgr.cols; ++x) {
      const cv::Vec3b p = mask_bgr.at<cv::Vec3b>(y, x);
      out.at<uchar>(y, x) = (p[0] < 128 && p[1] < 128 && p[2] < 128) ? 255 : 0;
    }
  return out;
}

struct SuimCounts {
  int images = 0, visible = 0, in_open_water = 0, on_obstacle = 0, missed = 0, refused = 0, saturated_A = 0;
};

SuimCounts run_suim(const std::string& preset) {
  UnderwaterConfig cfg;
  ParamList list = describe(cfg);
  apply_preset(list, UnderwaterConfig::presets(), preset);
  SuimCounts c;
  for (const auto& path : io::list_images(kSuim + "/images")) {
    UnderwaterPipeline pipeline(cfg);  // independent photographs: no stable averaging across them
    const cv::Mat img = cv::imread(path);
    EXPECT_FALSE(img.empty()) << path;
    const auto r = pipeline.process(img);
    EXPECT_TRUE(r.processed) << path << ": " << r.failure;
    for (double t : r.control.thrusters.thrust) EXPECT_TRUE(std::isfinite(t));
    c.saturated_A += r.global_light.A[0] >= 250 || r.global_light.A[1] >= 250;
    const std::string mask_path = kSuim + "/masks/" + fs::path(path).stem().string() + ".bmp";
    const cv::Mat mask = cv::imread(mask_path, cv::IMREAD_COLOR);
    EXPECT_FALSE(mask.empty()) << mask_path;
    if (mask.empty()) continue;
    const auto truth = make_free_space_truth(open_water(mask), r.bgr.size(), r.sizes.radius_px);
    const auto j = judge_free_space(r.valid_escape(), r.control.escape_px, r.sizes.radius_px, truth);
    ++c.images;
    c.visible += truth.visible;
    c.in_open_water += j.outcome == FreeSpaceOutcome::kEscapeInOpenWater;
    c.on_obstacle += j.outcome == FreeSpaceOutcome::kEscapeOnObstacle;
    c.missed += j.outcome == FreeSpaceOutcome::kMissedOpenWater;
    c.refused += j.outcome == FreeSpaceOutcome::kRefusedNoWater;
  }
  std::printf("SUIM, preset %s: %d images, %d with open water visible: %d escapes in open water, %d on an obstacle, "
              "%d missed, %d refused without water; A saturated on %d\n",
              preset.c_str(), c.images, c.visible, c.in_open_water, c.on_obstacle, c.missed, c.refused, c.saturated_A);
  return c;
}

TEST(SuimImages, DefaultDoesNotDoWorseThanThePaperPreset) {
  if (!fs::exists(kSuim)) GTEST_SKIP() << "SUIM test data not found at " << kSuim << " (optional real data)";
  ASSERT_EQ(io::list_images(kSuim + "/images").size(), 8u);
  const SuimCounts paper = run_suim("paper");
  const SuimCounts ours = run_suim("default");
  ASSERT_EQ(paper.images, 8);
  EXPECT_GE(ours.in_open_water, paper.in_open_water);
  EXPECT_LE(ours.on_obstacle, paper.on_obstacle);
  EXPECT_EQ(ours.saturated_A, 0);
}

}  // namespace
}  // namespace tidewatch::underwater
