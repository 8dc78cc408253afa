#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include <random>

#include "tidewatch/image/disk_erosion.hpp"

namespace tidewatch::image {
namespace {

// Slow reference: a pixel survives when every offset of the disk lands on foreground inside the image
// (outside counts as background) -- or, with outside as foreground, every in-image offset.
cv::Mat brute_force_erode(const cv::Mat& mask, double r, bool outside_bg) {
  cv::Mat out(mask.size(), CV_8UC1);
  const int R = static_cast<int>(std::floor(r));
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      bool keep = mask.at<uchar>(y, x) != 0;
      for (int dy = -R; dy <= R && keep; ++dy)
        for (int dx = -R; dx <= R && keep; ++dx) {
          if (dx * dx + dy * dy > r * r) continue;
          const int yy = y + dy, xx = x + dx;
          const bool in = yy >= 0 && yy < mask.rows && xx >= 0 && xx < mask.cols;
          if (!in) {
            keep = !outside_bg;
          } else if (!mask.at<uchar>(yy, xx)) {
            keep = false;
          }
        }
      out.at<uchar>(y, x) = keep ? 255 : 0;
    }
  return out;
}

cv::Mat random_blobs(int rows, int cols, unsigned seed, double obstacle_share) {
  std::mt19937 rng(seed);
  cv::Mat m(rows, cols, CV_8UC1, cv::Scalar(255));
  std::uniform_int_distribution<int> ux(0, cols - 1), uy(0, rows - 1);
  const int blobs = static_cast<int>(obstacle_share * rows * cols / 20.0) + 1;
  for (int i = 0; i < blobs; ++i) {
    const int x = ux(rng), y = uy(rng), w = 1 + static_cast<int>(rng() % 5), h = 1 + static_cast<int>(rng() % 5);
    for (int yy = y; yy < std::min(rows, y + h); ++yy)
      for (int xx = x; xx < std::min(cols, x + w); ++xx) m.at<uchar>(yy, xx) = 0;
  }
  return m;
}

struct ErodeCase {
  int rows, cols;
  double radius;
  double share;
  bool outside_bg;
};
class DiskErosionGrid : public ::testing::TestWithParam<ErodeCase> {};

TEST_P(DiskErosionGrid, MatchesBruteForce) {
  const auto c = GetParam();
  for (unsigned seed = 0; seed < 3; ++seed) {
    const cv::Mat mask = random_blobs(c.rows, c.cols, 100 + seed, c.share);
    cv::Mat fast;
    erode_disk(mask, fast, c.radius, DiskErosionOptions{c.outside_bg});
    const cv::Mat ref = brute_force_erode(mask, c.radius, c.outside_bg);
    EXPECT_EQ(cv::countNonZero(fast != ref), 0)
        << c.rows << "x" << c.cols << " r=" << c.radius << " seed=" << seed << " outside_bg=" << c.outside_bg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Grid, DiskErosionGrid,
    ::testing::Values(ErodeCase{20, 30, 0.0, 0.2, true}, ErodeCase{20, 30, 1.0, 0.2, true},
                      ErodeCase{20, 30, 1.5, 0.1, false}, ErodeCase{33, 41, 2.9, 0.05, true},
                      ErodeCase{33, 41, 5.0, 0.02, false}, ErodeCase{60, 80, 7.3, 0.01, true},
                      ErodeCase{60, 80, 12.0, 0.005, true}, ErodeCase{50, 50, 20.0, 0.002, false},
                      ErodeCase{1, 40, 0.5, 0.05, true}, ErodeCase{40, 1, 3.0, 0.05, false},
                      ErodeCase{45, 70, 4.0, 0.0, true}, ErodeCase{45, 70, 4.0, 0.0, false}));

TEST(DiskErosion, RejectsBadRadius) {
  cv::Mat m(4, 4, CV_8UC1, cv::Scalar(255)), out;
  EXPECT_THROW(erode_disk(m, out, -1.0), std::invalid_argument);
  EXPECT_THROW(erode_disk(m, out, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::image

namespace tidewatch::image {
namespace {

// Large radii on a full frame against cv::erode with the exact disk element and a zero border.
TEST(DiskErosion, AgreesWithCvErodeOnFullFrame) {
  const cv::Mat mask = random_blobs(360, 640, 77, 0.002);
  for (double r : {10.0, 20.0, 40.0, 57.5}) {
    const int R = static_cast<int>(std::floor(r));
    cv::Mat el(2 * R + 1, 2 * R + 1, CV_8UC1);
    for (int y = -R; y <= R; ++y)
      for (int x = -R; x <= R; ++x) el.at<uchar>(y + R, x + R) = (x * x + y * y <= r * r) ? 1 : 0;
    cv::Mat ref, fast;
    cv::erode(mask, ref, el, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    erode_disk(mask, fast, r);
    EXPECT_EQ(cv::countNonZero(fast != ref), 0) << "r=" << r;
  }
}

}  // namespace
}  // namespace tidewatch::image
