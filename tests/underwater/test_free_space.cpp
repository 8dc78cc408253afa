// The free-space segmentation stage (free_space.hpp): the histogram, Otsu's split against a direct
// evaluation of the between-class variance, the split rule's floor and ceiling, the paper's fixed rule, and
// the structure check that refuses a featureless frame.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

#include "tidewatch/underwater/free_space.hpp"

namespace tidewatch::underwater {
namespace {

const double kScale = -std::log(0.1) / 255.0;  // depth code step at t_min = 0.1

TEST(FreeSpaceHistogram, CountsEveryValue) {
  std::mt19937 rng(3);
  cv::Mat img(37, 53, CV_8UC1);  // odd width: the tail of each row
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<uchar>(y, x) = static_cast<uchar>(rng() % 7 == 0 ? 200 : rng() % 256);
  const auto h = histogram_u8(img);
  std::array<long, 256> expected{};
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) ++expected[img.at<uchar>(y, x)];
  EXPECT_EQ(h, expected);
}

// Reference: for every t, the between-class variance from the two classes' values directly.
int otsu_reference(const std::array<long, 256>& h, const std::array<double, 256>& v) {
  double best = -1;
  int best_t = 0;
  for (int t = 1; t < 256; ++t) {
    double n0 = 0, n1 = 0, s0 = 0, s1 = 0;
    for (int b = 0; b < 256; ++b) (b < t ? n0 : n1) += h[b], (b < t ? s0 : s1) += h[b] * v[b];
    if (n0 == 0 || n1 == 0) continue;
    const double m0 = s0 / n0, m1 = s1 / n1, m = (s0 + s1) / (n0 + n1);
    const double between = n0 * (m0 - m) * (m0 - m) + n1 * (m1 - m) * (m1 - m);
    if (between > best * (1 + 1e-12)) best = between, best_t = t;
  }
  return best_t;
}

TEST(FreeSpaceOtsu, MatchesTheDirectBetweenClassVariance) {
  std::mt19937 rng(11);
  std::array<double, 256> linear{}, fraction{};
  for (int b = 0; b < 256; ++b) linear[b] = b, fraction[b] = 1.0 - std::exp(-b * kScale);
  for (int trial = 0; trial < 60; ++trial) {
    std::array<long, 256> h{};
    const int modes = 1 + trial % 3;
    for (int m = 0; m < modes; ++m) {
      const int centre = static_cast<int>(rng() % 256), spread = 2 + static_cast<int>(rng() % 30);
      const int n = 100 + static_cast<int>(rng() % 5000);
      std::normal_distribution<double> d(centre, spread);
      for (int i = 0; i < n; ++i) ++h[static_cast<std::size_t>(std::clamp(static_cast<int>(std::lround(d(rng))), 0, 255))];
    }
    for (const auto* v : {&linear, &fraction}) EXPECT_EQ(otsu_level(h, *v), otsu_reference(h, *v)) << "trial " << trial;
  }
  std::array<long, 256> single{};
  single[40] = 1000;
  EXPECT_EQ(otsu_level(single, linear), 0);
}

// A depth code image: a share `water` of the pixels at N = n_water, the rest at N = n_obstacle.
cv::Mat two_level_code(double water, double n_water, double n_obstacle) {
  const auto code = [](double n) { return static_cast<uchar>(std::lround(-std::log(1.0 - n) / kScale)); };
  cv::Mat img(100, 100, CV_8UC1, cv::Scalar(code(n_obstacle)));
  img.rowRange(0, static_cast<int>(std::lround(water * 100))).setTo(code(n_water));
  return img;
}

TEST(FreeSpaceRule, SplitSeparatesWaterFromObstaclesBelowTheFixedFraction) {
  SegmentationOptions split;  // defaults: split within [split_floor, free_fraction_of_A]
  SegmentationOptions fixed;
  fixed.rule = "fraction_of_A";
  // Water at N = 0.7 (a photograph whose A came from something brighter than the water), rocks at 0.3.
  const cv::Mat img = two_level_code(0.4, 0.7, 0.3);
  const auto a = decide_free_space(img, kScale, split);
  ASSERT_TRUE(a.trusted) << a.reason;
  EXPECT_GT(a.threshold_N, 0.3);
  EXPECT_LE(a.threshold_N, 0.7);
  cv::Mat free_mask = img >= a.level;
  EXPECT_EQ(cv::countNonZero(free_mask), 40 * 100);
  const auto b = decide_free_space(img, kScale, fixed);
  EXPECT_DOUBLE_EQ(b.threshold_N, 0.8);
  EXPECT_EQ(cv::countNonZero(img >= b.level), 0);  // the fixed rule finds no water
}

TEST(FreeSpaceRule, FloorAndCeilingBoundTheSplit) {
  SegmentationOptions o;
  // Both classes dark (N 0.1 and 0.35): the split lies between them, below the floor, so the floor holds.
  auto r = decide_free_space(two_level_code(0.5, 0.35, 0.1), kScale, o);
  ASSERT_TRUE(r.trusted);
  EXPECT_LT(r.split_N, o.split_floor);
  EXPECT_DOUBLE_EQ(r.threshold_N, o.split_floor);
  // Both classes bright (0.85 and 0.9, the largest N at t_min 0.1): the split lies above k, so k holds.
  r = decide_free_space(two_level_code(0.5, 0.9, 0.85), kScale, o);
  ASSERT_TRUE(r.trusted);
  EXPECT_GT(r.split_N, o.free_fraction_of_A);
  EXPECT_DOUBLE_EQ(r.threshold_N, o.free_fraction_of_A);
}

TEST(FreeSpaceRule, FixedRuleLevelIsThePapersThreshold) {
  SegmentationOptions o;
  o.rule = "fraction_of_A";
  for (double k : {0.3, 0.6, 0.8, 0.85}) {
    o.free_fraction_of_A = k;
    const auto r = decide_free_space(two_level_code(0.5, 0.9, 0.2), kScale, o);
    // Free where D = code * scale >= -log(1 - k), i.e. the smallest such code.
    int expected = 0;
    while (expected * kScale < -std::log(1.0 - k) - 1e-12) ++expected;
    EXPECT_EQ(r.level, expected) << k;
  }
}

TEST(FreeSpaceRule, FeaturelessCodeIsNotTrusted) {
  SegmentationOptions o;
  std::mt19937 rng(5);
  cv::Mat flat(90, 160, CV_8UC1, cv::Scalar(255));
  auto r = decide_free_space(flat, kScale, o);
  EXPECT_FALSE(r.trusted);
  EXPECT_NE(r.reason.find("featureless"), std::string::npos) << r.reason;
  EXPECT_NEAR(r.contrast_N, 0.0, 1e-12);
  // A little noise is still featureless; a real split (water and rock) is not.
  for (int y = 0; y < flat.rows; ++y)
    for (int x = 0; x < flat.cols; ++x) flat.at<uchar>(y, x) = static_cast<uchar>(250 + rng() % 6);
  EXPECT_FALSE(decide_free_space(flat, kScale, o).trusted);
  EXPECT_TRUE(decide_free_space(two_level_code(0.5, 0.9, 0.6), kScale, o).trusted);
  o.min_contrast = 0;  // the paper: never refused
  EXPECT_TRUE(decide_free_space(flat, kScale, o).trusted);
}

}  // namespace
}  // namespace tidewatch::underwater
