// Judging an escape against ground-truth open water (free_space_eval.hpp), against direct pixel counts.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "tidewatch/underwater/free_space_eval.hpp"

namespace tidewatch::underwater {
namespace {

// Open water on the left 200 columns of a 640x360 frame, at half resolution (320x180) as a mask may come.
cv::Mat left_water() {
  cv::Mat m(180, 320, CV_8UC1, cv::Scalar(0));
  m.colRange(0, 100).setTo(255);
  return m;
}

TEST(FreeSpaceTruth, LargestDiskAndVisibility) {
  const auto t = make_free_space_truth(left_water(), {640, 360}, 20.0);
  EXPECT_EQ(t.open_water.size(), cv::Size(640, 360));
  EXPECT_NEAR(t.open_share, 200.0 / 640.0, 1e-9);
  // A band 200 px wide and 360 high, bounded by the image edges: the widest disk has radius ~100.
  EXPECT_NEAR(t.largest_open_disk_px, 100.0, 1.0);
  EXPECT_TRUE(t.visible);
  cv::Mat slit(360, 640, CV_8UC1, cv::Scalar(0));
  slit.colRange(300, 330).setTo(255);  // 30 px wide: no disk of radius 20 fits
  const auto s = make_free_space_truth(slit, {640, 360}, 20.0);
  EXPECT_LT(s.largest_open_disk_px, 20.0);
  EXPECT_FALSE(s.visible);
  EXPECT_THROW(make_free_space_truth(cv::Mat(), {640, 360}, 20.0), std::invalid_argument);
}

TEST(FreeSpaceJudge, FourOutcomesAgreeWithPixelCounts) {
  const auto t = make_free_space_truth(left_water(), {640, 360}, 20.0);
  // Wholly inside: the circle's pixels (drawn independently with cv::circle) are all water.
  auto j = judge_free_space(true, {100, 180}, 20.0, t);
  EXPECT_EQ(j.outcome, FreeSpaceOutcome::kEscapeInOpenWater);
  EXPECT_DOUBLE_EQ(j.circle_open_share, 1.0);
  cv::Mat drawn = cv::Mat::zeros(360, 640, CV_8UC1);
  cv::circle(drawn, {100, 180}, 20, cv::Scalar(255), -1);
  EXPECT_EQ(cv::countNonZero(drawn & ~t.open_water), 0);
  // Straddling the edge at x = 200: half the circle on the obstacle.
  j = judge_free_space(true, {200, 180}, 20.0, t);
  EXPECT_EQ(j.outcome, FreeSpaceOutcome::kEscapeOnObstacle);
  EXPECT_NEAR(j.circle_open_share, 0.5, 0.05);
  // One pixel over the edge is already on the obstacle.
  j = judge_free_space(true, {180.5, 180}, 20.0, t);
  EXPECT_EQ(j.outcome, FreeSpaceOutcome::kEscapeOnObstacle);
  j = judge_free_space(true, {179, 180}, 20.0, t);
  EXPECT_EQ(j.outcome, FreeSpaceOutcome::kEscapeInOpenWater);
  // Partly outside the image counts as not open water.
  j = judge_free_space(true, {5, 180}, 20.0, t);
  EXPECT_EQ(j.outcome, FreeSpaceOutcome::kEscapeOnObstacle);
  EXPECT_EQ(judge_free_space(false, {0, 0}, 20.0, t).outcome, FreeSpaceOutcome::kMissedOpenWater);
  cv::Mat none(360, 640, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(judge_free_space(false, {0, 0}, 20.0, make_free_space_truth(none, {640, 360}, 20.0)).outcome,
            FreeSpaceOutcome::kRefusedNoWater);
}

}  // namespace
}  // namespace tidewatch::underwater
