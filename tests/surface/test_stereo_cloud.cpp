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
  ts::PointCloud cloud;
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
