// Stereo calibration files (MODD2 / cv::stereoCalibrate form) and rectification.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "tidewatch/io/stereo_calibration.hpp"

namespace tidewatch::io {
namespace {
namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("tidewatch_test_calib_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

StereoCalibration sample_calibration() {
  StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << 940.5, 0, 640.2, 0, 941.0, 478.9, 0, 0, 1);
  c.M2 = (cv::Mat_<double>(3, 3) << 938.1, 0, 636.7, 0, 939.4, 481.2, 0, 0, 1);
  c.D1 = (cv::Mat_<double>(1, 5) << -0.21, 0.05, 0.001, -0.0005, 0.0);
  c.D2 = (cv::Mat_<double>(1, 5) << -0.19, 0.04, -0.0008, 0.0004, 0.0);
  cv::Mat rvec = (cv::Mat_<double>(3, 1) << 0.01, -0.02, 0.005);
  cv::Rodrigues(rvec, c.R);
  c.T = (cv::Mat_<double>(3, 1) << -0.2, 0.002, -0.001);
  c.image_size = cv::Size(1278, 958);
  return c;
}

/// A calibration file written by hand (the way other tools write it), with fields left out or replaced.
std::string calibration_text(const std::string& skip, const std::string& replace_field = "",
                             const std::string& replacement = "") {
  const std::vector<std::pair<std::string, std::string>> fields = {
      {"M1", "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 900., 0., 320., 0., 900., 240., 0., 0., 1. ]"},
      {"D1", "!!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.1, 0.01, 0., 0., 0. ]"},
      {"M2", "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 900., 0., 320., 0., 900., 240., 0., 0., 1. ]"},
      {"D2", "!!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.1, 0.01, 0., 0., 0. ]"},
      {"R", "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]"},
      {"T", "!!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -0.2, 0., 0. ]"},
      {"imageSize", "[ 640, 480 ]"}};
  std::string text = "%YAML:1.0\n---\n";
  for (const auto& [name, value] : fields) {
    if (name == skip) continue;
    text += name + ": " + (name == replace_field ? replacement : value) + "\n";
  }
  return text;
}

std::string write_text(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/calibration.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(StereoCalibration, RoundTripKeepsEveryField) {
  const std::string dir = temp_dir("roundtrip");
  const StereoCalibration c = sample_calibration();
  write_stereo_calibration(dir + "/calibration.yaml", c);
  const StereoCalibration r = read_stereo_calibration(dir + "/calibration.yaml");
  for (const auto& [a, b] : {std::pair<cv::Mat, cv::Mat>{c.M1, r.M1}, {c.M2, r.M2}, {c.D1, r.D1}, {c.D2, r.D2},
                             {c.R, r.R}, {c.T, r.T}}) {
    ASSERT_EQ(a.size(), b.size());
    EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 1e-12);
  }
  EXPECT_EQ(r.image_size, c.image_size);
  EXPECT_NEAR(r.baseline_m(), cv::norm(c.T), 1e-12);
  EXPECT_FALSE(r.is_ideal());
}

TEST(StereoCalibration, HandWrittenFileWithSequenceImageSizeReads) {
  const std::string dir = temp_dir("hand");
  const StereoCalibration c = read_stereo_calibration(write_text(dir, calibration_text("")));
  EXPECT_EQ(c.image_size, cv::Size(640, 480));
  EXPECT_DOUBLE_EQ(c.M1.at<double>(0, 0), 900.0);
  EXPECT_DOUBLE_EQ(c.T.at<double>(0), -0.2);
  EXPECT_EQ(c.T.rows, 3);
}

TEST(StereoCalibration, ImageSizeAsMatrixIsAccepted) {
  const std::string dir = temp_dir("sizemat");
  const StereoCalibration c = read_stereo_calibration(write_text(
      dir, calibration_text("", "imageSize", "!!opencv-matrix\n   rows: 1\n   cols: 2\n   dt: i\n   data: [ 1278, 958 ]")));
  EXPECT_EQ(c.image_size, cv::Size(1278, 958));
}

void expect_error_naming(const std::string& path, const std::vector<std::string>& words) {
  try {
    read_stereo_calibration(path);
    FAIL() << "no error for " << path;
  } catch (const CalibrationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    for (const auto& w : words) EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' not in: " << msg;
  }
}

TEST(StereoCalibration, EachMissingFieldIsNamed) {
  const std::string dir = temp_dir("missing");
  for (const std::string field : {"M1", "D1", "M2", "D2", "R", "T", "imageSize"}) {
    SCOPED_TRACE(field);
    expect_error_naming(write_text(dir, calibration_text(field)), {"'" + field + "'", "missing"});
  }
}

TEST(StereoCalibration, IllShapedFieldsAreNamed) {
  const std::string dir = temp_dir("shape");
  const std::string m23 = "!!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0. ]";
  const std::string d3 = "!!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [ 0., 0., 0. ]";
  const std::string t2 = "!!opencv-matrix\n   rows: 2\n   cols: 1\n   dt: d\n   data: [ -0.2, 0. ]";
  struct Case {
    std::string field, value, word;
  };
  const std::vector<Case> cases = {
      {"M1", m23, "2x3"},
      {"M2", m23, "2x3"},
      {"R", m23, "2x3"},
      {"D1", d3, "1x3"},
      {"D2", d3, "1x3"},
      {"T", t2, "2x1"},
      {"M1", "[ 1, 2, 3 ]", "not an OpenCV matrix"},
      {"imageSize", "[ 640 ]", "expected 2"},
      {"imageSize", "[ 640, -3 ]", "positive"},
      {"imageSize", "[ 640, abc ]", "numbers"},
      {"R", "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 2., 0., 0., 0., 1., 0., 0., 0., 1. ]",
       "not a rotation"},
      {"M1", "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ -900., 0., 320., 0., 900., 240., 0., 0., 1. ]",
       "camera matrix"},
      {"T", "!!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ .nan, 0., 0. ]", "NaN"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field + " = " + c.value);
    expect_error_naming(write_text(dir, calibration_text("", c.field, c.value)), {"'" + c.field + "'", c.word});
  }
}

TEST(StereoCalibration, MissingAndGarbageFiles) {
  const std::string dir = temp_dir("garbage");
  expect_error_naming(dir + "/nope.yaml", {"cannot open"});
  const std::string path = write_text(dir, "this is : not : yaml : [\n");
  EXPECT_THROW(read_stereo_calibration(path), CalibrationError);
}

// Project known 3D points through the raw (distorted, rotated) cameras; after the rectification maps
// (applied to points via cv::undistortPoints with R1/P1, R2/P2), a point must land on the same row in
// both views and its disparity must give back its depth through Q.
TEST(Rectification, RectifiedRowsAgreeAndQRecoversDepth) {
  const StereoCalibration c = sample_calibration();
  const Rectification r = compute_rectification(c);
  ASSERT_TRUE(r.remap_needed);
  ASSERT_EQ(r.map1x.size(), c.image_size);
  EXPECT_NEAR(r.baseline_m(), cv::norm(c.T), 1e-9);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-3, 3), uy(-1, 2), uz(4, 30);
  cv::Mat rvec;
  cv::Rodrigues(c.R, rvec);
  for (int k = 0; k < 50; ++k) {
    const cv::Point3d X(ux(rng), uy(rng), uz(rng));
    std::vector<cv::Point2d> pl, pr;
    cv::projectPoints(std::vector<cv::Point3d>{X}, cv::Mat::zeros(3, 1, CV_64F), cv::Mat::zeros(3, 1, CV_64F), c.M1, c.D1, pl);
    cv::projectPoints(std::vector<cv::Point3d>{X}, rvec, c.T, c.M2, c.D2, pr);
    if (pl[0].x < 50 || pl[0].x > 1228 || pl[0].y < 50 || pl[0].y > 908) continue;
    std::vector<cv::Point2d> ql, qr;
    cv::undistortPoints(pl, ql, c.M1, c.D1, r.R1, r.P1);
    cv::undistortPoints(pr, qr, c.M2, c.D2, r.R2, r.P2);
    EXPECT_NEAR(ql[0].y, qr[0].y, 0.05);
    const double d = ql[0].x - qr[0].x;
    const cv::Mat v = r.Q * (cv::Mat_<double>(4, 1) << ql[0].x, ql[0].y, d, 1.0);
    const cv::Mat Xr = r.R1 * (cv::Mat_<double>(3, 1) << X.x, X.y, X.z);
    EXPECT_NEAR(v.at<double>(2) / v.at<double>(3), Xr.at<double>(2), 0.01 * X.z);
  }
  // And the maps themselves: the map at a rectified pixel points to the raw pixel of the same ray.
  const cv::Point2d raw(700.0, 500.0);
  std::vector<cv::Point2d> rect;
  cv::undistortPoints(std::vector<cv::Point2d>{raw}, rect, c.M1, c.D1, r.R1, r.P1);
  const int ru = static_cast<int>(std::lround(rect[0].x)), rv = static_cast<int>(std::lround(rect[0].y));
  std::vector<cv::Point2d> back;
  cv::undistortPoints(std::vector<cv::Point2d>{{r.map1x.at<float>(rv, ru), r.map1y.at<float>(rv, ru)}}, back, c.M1, c.D1,
                      r.R1, r.P1);
  EXPECT_NEAR(back[0].x, ru, 0.05);
  EXPECT_NEAR(back[0].y, rv, 0.05);
}

TEST(Rectification, IdealCalibrationGivesIdentityAndExactQ) {
  StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << 467.0, 0, 319.5, 0, 467.0, 239.5, 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = cv::Mat::zeros(1, 5, CV_64F);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -0.2, 0, 0);
  c.image_size = cv::Size(640, 480);
  ASSERT_TRUE(c.is_ideal());
  const Rectification r = rectification_for_rectified_input(c);
  EXPECT_FALSE(r.remap_needed);
  EXPECT_TRUE(r.map1x.empty());
  EXPECT_NEAR(r.focal_px(), 467.0, 1e-12);
  EXPECT_NEAR(r.baseline_m(), 0.2, 1e-12);
  // Q [u v d 1] -> depth f B / d and X = (u - cx) Z / f, hand-computed.
  for (const double d : {1.0, 4.7, 20.0, 93.4}) {
    const cv::Mat v = r.Q * (cv::Mat_<double>(4, 1) << 400.0, 300.0, d, 1.0);
    const double Z = v.at<double>(2) / v.at<double>(3);
    EXPECT_NEAR(Z, 467.0 * 0.2 / d, 1e-9);
    EXPECT_NEAR(v.at<double>(0) / v.at<double>(3), (400.0 - 319.5) * Z / 467.0, 1e-9);
    EXPECT_NEAR(v.at<double>(1) / v.at<double>(3), (300.0 - 239.5) * Z / 467.0, 1e-9);
  }
  // The same Q as OpenCV's stereoRectify for this ideal pair.
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(c.M1, c.D1, c.M2, c.D2, c.image_size, c.R, c.T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, -1);
  EXPECT_LE(cv::norm(Q, r.Q, cv::NORM_INF), 1e-6);
  cv::Mat a(480, 640, CV_8UC1, cv::Scalar(9)), b(480, 640, CV_8UC1, cv::Scalar(3)), la, lb;
  rectify_pair(r, a, b, la, lb);
  EXPECT_EQ(cv::norm(la, a, cv::NORM_INF), 0.0);
  EXPECT_THROW(rectify_pair(r, a(cv::Rect(0, 0, 320, 240)), b, la, lb), CalibrationError);
}

}  // namespace
}  // namespace tidewatch::io
