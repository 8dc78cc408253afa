// The 8-bit fixed-point Gaussian against a double-precision 2D sum with the same integer weights, and
// its weights against OpenCV's kernel.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numeric>
#include <random>
#include <tuple>

#include "tidewatch/image/gaussian_u8.hpp"

namespace tidewatch::image {
namespace {

int reflect(int i, int n) {  // reflect-101, written out independently of the code under test
  if (n == 1) return 0;
  const int period = 2 * (n - 1);
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

// Slow, obviously correct: every output as a k x k sum in double of w_i w_j / 256^2 times the pixel.
cv::Mat reference_blur(const cv::Mat& src, const std::vector<std::uint16_t>& w) {
  const int k = static_cast<int>(w.size()), h = k / 2;
  cv::Mat out(src.size(), CV_64F);
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x) {
      double s = 0;
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j)
          s += w[static_cast<std::size_t>(i)] * w[static_cast<std::size_t>(j)] / 65536.0 *
               src.at<uchar>(reflect(y + i - h, src.rows), reflect(x + j - h, src.cols));
      out.at<double>(y, x) = s;
    }
  return out;
}

TEST(GaussianWeights, SumTo256SymmetricAndCloseToOpenCV) {
  for (int k = 1; k <= 41; k += 2) {
    const auto w = gaussian_weights_q8(k);
    ASSERT_EQ(static_cast<int>(w.size()), k);
    EXPECT_EQ(std::accumulate(w.begin(), w.end(), 0), 256) << "k " << k;
    const cv::Mat g = cv::getGaussianKernel(k, 0, CV_64F);
    for (int i = 0; i < k; ++i) {
      EXPECT_EQ(w[static_cast<std::size_t>(i)], w[static_cast<std::size_t>(k - 1 - i)]) << "k " << k;
      EXPECT_LE(std::abs(w[static_cast<std::size_t>(i)] - 256.0 * g.at<double>(i)), 1.0) << "k " << k << " i " << i;
    }
  }
  EXPECT_THROW(gaussian_weights_q8(4), std::invalid_argument);
  EXPECT_THROW(gaussian_weights_q8(0), std::invalid_argument);
}

class GaussianGrid : public ::testing::TestWithParam<std::tuple<int, int, int, int>> {};

TEST_P(GaussianGrid, WithinOneOfTheRealValuedBlur) {
  const auto [rows, cols, k, seed] = GetParam();
  cv::Mat src(rows, cols, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  if (seed % 2) {
    rng.fill(src, cv::RNG::UNIFORM, 0, 256);  // noise: the hardest case for rounding
  } else {
    for (int y = 0; y < rows; ++y)  // smooth ramps and a step
      for (int x = 0; x < cols; ++x) src.at<uchar>(y, x) = static_cast<uchar>((x * 7 + y * 3) % 256 > 128 ? 230 : (x * 5) % 200);
  }
  cv::Mat out;
  GaussianBuffers buffers;
  gaussian_blur_u8(src, out, k, &buffers);
  const cv::Mat ref = reference_blur(src, gaussian_weights_q8(k));
  ASSERT_EQ(out.size(), src.size());
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      ASSERT_LE(std::abs(out.at<uchar>(y, x) - ref.at<double>(y, x)), 1.0) << "at " << x << "," << y << " k " << k;
  // Reusing the buffers on another size gives the same as fresh ones.
  cv::Mat again, small = src(cv::Rect(0, 0, std::max(1, cols / 2), std::max(1, rows / 2))).clone(), fresh;
  gaussian_blur_u8(small, again, k, &buffers);
  gaussian_blur_u8(small, fresh, k);
  EXPECT_EQ(cv::norm(again, fresh, cv::NORM_INF), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Grid, GaussianGrid,
                         ::testing::Combine(::testing::Values(1, 2, 9, 40), ::testing::Values(1, 3, 17, 64),
                                            ::testing::Values(1, 3, 5, 15, 31), ::testing::Values(1, 2)));

// Against cv::GaussianBlur (also 8-bit fixed point, its own rounding) on a smooth frame-like image.
TEST(Gaussian, CloseToOpenCVOnASmoothImage) {
  cv::Mat src(90, 160, CV_8UC1);
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x)
      src.at<uchar>(y, x) = static_cast<uchar>(120 + 100 * std::sin(x * 0.07) * std::cos(y * 0.05) + (x > 80 ? 20 : 0));
  cv::Mat ours, cv_out;
  gaussian_blur_u8(src, ours, 15);
  cv::GaussianBlur(src, cv_out, cv::Size(15, 15), 0, 0);
  cv::Mat diff;
  cv::absdiff(ours, cv_out, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LE(max_diff, 2.0);
  EXPECT_LT(cv::mean(diff)[0], 0.6);
}

TEST(Gaussian, RejectsBadInput) {
  cv::Mat out;
  EXPECT_THROW(gaussian_blur_u8(cv::Mat(4, 4, CV_32F), out, 3), std::invalid_argument);
  EXPECT_THROW(gaussian_blur_u8(cv::Mat(4, 4, CV_8U), out, 2), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::image
