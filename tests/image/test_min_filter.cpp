#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <random>

#include "tidewatch/image/min_filter.hpp"

namespace tidewatch::image {
namespace {

// Slow, obviously correct: scan the window, skipping pixels outside the image.
cv::Mat brute_force_min(const cv::Mat& src, int k) {
  cv::Mat out(src.size(), CV_8UC1);
  const int h = k / 2;
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x) {
      int m = 255;
      for (int dy = -h; dy <= h; ++dy)
        for (int dx = -h; dx <= h; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (yy >= 0 && yy < src.rows && xx >= 0 && xx < src.cols) m = std::min<int>(m, src.at<uchar>(yy, xx));
        }
      out.at<uchar>(y, x) = static_cast<uchar>(m);
    }
  return out;
}

struct MinCase {
  int rows, cols, k;
};

class MinFilterGrid : public ::testing::TestWithParam<MinCase> {};

TEST_P(MinFilterGrid, MatchesBruteForce) {
  const auto c = GetParam();
  std::mt19937 rng(1234 + c.rows * 7 + c.cols * 13 + c.k);
  cv::Mat src(c.rows, c.cols, CV_8UC1);
  for (auto it = src.begin<uchar>(); it != src.end<uchar>(); ++it) *it = static_cast<uchar>(rng() % 256);
  cv::Mat fast, transposed;
  min_filter_square(src, fast, c.k);
  min_filter_square_transposed(src, transposed, c.k);  // van Herk on both axes
  const cv::Mat ref = brute_force_min(src, c.k);
  EXPECT_EQ(cv::countNonZero(fast != ref), 0) << c.rows << "x" << c.cols << " k=" << c.k;
  EXPECT_EQ(cv::countNonZero(transposed != ref), 0) << c.rows << "x" << c.cols << " k=" << c.k;
}

INSTANTIATE_TEST_SUITE_P(Grid, MinFilterGrid,
                         ::testing::Values(MinCase{1, 1, 1}, MinCase{1, 1, 15}, MinCase{7, 5, 3}, MinCase{5, 7, 9},
                                           MinCase{36, 64, 15}, MinCase{40, 33, 5}, MinCase{23, 61, 31},
                                           MinCase{64, 48, 1}, MinCase{3, 100, 15}, MinCase{100, 3, 15},
                                           MinCase{45, 80, 45},
                                           // Around the doubling pass's steps (a power of two and one past
                                           // it) and its limit kMaxDoublingK = 31; rows shorter than k.
                                           MinCase{9, 12, 7}, MinCase{9, 12, 17}, MinCase{20, 10, 31},
                                           MinCase{11, 70, 29}, MinCase{5, 200, 33}, MinCase{6, 2, 9}));

TEST(MinFilter, AgreesWithOpenCvErodeOnLargeImage) {
  std::mt19937 rng(7);
  cv::Mat src(360, 640, CV_8UC1);
  for (auto it = src.begin<uchar>(); it != src.end<uchar>(); ++it) *it = static_cast<uchar>(rng() % 256);
  for (int k : {3, 15, 31, 61}) {
    cv::Mat fast, ref;
    min_filter_square(src, fast, k);
    cv::erode(src, ref, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    EXPECT_EQ(cv::countNonZero(fast != ref), 0) << "k=" << k;
  }
}

TEST(MinFilter, RejectsBadArguments) {
  cv::Mat src(4, 4, CV_8UC1, cv::Scalar(1)), dst;
  EXPECT_THROW(min_filter_square(src, dst, 4), std::invalid_argument);
  EXPECT_THROW(min_filter_square(src, dst, 0), std::invalid_argument);
  cv::Mat f(4, 4, CV_32FC1);
  EXPECT_THROW(min_filter_square(f, dst, 3), std::invalid_argument);
}


TEST(Transpose, EqualsOpenCVOnEverySizeAroundTheBlock) {
  cv::RNG rng(3);
  for (int rows : {1, 2, 15, 16, 17, 31, 33, 360})
    for (int cols : {1, 7, 16, 18, 47, 640}) {
      cv::Mat src(rows, cols, CV_8UC1), ours, ref;
      rng.fill(src, cv::RNG::UNIFORM, 0, 256);
      transpose_u8(src, ours);
      cv::transpose(src, ref);
      ASSERT_EQ(ours.size(), ref.size());
      EXPECT_EQ(cv::norm(ours, ref, cv::NORM_INF), 0.0) << rows << "x" << cols;
    }
  for (int rows : {1, 7, 8, 9, 23, 360})
    for (int cols : {1, 8, 13, 640}) {
      cv::Mat src(rows, cols, CV_16SC1), ours, ref;
      rng.fill(src, cv::RNG::UNIFORM, -30000, 30000);
      transpose_16(src, ours);
      cv::transpose(src, ref);
      ASSERT_EQ(ours.size(), ref.size());
      EXPECT_EQ(cv::norm(ours, ref, cv::NORM_INF), 0.0) << "16-bit " << rows << "x" << cols;
    }
  // A view into a larger image (row stride != width).
  cv::Mat big(50, 70, CV_8UC1), ours, ref;
  rng.fill(big, cv::RNG::UNIFORM, 0, 256);
  transpose_u8(big(cv::Rect(3, 5, 33, 40)), ours);
  cv::transpose(big(cv::Rect(3, 5, 33, 40)), ref);
  EXPECT_EQ(cv::norm(ours, ref, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace tidewatch::image
