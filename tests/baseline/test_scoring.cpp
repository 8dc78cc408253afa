// score_frame against a brute-force per-pixel reference on random masks and escape points.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <random>

#include "tidewatch/baseline/scoring.hpp"

namespace tidewatch::baseline {
namespace {

TEST(ScoreFrame, MatchesPerPixelReference) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 100; ++trial) {
    AvoidanceFrame f;
    f.size = cv::Size(64, 48);
    f.free_mask = cv::Mat(f.size, CV_8U, cv::Scalar(0));
    cv::Mat truth(f.size, CV_8U, cv::Scalar(0));
    std::uniform_int_distribution<int> ux(0, 63), uy(0, 47), ur(4, 30);
    cv::circle(f.free_mask, {ux(rng), uy(rng)}, ur(rng), cv::Scalar(255), cv::FILLED);
    cv::circle(truth, {ux(rng), uy(rng)}, ur(rng), cv::Scalar(255), cv::FILLED);
    if (trial % 10 == 0) truth.setTo(0);
    f.escape_found = trial % 3 != 0;
    f.escape_px = cv::Point2d(std::uniform_real_distribution<double>(0, 63)(rng),
                              std::uniform_real_distribution<double>(0, 47)(rng));
    f.radius_px = std::uniform_real_distribution<double>(1, 8)(rng);
    // Truth given at twice the size: nearest resize keeps every 2nd pixel.
    cv::Mat truth_big;
    cv::resize(truth, truth_big, {128, 96}, 0, 0, cv::INTER_NEAREST);
    const FrameScore s = score_frame(f, trial % 2 ? truth_big : truth);

    double tp = 0, fn = 0, fp = 0, tn = 0;
    bool circle_free = true;
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) {
        const bool t = truth.at<unsigned char>(y, x) != 0, m = f.free_mask.at<unsigned char>(y, x) != 0;
        tp += t && m;
        fn += t && !m;
        fp += !t && m;
        tn += !t && !m;
        const double dx = x - f.escape_px.x, dy = y - f.escape_px.y;
        if (dx * dx + dy * dy <= f.radius_px * f.radius_px && !t) circle_free = false;
      }
    }
    const double fr = tp + fn > 0 ? tp / (tp + fn) : 1.0, orr = tn + fp > 0 ? tn / (tn + fp) : 1.0;
    EXPECT_EQ(s.safe_escape, f.escape_found && circle_free) << "trial " << trial;
    EXPECT_EQ(s.escape_found, f.escape_found);
    EXPECT_DOUBLE_EQ(s.free_recall, fr);
    EXPECT_DOUBLE_EQ(s.obstacle_recall, orr);
    EXPECT_DOUBLE_EQ(s.balanced_accuracy, 0.5 * (fr + orr));
    EXPECT_DOUBLE_EQ(s.free_share_truth, (tp + fn) / (64.0 * 48.0));
    EXPECT_DOUBLE_EQ(s.free_share_said, (tp + fp) / (64.0 * 48.0));
  }
  AvoidanceFrame empty;
  EXPECT_THROW(score_frame(empty, cv::Mat(4, 4, CV_8U, cv::Scalar(0))), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::baseline
