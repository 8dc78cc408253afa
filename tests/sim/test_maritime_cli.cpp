// `tidewatch sim maritime` writes a MODD2-layout sequence that the real-data readers read back.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tidewatch/io/stereo_sequence.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/sim/maritime_truth.hpp"

namespace tidewatch::sim {
namespace {
namespace fs = std::filesystem;

int run(const std::string& args) {
  const std::string cmd = std::string(TIDEWATCH_CLI_PATH) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SimMaritimeCli, WritesAReadableModd2Sequence) {
  const fs::path dir = fs::temp_directory_path() / ("tidewatch_test_simcli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string common = " --set camera.width_px=160 --set camera.height_px=120 -q";
  ASSERT_EQ(run("sim maritime -o " + dir.string() + " --frames 3 --seed 4 --scenario reflections" + common), 0);
  const io::StereoSequence seq = io::StereoSequence::open(dir.string());
  ASSERT_EQ(seq.size(), 3);
  EXPECT_TRUE(seq.source_rectified());
  EXPECT_TRUE(seq.calibration().is_ideal());
  EXPECT_NEAR(seq.rectification().baseline_m(), 0.2, 1e-12);

  MaritimeSimConfig config = MaritimeSimConfig::scenario("reflections");
  config.camera.width_px = 160;
  config.camera.height_px = 120;
  config.seed = 4;
  const MaritimeRenderer renderer(config, 3);
  EXPECT_NEAR(seq.rectification().focal_px(), renderer.focal_px(), 1e-9);
  for (int i = 0; i < 3; ++i) {
    const io::StereoFrame f = seq.read(i);
    EXPECT_EQ(f.index, i);
    ASSERT_TRUE(f.imu.has_value()) << f.imu_error;
    const MaritimeStereoFrame expected = renderer.render(i);
    EXPECT_NEAR(f.imu->roll_rad, expected.imu.roll_rad, 1e-8);
    EXPECT_NEAR(f.imu->pitch_rad, expected.imu.pitch_rad, 1e-8);
    EXPECT_LT(cv::norm(f.left, expected.left, cv::NORM_L1) / f.left.total() / 3.0, 3.0);  // JPEG 95
    EXPECT_LT(cv::norm(f.right, expected.right, cv::NORM_L1) / f.right.total() / 3.0, 3.0);
    ASSERT_NE(seq.ground_truth_path(i), "");
    const MaritimeFrameTruth t = read_maritime_truth(seq.ground_truth_path(i));
    ASSERT_EQ(t.obstacles.size(), expected.truth.obstacles.size());
    for (std::size_t k = 0; k < t.obstacles.size(); ++k) {
      EXPECT_EQ(t.obstacles[k].id, expected.truth.obstacles[k].id);
      EXPECT_NEAR((t.obstacles[k].box_px.tl() - expected.truth.obstacles[k].box_px.tl()).x, 0.0, 1e-9);
    }
    EXPECT_EQ(t.distractor_boxes.size(), expected.truth.distractor_boxes.size());
  }
  EXPECT_TRUE(fs::exists(dir / "sim_config.yaml"));
  // Output protection and argument errors, with the documented exit codes.
  EXPECT_EQ(run("sim maritime -o " + dir.string() + " --frames 1" + common), 4);
  EXPECT_EQ(run("sim maritime -o " + dir.string() + " --frames 1 --overwrite" + common), 0);
  EXPECT_EQ(io::StereoSequence::open(dir.string()).size(), 1) << "no stale frames after --overwrite";
  EXPECT_EQ(run("sim maritime -o " + dir.string() + " --frames 1 --overwrite --scenario harbour" + common), 2);
  EXPECT_EQ(run("sim maritime -o " + dir.string() + " --frames 1 --overwrite --set camera.baseline_m=-1" + common), 5);
  EXPECT_EQ(run("config --dump sim_maritime"), 0);
  fs::remove_all(dir);
}

TEST(SimMaritimeCli, RawFramesRectifyOntoTheRectifiedFolder) {
  const fs::path dir = fs::temp_directory_path() / ("tidewatch_test_simcli_raw_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(run("sim maritime -o " + dir.string() +
                " --frames 2 --seed 9 -q --set camera.width_px=192 --set camera.height_px=144"
                " --set output.write_raw=true --set output.image_format=png --set camera.sensor_noise=0"),
            0);
  const io::StereoSequence rectified = io::StereoSequence::open(dir.string());
  io::StereoSequenceOptions options;
  options.prefer_rectified = false;
  const io::StereoSequence raw = io::StereoSequence::open(dir.string(), options);
  ASSERT_TRUE(rectified.source_rectified());
  ASSERT_FALSE(raw.source_rectified());
  ASSERT_EQ(raw.size(), 2);
  EXPECT_NEAR(raw.rectification().focal_px(), rectified.rectification().focal_px(), 1e-9);
  EXPECT_LE(cv::norm(raw.rectification().Q, rectified.rectification().Q, cv::NORM_INF), 1e-9);
  const cv::Rect inner(20, 15, 152, 114);
  for (int i = 0; i < 2; ++i) {
    const io::StereoFrame a = rectified.read(i), b = raw.read(i);
    ASSERT_TRUE(b.rectified);
    EXPECT_LT(cv::norm(a.left(inner), b.left(inner), cv::NORM_L1) / (inner.area() * 3.0), 5.0);
    EXPECT_LT(cv::norm(a.right(inner), b.right(inner), cv::NORM_L1) / (inner.area() * 3.0), 5.0);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tidewatch::sim
