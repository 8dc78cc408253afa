// MODD2-layout stereo sequences: layout discovery, errors, IMU fall-back.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include "tidewatch/io/stereo_sequence.hpp"

namespace tidewatch::io {
namespace {
namespace fs = std::filesystem;

StereoCalibration ideal(cv::Size size) {
  StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << 100.0, 0, 0.5 * (size.width - 1), 0, 100.0, 0.5 * (size.height - 1), 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = cv::Mat::zeros(1, 5, CV_64F);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -0.2, 0, 0);
  c.image_size = size;
  return c;
}

struct Fixture {
  fs::path dir;
  explicit Fixture(const std::string& name) {
    dir = fs::temp_directory_path() / ("tidewatch_test_seq_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Fixture() { fs::remove_all(dir); }
  void image(const std::string& sub, const std::string& name, cv::Size size, int value = 100) const {
    fs::create_directories(dir / sub);
    cv::Mat m(size, CV_8UC3, cv::Scalar(value, value / 2, 255 - value));
    ASSERT_TRUE(cv::imwrite((dir / sub / name).string(), m));
  }
  void pair(const std::string& sub, int index, cv::Size size, const std::string& ext = ".png") const {
    image(sub, frame_number(index) + "L" + ext, size, 40 + index);
    image(sub, frame_number(index) + "R" + ext, size, 80 + index);
  }
  void calibration(cv::Size size) const { write_stereo_calibration((dir / "calibration.yaml").string(), ideal(size)); }
  void imu(int index, const std::string& text) const {
    fs::create_directories(dir / "imu");
    std::ofstream((dir / "imu" / (frame_number(index) + ".txt")).string()) << text;
  }
};

template <class E>
void expect_error(const std::string& dir, const std::vector<std::string>& words) {
  try {
    StereoSequence::open(dir);
    FAIL() << "no error";
  } catch (const E& e) {
    const std::string msg = e.what();
    for (const auto& w : words) EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' not in: " << msg;
  }
}

const cv::Size kSize(64, 48);

TEST(StereoSequence, RectifiedLayoutWithImuAndGaps) {
  Fixture f("rect");
  for (int i : {3, 4, 7}) f.pair("framesRectified", i, kSize);
  f.calibration(kSize);
  f.imu(3, "1 2 3\n");
  f.imu(7, "garbage\n");
  const StereoSequence s = StereoSequence::open(f.dir.string());
  ASSERT_EQ(s.size(), 3);
  EXPECT_EQ(s.indices(), (std::vector<int>{3, 4, 7}));
  EXPECT_TRUE(s.source_rectified());
  EXPECT_FALSE(s.rectification().remap_needed);
  EXPECT_NEAR(s.rectification().baseline_m(), 0.2, 1e-12);
  const StereoFrame a = s.read(0);
  EXPECT_EQ(a.index, 3);
  EXPECT_TRUE(a.rectified);
  ASSERT_TRUE(a.imu.has_value());
  EXPECT_NEAR(a.imu->roll_rad, 1.0 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_EQ(a.left.at<cv::Vec3b>(5, 5)[0], 43);
  EXPECT_EQ(a.right.at<cv::Vec3b>(5, 5)[0], 83);
  const StereoFrame b = s.read(1);  // no IMU file: empty with a reason
  EXPECT_FALSE(b.imu.has_value());
  EXPECT_NE(b.imu_error.find("00000004.txt"), std::string::npos) << b.imu_error;
  const StereoFrame c = s.read(2);  // unreadable IMU file: empty with the parser's reason
  EXPECT_FALSE(c.imu.has_value());
  EXPECT_NE(c.imu_error.find("not a number"), std::string::npos) << c.imu_error;
  EXPECT_THROW(s.read(3), SequenceError);
  EXPECT_EQ(s.ground_truth_path(0), "");
}

TEST(StereoSequence, PrefersRectifiedButCanUseRawFrames) {
  Fixture f("both");
  f.pair("framesRectified", 0, kSize, ".jpg");
  f.pair("frames", 0, kSize, ".jpg");
  f.pair("frames", 1, kSize, ".jpg");
  f.calibration(kSize);
  EXPECT_EQ(StereoSequence::open(f.dir.string()).size(), 1);
  StereoSequenceOptions raw;
  raw.prefer_rectified = false;
  const StereoSequence s = StereoSequence::open(f.dir.string(), raw);
  EXPECT_EQ(s.size(), 2);
  EXPECT_FALSE(s.source_rectified());
  EXPECT_TRUE(s.rectification().remap_needed);
  const StereoFrame fr = s.read(1);
  EXPECT_TRUE(fr.rectified);  // remapped (identity maps for this ideal calibration)
  EXPECT_EQ(fr.left.size(), kSize);
  raw.rectify_raw = false;
  EXPECT_FALSE(StereoSequence::open(f.dir.string(), raw).read(0).rectified);
  raw.grayscale = true;
  EXPECT_EQ(StereoSequence::open(f.dir.string(), raw).read(0).left.channels(), 1);
}

TEST(StereoSequence, OpenErrors) {
  expect_error<SequenceError>("/nonexistent/tidewatch/seq", {"/nonexistent/tidewatch/seq", "does not exist"});
  {
    Fixture f("empty");
    f.calibration(kSize);
    fs::create_directories(f.dir / "frames");
    f.image("frames", "readme.png", kSize);
    expect_error<SequenceError>(f.dir.string(), {"no frames"});
  }
  {
    Fixture f("unpaired");
    f.pair("framesRectified", 0, kSize);
    f.image("framesRectified", "00000001L.png", kSize);
    f.calibration(kSize);
    expect_error<SequenceError>(f.dir.string(), {"00000001L.png", "no right image"});
  }
  {
    Fixture f("lrsize");
    f.image("framesRectified", "00000000L.png", kSize);
    f.image("framesRectified", "00000000R.png", cv::Size(66, 48));
    f.calibration(kSize);
    expect_error<SequenceError>(f.dir.string(), {"00000000L.png", "64x48", "66x48", "mismatch"});
  }
  {
    Fixture f("nocalib");
    f.pair("framesRectified", 0, kSize);
    expect_error<CalibrationError>(f.dir.string(), {"calibration.yaml", "missing"});
  }
  {
    Fixture f("calibsize");
    f.pair("framesRectified", 0, kSize);
    f.calibration(cv::Size(1278, 958));
    expect_error<CalibrationError>(f.dir.string(), {"calibration.yaml", "imageSize", "1278, 958", "64x48"});
  }
  {
    Fixture f("calibfield");
    f.pair("framesRectified", 0, kSize);
    std::ofstream((f.dir / "calibration.yaml").string()) << "%YAML:1.0\n---\nimageSize: [64, 48]\n";
    expect_error<CalibrationError>(f.dir.string(), {"calibration.yaml", "'M1'", "missing"});
  }
}

TEST(StereoSequence, LaterFrameSizeMismatchIsAReadError) {
  Fixture f("later");
  f.pair("framesRectified", 0, kSize);
  f.image("framesRectified", "00000001L.png", kSize);
  f.image("framesRectified", "00000001R.png", cv::Size(64, 40));
  f.calibration(kSize);
  const StereoSequence s = StereoSequence::open(f.dir.string());
  EXPECT_NO_THROW(s.read(0));
  try {
    s.read(1);
    FAIL();
  } catch (const SequenceError& e) {
    EXPECT_NE(std::string(e.what()).find("00000001R.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tidewatch::io
