// The 5x5 median: its comparator network by the 0-1 principle over every one of the 2^25 binary inputs,
// and the filter against a brute-force median and against cv::medianBlur.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <tuple>

#include "tidewatch/image/median5_u8.hpp"

namespace tidewatch::image {
namespace {

// A comparator network sorts (here: selects) correctly for all inputs iff it does for all 0/1 inputs.
// 64 binary inputs at a time, one per bit: min = AND, max = OR.
TEST(Median5Network, SelectsTheMedianOfEveryBinaryInput) {
  const auto net = median25_network();
  ASSERT_EQ(net.size(), 113u);
  long wrong = 0;
  for (std::uint64_t base = 0; base < (1ull << 25); base += 64) {
    std::uint64_t v[25];
    for (int i = 0; i < 25; ++i) {
      std::uint64_t lanes = 0;
      for (int b = 0; b < 64; ++b) lanes |= (((base + static_cast<std::uint64_t>(b)) >> i) & 1ull) << b;
      v[i] = lanes;
    }
    for (const auto& [a, b] : net) {
      const std::uint64_t lo = v[a] & v[b], hi = v[a] | v[b];
      v[a] = lo;
      v[b] = hi;
    }
    for (int b = 0; b < 64; ++b) {
      const int ones = __builtin_popcountll(base + static_cast<std::uint64_t>(b));
      wrong += static_cast<long>((v[12] >> b) & 1ull) != (ones >= 13 ? 1 : 0);  // 13th smallest is 1 iff >= 13 ones
    }
  }
  EXPECT_EQ(wrong, 0);
}

cv::Mat brute_median(const cv::Mat& src) {
  cv::Mat out(src.size(), CV_8UC1);
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x) {
      std::vector<int> w;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          w.push_back(src.at<uchar>(std::clamp(y + dy, 0, src.rows - 1), std::clamp(x + dx, 0, src.cols - 1)));
      std::nth_element(w.begin(), w.begin() + 12, w.end());
      out.at<uchar>(y, x) = static_cast<uchar>(w[12]);
    }
  return out;
}

class Median5Grid : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(Median5Grid, EqualsBruteForceAndOpenCV) {
  const auto [rows, cols, seed] = GetParam();
  cv::Mat src(rows, cols, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  if (seed == 3) {
    src.setTo(7);  // flat, with a few outliers
    for (int i = 0; i < rows * cols / 5 + 1; ++i) src.at<uchar>(rng.uniform(0, rows), rng.uniform(0, cols)) = 250;
  } else {
    rng.fill(src, cv::RNG::UNIFORM, 0, seed == 1 ? 256 : 4);  // seed 2: few distinct values, many ties
  }
  cv::Mat out;
  Median5Buffers buffers;
  median_5x5_u8(src, out, &buffers);
  EXPECT_EQ(cv::norm(out, brute_median(src), cv::NORM_INF), 0.0) << rows << "x" << cols << " seed " << seed;
  cv::Mat cv_out;
  cv::medianBlur(src, cv_out, 5);
  EXPECT_EQ(cv::norm(out, cv_out, cv::NORM_INF), 0.0) << rows << "x" << cols << " seed " << seed;
}

INSTANTIATE_TEST_SUITE_P(Grid, Median5Grid,
                         ::testing::Combine(::testing::Values(1, 2, 5, 31, 97), ::testing::Values(1, 3, 64, 129),
                                            ::testing::Values(1, 2, 3)));

TEST(Median5, FullFrameEqualsOpenCVAndRejectsOtherTypes) {
  std::cout << "[ median 5x5 code path: " << median_5x5_isa() << " ]\n";
  cv::Mat src(360, 640, CV_8UC1);
  cv::RNG(9).fill(src, cv::RNG::UNIFORM, 0, 256);
  cv::Mat out, cv_out;
  median_5x5_u8(src, out);
  cv::medianBlur(src, cv_out, 5);
  EXPECT_EQ(cv::norm(out, cv_out, cv::NORM_INF), 0.0);
  EXPECT_THROW(median_5x5_u8(cv::Mat(4, 4, CV_16U), out), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::image
