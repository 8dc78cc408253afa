// The pipeline on the real SUIM test photographs (../shared/data/suim-test): it must run on all of
// them; the share whose escape circle lies in open water (BW) is reported for each global-light rule.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>

#include "tidewatch/io/frame_source.hpp"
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

class SuimImages : public ::testing::TestWithParam<std::string> {};

TEST_P(SuimImages, RunsOnEveryImageAndReportsSafeEscapes) {
  if (!fs::exists(kSuim)) GTEST_SKIP() << "SUIM test data not found at " << kSuim << " (optional real data)";
  UnderwaterConfig cfg;
  cfg.udcp.global_light = GetParam();
  const auto images = io::list_images(kSuim + "/images");
  ASSERT_EQ(images.size(), 8u);
  int valid = 0, safe = 0, saturated_A = 0;
  for (const auto& path : images) {
    UnderwaterPipeline pipeline(cfg);  // independent photographs: no stable averaging across them
    const cv::Mat img = cv::imread(path);
    ASSERT_FALSE(img.empty()) << path;
    const auto r = pipeline.process(img);
    ASSERT_TRUE(r.processed) << path << ": " << r.failure;
    for (double t : r.control.thrusters.thrust) ASSERT_TRUE(std::isfinite(t));
    saturated_A += r.global_light.A[0] >= 250 || r.global_light.A[1] >= 250;
    const std::string mask_path = kSuim + "/masks/" + fs::path(path).stem().string() + ".bmp";
    const cv::Mat mask = cv::imread(mask_path, cv::IMREAD_COLOR);
    ASSERT_FALSE(mask.empty()) << mask_path;
    if (!r.valid_escape()) continue;
    ++valid;
    cv::Mat bw;
    cv::resize(open_water(mask), bw, r.depth.size(), 0, 0, cv::INTER_NEAREST);
    cv::Mat circle = cv::Mat::zeros(bw.size(), CV_8UC1);
    cv::circle(circle, r.control.escape_px, static_cast<int>(r.sizes.radius_px), cv::Scalar(255), -1);
    safe += cv::countNonZero(circle & ~bw) == 0;
  }
  std::printf("SUIM (%s A): %zu images, %d valid escapes, %d with the circle in open water (BW), %d with A saturated\n",
              GetParam().c_str(), images.size(), valid, safe, saturated_A);
  SUCCEED();
}

INSTANTIATE_TEST_SUITE_P(GlobalLight, SuimImages, ::testing::Values("brightest", "robust"));

}  // namespace
}  // namespace tidewatch::underwater
