// IMU attitude files and the roll/pitch convention.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tidewatch/io/imu.hpp"

namespace tidewatch::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

TEST(Imu, DefaultOrderDegrees) {
  const ImuSample s = parse_imu_text("1.5 -2.25 30\n", {}, "t");
  EXPECT_NEAR(s.roll_rad, 1.5 * kDeg, 1e-12);
  EXPECT_NEAR(s.pitch_rad, -2.25 * kDeg, 1e-12);
  EXPECT_NEAR(s.yaw_rad, 30 * kDeg, 1e-12);
  EXPECT_TRUE(s.has_yaw);
}

TEST(Imu, OrdersSeparatorsCommentsAndUnits) {
  struct Case {
    std::string columns, units, text;
    double roll, pitch, yaw;
    bool has_yaw;
  };
  const std::vector<Case> cases = {
      {"pitch,roll", "deg", "# header\n\n  4, 2\n", 2 * kDeg, 4 * kDeg, 0, false},
      {"skip,roll,pitch,yaw", "rad", "1700000000.5;0.01;-0.02;1.0\n", 0.01, -0.02, 1.0, true},
      {"yaw,_,pitch,roll", "deg", "\t90\t7\t-1e0\t3.5e-1  extra 99\n", 0.35 * kDeg, -1 * kDeg, 90 * kDeg, true},
      {"roll, pitch", "rad", "0.1 0.2\n0.3 0.4\n", 0.1, 0.2, 0, false},  // first line of numbers only
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.columns + " / " + c.text);
    ImuFormat f;
    f.columns = c.columns;
    f.units = c.units;
    const ImuSample s = parse_imu_text(c.text, f, "t");
    EXPECT_NEAR(s.roll_rad, c.roll, 1e-12);
    EXPECT_NEAR(s.pitch_rad, c.pitch, 1e-12);
    EXPECT_NEAR(s.yaw_rad, c.yaw, 1e-12);
    EXPECT_EQ(s.has_yaw, c.has_yaw);
  }
}

void expect_imu_error(const std::string& text, const std::string& word, const ImuFormat& f = {}) {
  try {
    parse_imu_text(text, f, "imu/00000042.txt");
    FAIL() << "no error for '" << text << "'";
  } catch (const ImuError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("imu/00000042.txt"), std::string::npos) << msg;
    EXPECT_NE(msg.find(word), std::string::npos) << "'" << word << "' not in: " << msg;
  }
}

TEST(Imu, GarbageIsAnErrorNamingFileAndProblem) {
  expect_imu_error("", "no line with numbers");
  expect_imu_error("# only a comment\n", "no line with numbers");
  expect_imu_error("1.0 abc 3\n", "'abc' is not a number");
  expect_imu_error("1.0 2.0\n", "2 values, expected at least 3");
  expect_imu_error("nan 1 2\n", "not finite");
  expect_imu_error("1.0 2.0x 3\n", "not a number");
  expect_imu_error("95 0 0\n", "beyond 90 degrees");
  ImuFormat rad;
  rad.units = "rad";
  expect_imu_error("0.1 2.0 0\n", "beyond 90 degrees", rad);  // degrees read as radians
}

TEST(Imu, BadFormatIsAConfigError) {
  ImuFormat f;
  f.columns = "roll,heading";
  EXPECT_THROW(f.validate(), ConfigError);
  f.columns = "roll,roll,pitch";
  EXPECT_THROW(f.validate(), ConfigError);
  f.columns = "roll,yaw";
  EXPECT_THROW(f.validate(), ConfigError);
  f.columns = "roll,pitch";
  f.units = "grad";
  EXPECT_THROW(f.validate(), ConfigError);
}

TEST(Imu, MissingFileAndRoundTrip) {
  const auto dir = std::filesystem::temp_directory_path() / ("tidewatch_test_imu_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_THROW(read_imu_file((dir / "missing.txt").string()), ImuError);
  for (const std::string units : {"deg", "rad"}) {
    const ImuSample s{0.031, -0.052, 1.2, true};
    const std::string path = (dir / ("a_" + units + ".txt")).string();
    write_imu_file(path, s, units);
    ImuFormat f;
    f.units = units;
    const ImuSample r = read_imu_file(path, f);
    EXPECT_NEAR(r.roll_rad, s.roll_rad, 1e-9);
    EXPECT_NEAR(r.pitch_rad, s.pitch_rad, 1e-9);
    EXPECT_NEAR(r.yaw_rad, s.yaw_rad, 1e-9);
  }
  std::filesystem::remove_all(dir);
}

// The convention written in imu.hpp, checked with hand-worked cases.
TEST(Imu, ConventionDownVector) {
  // Level: down is the camera's +y.
  EXPECT_LE((down_in_camera({0, 0, 0, false}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  // Bow up by 10 degrees: the camera looks up, so down tilts towards the camera's -z (behind).
  const Eigen::Vector3d pitch_up = down_in_camera({0, 10 * kDeg, 0, false});
  EXPECT_NEAR(pitch_up.z(), -std::sin(10 * kDeg), 1e-12);
  EXPECT_NEAR(pitch_up.y(), std::cos(10 * kDeg), 1e-12);
  // Starboard down by 5 degrees: gravity gains a component towards the camera's +x (right).
  const Eigen::Vector3d roll_stbd = down_in_camera({5 * kDeg, 0, 0, false});
  EXPECT_NEAR(roll_stbd.x(), std::sin(5 * kDeg), 1e-12);
  // Agrees with rotating world down (0, 0, 1) into the body with R_world_from_body^T.
  for (const double r : {-0.2, 0.0, 0.13}) {
    for (const double p : {-0.1, 0.05, 0.3}) {
      const ImuSample s{r, p, 0.7, true};
      const Eigen::Vector3d expected = world_from_body(s).transpose() * Eigen::Vector3d(0, 0, 1);
      EXPECT_LE((down_in_body(r, p) - expected).norm(), 1e-12);
    }
  }
}

}  // namespace
}  // namespace tidewatch::io
