// Reprojection from disparity against cv::reprojectImageTo3D, and the stereo stage's input checks.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

#include "tidewatch/surface/stereo_cloud.hpp"

namespace ts = tidewatch::surface;

class Reprojection : public ::testing::TestWithParam<int> {};

TEST_P(Reprojection, MatchesReprojectImageTo3D) {
  const int stride = GetParam();
  std::mt19937 rng(static_cast<unsigned>(stride));
  cv::Mat disp(60, 80, CV_16S);
  std::uniform_int_distribution<int> d(-16, 128 * 16);
  for (int v = 0; v < disp.rows; ++v)
    for (int u = 0; u < disp.cols; ++u) disp.at<short>(v, u) = static_cast<short>(d(rng));
  // A Q as cv::stereoRectify writes it for unequal principal points.
  const cv::Matx44d q(1, 0, 0, -41.5, 0, 1, 0, -29.0, 0, 0, 0, 95.0, 0, 0, 1.0 / 0.2, -(41.5 - 43.0) / 0.2);
  ts::StereoOptions o;
  o.point_stride_px = stride;
  o.min_range_m = 1.0;
  o.max_range_m = 12.0;
  tidewatch::PointCloud cloud;
  long valid = 0;
  ts::reproject_disparity(disp, q, o, cloud, &valid);
  cv::Mat dispf;
  disp.convertTo(dispf, CV_32F, 1.0 / 16.0);
  cv::Mat xyz;
  cv::reprojectImageTo3D(dispf, xyz, cv::Mat(q), false, CV_32F);
  std::vector<cv::Vec3f> expected;
  long expected_valid = 0;
  for (int v = 0; v < disp.rows; v += stride)
    for (int u = 0; u < disp.cols; u += stride) {
      if (disp.at<short>(v, u) <= 0) continue;
      ++expected_valid;
      const cv::Vec3f p = xyz.at<cv::Vec3f>(v, u);
      const double r = cv::norm(p);
      if (r < 1.0 || r > 12.0 || p[2] <= 0) continue;
      expected.push_back(p);
    }
  EXPECT_EQ(valid, expected_valid);
  ASSERT_EQ(cloud.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(cloud.points[i][a], expected[i][a], 1e-4 * (1 + std::abs(expected[i][a])));
  }
}

INSTANTIATE_TEST_SUITE_P(Strides, Reprojection, ::testing::Values(1, 2, 3));

TEST(StereoCloud, RejectsMismatchedInputs) {
  const auto geom = ts::ideal_stereo_geometry({64, 48}, 50, 32, 24, 0.2);
  ts::StereoOptions o;
  o.num_disparities = 16;
  o.block_size_px = 5;
  ts::StereoCloud stereo(o, geom);
  cv::Mat a(48, 64, CV_8UC1, cv::Scalar(10)), b(40, 64, CV_8UC1, cv::Scalar(10)), c(40, 60, CV_8UC1);
  EXPECT_THROW(stereo.compute(a, b), std::invalid_argument);
  EXPECT_THROW(stereo.compute(b, b), std::invalid_argument);  // not the calibration size
  EXPECT_THROW(stereo.compute(cv::Mat(), a), std::invalid_argument);
  EXPECT_NO_THROW(stereo.compute(a, a));
  o.num_disparities = 20;
  EXPECT_THROW(ts::StereoCloud(o, geom), std::invalid_argument);
  EXPECT_NEAR(geom.baseline_m(), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(geom.focal_px(), 50.0);
}

namespace {
// rectified_stereo_geometry takes Q and P1 of any float type and keeps their values.
TEST(StereoGeometry, FromRectifiedQAndP1) {
  const double f = 800, cx = 639, cy = 479, b = 0.2;
  cv::Mat p1 = (cv::Mat_<float>(3, 4) << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0);
  cv::Mat q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, f, 0, 0, 1.0 / b, 0);
  const auto g = tidewatch::surface::rectified_stereo_geometry({1278, 958}, q, p1);
  EXPECT_EQ(g.image_size, cv::Size(1278, 958));
  EXPECT_DOUBLE_EQ(g.focal_px(), f);
  EXPECT_NEAR(g.baseline_m(), b, 1e-12);
  EXPECT_DOUBLE_EQ(g.p1(1, 2), cy);
  EXPECT_DOUBLE_EQ(g.q(0, 3), -cx);
  EXPECT_TRUE(g.left_map_x.empty());
  EXPECT_THROW(tidewatch::surface::rectified_stereo_geometry({10, 10}, p1, q), std::invalid_argument);
}
}  // namespace

namespace {
// A textured pair whose disparity varies smoothly (8-24 px) with noise, so that speckle regions depend
// on the speckle range.
std::pair<cv::Mat, cv::Mat> slanted_pair(int width, int height, unsigned seed, double noise_sigma) {
  cv::Mat texture(height, width + 40, CV_8U);
  cv::RNG rng(seed);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(texture, texture, {3, 3}, 0.8);
  cv::Mat left(height, width, CV_8U), right(height, width, CV_8U);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      left.at<std::uint8_t>(y, x) = texture.at<std::uint8_t>(y, x + 30);
      const double d = 8.0 + 16.0 * x / width + 0.4 * std::sin(0.7 * y);
      const double xs = x + 30 + d;
      const int x0 = std::min(static_cast<int>(xs), texture.cols - 2);
      const double a = xs - x0;
      right.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(
          (1 - a) * texture.at<std::uint8_t>(y, x0) + a * texture.at<std::uint8_t>(y, x0 + 1) + rng.gaussian(noise_sigma));
    }
  return {left, right};
}
}  // namespace

// speckle_range_px is in pixels for both matchers. OpenCV's StereoBM takes its own speckleRange in
// 1/16 px (the disparity's fixed point) and StereoSGBM in whole pixels; both are compared here with
// the matcher's internal filter at the equivalent setting.
TEST(StereoCloud, SpeckleRangeIsInPixelsForBothMatchers) {
  const auto [left, right] = slanted_pair(160, 120, 4, 30.0);
  const auto geom = ts::ideal_stereo_geometry(left.size(), 100, 80, 60, 0.2);
  ts::StereoOptions o;
  o.num_disparities = 32;
  o.block_size_px = 9;
  o.speckle_window_size_px = 60;
  for (const double range_px : {0.125, 1.0, 2.0}) {
    o.speckle_range_px = range_px;
    o.matcher = "bm";
    const cv::Mat ours = ts::StereoCloud(o, geom).compute(left, right).disparity;
    auto bm = cv::StereoBM::create(o.num_disparities, o.block_size_px);
    bm->setUniquenessRatio(o.uniqueness_ratio);
    bm->setTextureThreshold(o.texture_threshold);
    bm->setPreFilterCap(o.pre_filter_cap);
    bm->setSpeckleWindowSize(o.speckle_window_size_px);
    bm->setSpeckleRange(static_cast<int>(range_px * 16));
    cv::Mat theirs;
    bm->compute(left, right, theirs);
    EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << "BM, range " << range_px << " px";
    if (range_px < 1.0) continue;  // SGBM's own filter takes whole pixels only
    o.matcher = "sgbm";
    const cv::Mat ours_sg = ts::StereoCloud(o, geom).compute(left, right).disparity;
    const int b = o.block_size_px;
    auto sg = cv::StereoSGBM::create(0, o.num_disparities, b, 8 * b * b, 32 * b * b, 1, o.pre_filter_cap,
                                     o.uniqueness_ratio, o.speckle_window_size_px, static_cast<int>(range_px));
    cv::Mat theirs_sg;
    sg->compute(left, right, theirs_sg);
    EXPECT_EQ(cv::countNonZero(ours_sg != theirs_sg), 0) << "SGBM, range " << range_px << " px";
  }
  // The setting matters on this pair (else the comparisons above would prove nothing).
  o.matcher = "bm";
  o.speckle_range_px = 0.125;
  const long tight = ts::StereoCloud(o, geom).compute(left, right).valid_disparities;
  o.speckle_range_px = 2.0;
  const long loose = ts::StereoCloud(o, geom).compute(left, right).valid_disparities;
  EXPECT_LT(tight, loose);
  o.speckle_range_px = 64.5;
  EXPECT_THROW(ts::StereoCloud(o, geom), std::invalid_argument);
}

