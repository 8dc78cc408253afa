// The ROS camera_calibration pair (left.yaml / right.yaml): parsing, the pose recovered from the
// rectification, errors naming the file and field, the stereo sequence that finds the pair in its folder,
// and the real pair in ../shared/data/stereo-posts.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/expect_error.hpp"
#include "tidewatch/io/ros_calibration.hpp"
#include "tidewatch/io/stereo_sequence.hpp"

namespace tidewatch::io {
namespace {
namespace fs = std::filesystem;
using tidewatch::testing::expect_error_naming;

std::string list(const cv::Mat& m) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < static_cast<int>(m.total()); ++i) s << (i ? ", " : "") << m.at<double>(i);
  return s.str();
}

std::string matrix(const cv::Mat& m) {
  return "\n  rows: " + std::to_string(m.rows) + "\n  cols: " + std::to_string(m.cols) + "\n  data: [" + list(m) + "]\n";
}

/// One camera's file as camera_calibration writes it; `replace` swaps a field's whole text.
std::string camera_yaml(const std::string& name, cv::Size size, const cv::Mat& k, const cv::Mat& d, const cv::Mat& r,
                        const cv::Mat& p, const std::string& field = "", const std::string& replacement = "") {
  const std::vector<std::pair<std::string, std::string>> fields = {
      {"image_width", " " + std::to_string(size.width) + "\n"},
      {"image_height", " " + std::to_string(size.height) + "\n"},
      {"camera_name", " " + name + "\n"},
      {"camera_matrix", matrix(k)},
      {"distortion_model", " plumb_bob\n"},
      {"distortion_coefficients", matrix(d)},
      {"rectification_matrix", matrix(r)},
      {"projection_matrix", matrix(p)}};
  std::string text;
  for (const auto& [key, value] : fields) {
    if (key == field) {
      text += replacement;
    } else {
      text += key + ":" + value;
    }
  }
  return text;
}

/// A pair with a known pose, rectified by OpenCV, written as the two ROS files.
struct KnownPair {
  cv::Size size{640, 480};
  cv::Mat k1 = (cv::Mat_<double>(3, 3) << 700.5, 0, 321.0, 0, 701.2, 238.4, 0, 0, 1);
  cv::Mat k2 = (cv::Mat_<double>(3, 3) << 698.9, 0, 318.2, 0, 699.8, 242.1, 0, 0, 1);
  cv::Mat d1 = (cv::Mat_<double>(1, 5) << -0.12, 0.03, 0.001, -0.0004, 0.0);
  cv::Mat d2 = (cv::Mat_<double>(1, 5) << -0.11, 0.02, -0.0006, 0.0003, 0.0);
  cv::Mat r, t = (cv::Mat_<double>(3, 1) << -0.25, 0.004, -0.002);
  cv::Mat r1, r2, p1, p2, q;
  KnownPair() {
    cv::Rodrigues(cv::Mat(cv::Matx31d(0.012, -0.03, 0.006)), r);
    cv::stereoRectify(k1, d1, k2, d2, size, r, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0.0);
  }
  std::string left(const std::string& field = "", const std::string& text = "") const {
    return camera_yaml("narrow_stereo/left", size, k1, d1, r1, p1, field, text);
  }
  std::string right(const std::string& field = "", const std::string& text = "") const {
    return camera_yaml("narrow_stereo/right", size, k2, d2, r2, p2, field, text);
  }
};

TEST(RosCalibration, ReadsBothCamerasAndRecoversThePose) {
  const KnownPair pair;
  const RosCameraInfo l = parse_ros_camera_info(pair.left(), "left.yaml");
  const RosCameraInfo r = parse_ros_camera_info(pair.right(), "right.yaml");
  EXPECT_EQ(l.camera_name, "narrow_stereo/left");
  EXPECT_EQ(l.image_size, pair.size);
  EXPECT_EQ(l.D.cols, 5);
  EXPECT_LT(cv::norm(l.K, pair.k1, cv::NORM_INF), 1e-12);
  EXPECT_LT(cv::norm(r.P, pair.p2, cv::NORM_INF), 1e-9);
  const StereoCalibration c = stereo_from_ros(l, r);
  // The pose OpenCV rectified is what comes back (the files hold only the rectification).
  EXPECT_LT(cv::norm(c.R, pair.r, cv::NORM_INF), 1e-9);
  EXPECT_LT(cv::norm(c.T, pair.t, cv::NORM_INF), 1e-9);
  EXPECT_NEAR(c.baseline_m(), cv::norm(pair.t), 1e-9);
  EXPECT_TRUE(c.has_rectification());
  // Rectifying with the stored matrices gives OpenCV's Q.
  const Rectification rect = compute_rectification(c);
  EXPECT_LT(cv::norm(rect.Q, pair.q, cv::NORM_INF), 1e-6 * cv::norm(pair.q, cv::NORM_INF));
  EXPECT_EQ(rect.map1x.size(), pair.size);
}

TEST(RosCalibration, BadFieldsAreNamed) {
  const KnownPair pair;
  const auto bad = [&](const std::string& field, const std::string& text, const std::string& needle) {
    SCOPED_TRACE(field + " -> " + needle);
    expect_error_naming<CalibrationError>([&] { parse_ros_camera_info(pair.left(field, text), "left.yaml"); }, needle);
  };
  bad("camera_matrix", "", "'camera_matrix' is missing");
  bad("image_width", "image_width: -4\n", "'image_width' is -4");
  bad("image_height", "image_height: tall\n", "'image_height'");
  bad("distortion_model", "distortion_model: equidistant\n", "'distortion_model' is 'equidistant'");
  bad("camera_matrix", "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 2, 3]\n", "holds 3 numbers; expected rows x cols = 9");
  bad("camera_matrix", "camera_matrix:\n  rows: 2\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0]\n", "is 2x3; expected 3x3");
  bad("camera_matrix", "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [0, 0, 1, 0, 1, 1, 0, 0, 1]\n", "not a camera matrix");
  bad("camera_matrix", "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [700, 0, .nan, 0, 700, 1, 0, 0, 1]\n", "not finite");
  bad("camera_matrix", "camera_matrix: [1, 2]\n", "not a mapping");
  bad("distortion_coefficients", "distortion_coefficients:\n  rows: 1\n  cols: 6\n  data: [0, 0, 0, 0, 0, 0]\n", "1x6");
  bad("rectification_matrix", "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [2, 0, 0, 0, 1, 0, 0, 0, 1]\n",
      "not a rotation");
  bad("projection_matrix", "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [700, 0, 1, 0, 0, 700, 1, 0, 0, 0, 0, 0]\n",
      "not a rectified projection");
  bad("projection_matrix", "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [700, 0, 1, 0, 0, 700, 1, 0, 0, 0, 1]\n",
      "'projection_matrix.data' holds 11");
  bad("projection_matrix", "projection_matrix:\n  cols: 4\n  data: []\n", "'projection_matrix.rows' is missing");
  expect_error_naming<CalibrationError>([] { parse_ros_camera_info("{ [", "broken.yaml"); }, "broken.yaml: not a YAML");
  expect_error_naming<CalibrationError>([] { parse_ros_camera_info("- 1\n- 2\n", "list.yaml"); }, "expected a YAML mapping");
}

TEST(RosCalibration, APairThatIsNotOneIsRefused) {
  const KnownPair pair;
  const RosCameraInfo l = parse_ros_camera_info(pair.left(), "left.yaml");
  const RosCameraInfo r = parse_ros_camera_info(pair.right(), "right.yaml");
  expect_error_naming<CalibrationError>([&] { stereo_from_ros(r, l); }, "is this the left camera's file?");
  RosCameraInfo other_size = r;
  other_size.image_size = {320, 240};
  expect_error_naming<CalibrationError>([&] { stereo_from_ros(l, other_size); }, "640x480 but the right one 320x240");
  RosCameraInfo other_focal = r;
  other_focal.P.at<double>(0, 0) *= 1.1;
  expect_error_naming<CalibrationError>([&] { stereo_from_ros(l, other_focal); }, "different focal lengths");
  RosCameraInfo left_as_right = l;
  expect_error_naming<CalibrationError>([&] { stereo_from_ros(l, left_as_right); }, "expected Tx = -f B < 0");
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("tidewatch_test_ros_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(RosCalibration, TheSequenceFindsThePairAndItsCalibrationInItsFolder) {
  const KnownPair pair;
  const fs::path dir = temp_dir("pair");
  std::ofstream(dir / "left.yaml") << pair.left();
  std::ofstream(dir / "right.yaml") << pair.right();
  cv::Mat img(pair.size, CV_8UC3, cv::Scalar(90, 120, 60));
  ASSERT_TRUE(cv::imwrite((dir / "left.png").string(), img));
  ASSERT_TRUE(cv::imwrite((dir / "right.png").string(), img));
  EXPECT_TRUE(StereoSequence::has_calibration(dir.string()));
  const StereoSequence seq = StereoSequence::open(dir.string());
  EXPECT_EQ(seq.size(), 1);
  EXPECT_FALSE(seq.source_rectified());
  EXPECT_NE(seq.calibration_source().find("right.yaml"), std::string::npos);
  EXPECT_LT(cv::norm(seq.calibration().T, pair.t, cv::NORM_INF), 1e-9);
  const StereoFrame f = seq.read(0);
  EXPECT_TRUE(f.rectified);
  EXPECT_EQ(f.left.size(), pair.size);
  // Given as an option, from elsewhere: the same calibration.
  const fs::path calib = temp_dir("calib");
  fs::rename(dir / "left.yaml", calib / "l.yaml");
  fs::rename(dir / "right.yaml", calib / "r.yaml");
  EXPECT_FALSE(StereoSequence::has_calibration(dir.string()));
  expect_error_naming<CalibrationError>([&] { StereoSequence::open(dir.string()); }, "left.yaml + right.yaml");
  StereoSequenceOptions options;
  options.calibration_files = {(calib / "l.yaml").string(), (calib / "r.yaml").string()};
  EXPECT_LT(cv::norm(StereoSequence::open(dir.string(), options).calibration().R, pair.r, cv::NORM_INF), 1e-9);
  // An image size that does not match the files is named.
  cv::imwrite((dir / "left.png").string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)));
  cv::imwrite((dir / "right.png").string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)));
  expect_error_naming<CalibrationError>([&] { StereoSequence::open(dir.string(), options); }, "'image_width'/'image_height'");
  fs::remove_all(dir);
  fs::remove_all(calib);
}

TEST(RosCalibration, TheRealStereoPostsPair) {
  const fs::path dir = fs::path(TIDEWATCH_SOURCE_DIR) / "../shared/data/stereo-posts";
  if (!fs::exists(dir / "left.yaml")) GTEST_SKIP() << dir << " is absent (real data, not part of the repository)";
  const StereoSequence seq = StereoSequence::open(dir.string());
  EXPECT_EQ(seq.size(), 1);
  EXPECT_EQ(seq.image_size(), cv::Size(1024, 768));
  // README: Tx = -481.733 px with f = 1492.225 px, a baseline of about 0.323 m.
  EXPECT_NEAR(seq.calibration().baseline_m(), 481.733076 / 1492.225034, 1e-6);
  EXPECT_NEAR(seq.rectification().focal_px(), 1492.225034, 1e-6);
  EXPECT_NEAR(seq.rectification().baseline_m(), 481.733076 / 1492.225034, 1e-6);
}

}  // namespace
}  // namespace tidewatch::io
