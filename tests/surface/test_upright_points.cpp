// The upright points below the cut (surface/upright_points.hpp) against a per-pixel reference written
// out here, on disparity images drawn from a known scene: level water seen from 0.7 m and upright boxes.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "../support/expect_error.hpp"
#include "surface/drawn_disparity.hpp"
#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/upright_points.hpp"

namespace ts = tidewatch::surface;

namespace {

using namespace tidewatch::surface::testing;  // the drawn scene: kWidth, kFocal, ..., Face, draw_disparity

// Q of a rectified pair with these intrinsics: X = (u - cx) b / d, Y = (v - cy) b / d, Z = f b / d.
cv::Matx44d q_matrix() {
  return cv::Matx44d(1, 0, 0, -kCx, 0, 1, 0, -kCy, 0, 0, 0, kFocal, 0, 0, 1.0 / kBaseline, 0);
}

// Level water 0.7 m below the camera (camera y down): the plane n . x + d = 0 with n up.
ts::PlaneFrame water_frame() {
  Eigen::Vector4d plane;
  plane << 0.0, -1.0, 0.0, kCameraHeight;
  return ts::make_plane_frame(plane);
}

ts::UprightInput input_for(double epsilon_m, double near_epsilon_m, double epsilon_range_m) {
  ts::UprightInput in;
  in.q = q_matrix();
  in.frame = water_frame();
  in.cut = ts::WaterLevelCut::of(ts::WaterLevelResult{}, epsilon_m, near_epsilon_m, epsilon_range_m);
  in.min_range2 = 1.0f;
  in.max_range2 = 400.0f;
  in.height_spread_per_m = kCameraHeight * 0.5 / (kFocal * kBaseline);  // h sigma_d / (f b), sigma_d 0.5 px
  return in;
}

// The reference: every pixel, the rule of the header written out plainly in double precision.
std::vector<Eigen::Vector3d> reference(const cv::Mat& d16, const ts::UprightInput& in, const ts::UprightOptions& o,
                                       double epsilon_m, double near_epsilon_m, double epsilon_range_m) {
  std::vector<Eigen::Vector3d> out;
  for (int v = 0; v < d16.rows; ++v) {
    for (int u = 0; u < d16.cols; ++u) {
      if (v % in.point_stride_px != 0 || u % in.point_stride_px != 0 || v - o.rows_px < 0) continue;
      const int a = d16.at<short>(v, u), b = d16.at<short>(v - o.rows_px, u);
      if (a <= 0 || b <= 0) continue;
      if (std::abs(a - b) / 16.0 > o.max_disparity_change_px + 1e-12) continue;
      const double z = kFocal * kBaseline / (a / 16.0);
      const Eigen::Vector3d p((u - kCx) * z / kFocal, (v - kCy) * z / kFocal, z);
      const double r2 = p.squaredNorm();
      if (r2 < in.min_range2 || r2 > in.max_range2) continue;
      const double forward = z, height = kCameraHeight - p.y();  // level camera: plane frame = (x, z, 0.7 - y)
      const double eps = std::clamp(epsilon_m * forward / epsilon_range_m, near_epsilon_m, epsilon_m);
      if (height > eps) continue;  // above the cut
      const double sigma_h = kCameraHeight * z * 0.5 / (kFocal * kBaseline);
      if (height < std::max(o.clearance.min_height_m, o.clearance.height_noise_sigmas * sigma_h)) continue;
      const auto index = static_cast<std::uint32_t>(v * d16.cols + u);
      if (!ts::thinning_keeps(index, static_cast<float>(r2), in.thin2)) continue;
      out.push_back(p);
    }
  }
  return out;
}

void expect_same_points(std::vector<Eigen::Vector3d> expected, const std::vector<tidewatch::Point3f>& got) {
  ASSERT_EQ(got.size(), expected.size());
  std::vector<Eigen::Vector3d> g;
  for (const auto& p : got) g.push_back(p.cast<double>());
  const auto less = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::tie(a.z(), a.y(), a.x()) < std::tie(b.z(), b.y(), b.x());
  };
  std::sort(expected.begin(), expected.end(), less);
  std::sort(g.begin(), g.end(), less);
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_LT((g[i] - expected[i]).norm(), 1e-4) << "point " << i;
}

}  // namespace

// A head-like face 6 m ahead rising 0.2 m (16.7 rows): below the cut (0.12 m there) its points from 0.05 m
// up whose pixel 8 rows (0.096 m) above is still on the face are added; the water (whose disparity grows
// by b / h = 0.29 px per row, whatever the focal length) and the face above the cut are not.
TEST(UprightPoints, TheLowerPartOfAnUprightFaceOnly) {
  const std::vector<Face> faces{{6.0, -0.15, 0.15, 0.0, 0.2}};
  const cv::Mat d16 = draw_disparity(faces);
  const ts::UprightInput in = input_for(0.2, 0.12, 15.0);
  const ts::UprightOptions options;
  std::vector<tidewatch::Point3f> out{tidewatch::Point3f(9, 9, 9)};  // appended to, not replaced
  const std::size_t n = ts::upright_points_below_cut(d16, in, options, out);
  ASSERT_EQ(out.size(), n + 1);
  EXPECT_EQ(out.front(), tidewatch::Point3f(9, 9, 9));
  out.erase(out.begin());
  // At 6 m the face is 25 px wide, and heights 0.05 to 0.2 - 0.096 m are 4 rows (83 rows per metre):
  // 100 points by the same rule computed outside the code.
  EXPECT_GE(n, 60u);
  EXPECT_LE(n, 130u);
  for (const auto& p : out) {
    EXPECT_NEAR(p.z(), 6.0, 0.05);
    const double height = kCameraHeight - p.y();
    EXPECT_GE(height, 0.05 - 1e-6);
    EXPECT_LE(height, 0.12 + 1e-6);
    EXPECT_LE(std::abs(p.x()), 0.15 + 0.03);
  }
  expect_same_points(reference(d16, in, options, 0.2, 0.12, 15.0), out);
  // The options are checked: rows_px 0 is an error that names the field.
  ts::UprightOptions bad;
  bad.rows_px = 0;
  tidewatch::testing::expect_error_naming<std::invalid_argument>(
      [&] { ts::upright_points_below_cut(d16, in, bad, out); }, "upright.rows_px");
}

// Several faces, ranges, a stride and the thinning, against the reference; and the water alone gives nothing.
TEST(UprightPoints, MatchesThePerPixelReference) {
  const std::vector<Face> faces{{3.0, -0.8, -0.5, 0.0, 0.3},  // near, tall: mostly above the cut
                                {9.0, 0.2, 0.6, 0.0, 0.15},   // low, at the cut
                                {14.0, -1.0, 1.0, 0.1, 0.5},  // floating from 0.1 m
                                {18.0, 1.5, 2.5, 0.0, 0.25}};
  const cv::Mat d16 = draw_disparity(faces);
  for (const int stride : {1, 2}) {
    for (const float thin : {0.0f, 4.0f}) {
      ts::UprightInput in = input_for(0.2, 0.12, 15.0);
      in.point_stride_px = stride;
      in.thin2 = thin * thin;
      ts::UprightOptions options;
      options.rows_px = 5;
      options.max_disparity_change_px = 0.3;
      std::vector<tidewatch::Point3f> out;
      ts::upright_points_below_cut(d16, in, options, out);
      SCOPED_TRACE(testing::Message() << "stride " << stride << " thin " << thin);
      EXPECT_FALSE(out.empty());
      expect_same_points(reference(d16, in, options, 0.2, 0.12, 15.0), out);
    }
  }
  // The water alone, with no height floor: the upright test by itself rejects all of it, and a tolerance
  // above the water's change over 8 rows (0.29 px per row: 2.3 px) takes it in.
  ts::UprightOptions no_floor;
  no_floor.clearance.min_height_m = 0.0;
  no_floor.clearance.height_noise_sigmas = 0.0;
  const cv::Mat water16 = draw_disparity({});
  std::vector<tidewatch::Point3f> water;
  EXPECT_EQ(ts::upright_points_below_cut(water16, input_for(0.2, 0.12, 15.0), no_floor, water), 0u);
  no_floor.max_disparity_change_px = 3.0;
  EXPECT_GT(ts::upright_points_below_cut(water16, input_for(0.2, 0.12, 15.0), no_floor, water), 1000u);
}

TEST(UprightPoints, BadInput) {
  std::vector<tidewatch::Point3f> out;
  const ts::UprightInput in = input_for(0.2, 0.12, 15.0);
  EXPECT_EQ(ts::upright_points_below_cut(cv::Mat(), in, ts::UprightOptions{}, out), 0u);
  tidewatch::testing::expect_error_naming<std::invalid_argument>(
      [&] { ts::upright_points_below_cut(cv::Mat(10, 10, CV_32F, cv::Scalar(1)), in, ts::UprightOptions{}, out); },
      "CV_16S");
  for (const auto& [field, set] : std::vector<std::pair<const char*, void (*)(ts::UprightOptions&)>>{
           {"upright.max_disparity_change_px", [](ts::UprightOptions& o) { o.max_disparity_change_px = -1; }},
           {"upright.min_height_m", [](ts::UprightOptions& o) { o.clearance.min_height_m = std::nan(""); }},
           {"upright.height_noise_sigmas", [](ts::UprightOptions& o) { o.clearance.height_noise_sigmas = 1e9; }}}) {
    ts::UprightOptions o;
    set(o);
    tidewatch::testing::expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, field);
  }
}
