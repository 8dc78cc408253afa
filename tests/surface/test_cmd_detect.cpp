// `tidewatch detect` end to end through the CLI: outputs, and the documented errors / fallbacks with
// their exit codes (apps/tidewatch/cli.hpp).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <iterator>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "surface/ray_scene.hpp"
#include "tidewatch/io/point_cloud_io.hpp"

namespace fs = std::filesystem;
namespace tt = tidewatch::surface::testing;

namespace {

struct CliRun {
  int code;
  std::string err;
};

CliRun run_cli(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string(TIDEWATCH_CLI_PATH) + " detect " + args + " 2>" + err.string() + " >/dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

class CmdDetect : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tidewatch_cmd_detect_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "clouds" / "imu");
    // Three ray-cast frames with two obstacles, as PCD, PLY and KITTI files; IMU for two of them.
    tt::RayCamera cam;
    tt::RayScene scene;
    scene.boxes.push_back({{-1.0, 6, -0.2}, {-0.4, 6.5, 0.9}});
    scene.boxes.push_back({{2.0, 11, -0.2}, {3.5, 13, 1.2}});
    tidewatch::PointCloud cloud;
    cloud.points = tt::ray_cast(scene, cam, {}).points;
    tidewatch::io::write_pcd((dir_ / "clouds" / "000000.pcd").string(), cloud, true);
    tidewatch::io::write_ply((dir_ / "clouds" / "000001.ply").string(), cloud, true);
    tidewatch::io::write_kitti_bin((dir_ / "clouds" / "000002.bin").string(), cloud);
    std::ofstream(dir_ / "clouds" / "imu" / "000000.txt") << "0 0 0\n";
    std::ofstream(dir_ / "clouds" / "imu" / "000001.txt") << "0.5 -0.3 0\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(CmdDetect, PointCloudDirectoryWritesJsonlVideoAndClouds) {
  const fs::path out = dir_ / "out";
  // A cloud directory has no calibration: the density's focal length is the ray camera's (250 px).
  const CliRun r =
      run_cli((dir_ / "clouds").string() + " -o " + out.string() + " --save-cloud -q --set density.focal_px=250", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("IMU missing on 1 frames"), std::string::npos) << r.err;
  std::ifstream in(out / "detections.jsonl");
  std::string line;
  int frames = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["plane"]["fallback"], "none");
    EXPECT_NEAR(j["plane"]["offset_m"].get<double>(), 0.7, 0.03);
    EXPECT_EQ(j["obstacles"].size(), 2u) << j["rejected"].dump() << " " << j["points"].dump();
    EXPECT_NEAR(j["obstacles"][0]["range_m"].get<double>(), 6.0, 0.5);
    ++frames;
  }
  EXPECT_EQ(frames, 3);
  EXPECT_TRUE(fs::exists(out / "annotated.mp4"));
  EXPECT_GT(fs::file_size(out / "annotated.mp4"), 0u);
  {
    // One video frame per processed frame (point clouds: the bird's-eye view alone).
    cv::VideoCapture video((out / "annotated.mp4").string());
    ASSERT_TRUE(video.isOpened());
    cv::Mat frame;
    int n = 0;
    while (video.read(frame)) ++n;
    EXPECT_EQ(n, 3);
  }
  EXPECT_TRUE(fs::exists(out / "clouds" / "000001.ply"));
  // The output directory is not overwritten silently.
  EXPECT_EQ(run_cli((dir_ / "clouds").string() + " -o " + out.string() + " -q", dir_).code, 4);
}

TEST_F(CmdDetect, TruncatedCloudIsSkippedAndCounted) {
  const fs::path bad = dir_ / "clouds" / "000003.bin";
  std::ofstream(bad, std::ios::binary) << std::string(40, '\0');  // not a multiple of 16 bytes
  const CliRun r = run_cli((dir_ / "clouds").string() + " -o " + (dir_ / "out2").string() + " -q --no-video", dir_);
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 skipped"), std::string::npos) << r.err;
}

TEST_F(CmdDetect, BadInputsAndConfig) {
  EXPECT_EQ(run_cli((dir_ / "does_not_exist").string() + " -q", dir_).code, 3);
  EXPECT_EQ(run_cli((dir_ / "clouds").string() + " -q --set density.voxel_size_m=-1", dir_).code, 5);
  EXPECT_EQ(run_cli((dir_ / "clouds").string() + " -q --set no.such_key=1", dir_).code, 5);
  EXPECT_EQ(run_cli((dir_ / "clouds").string() + " -q --save-cloud", dir_).code, 2);
  // A calibration missing a field: the error names the file and the field.
  fs::create_directories(dir_ / "stereo" / "framesRectified");
  const cv::Mat grey(48, 64, CV_8UC1, cv::Scalar(100));
  ASSERT_TRUE(cv::imwrite((dir_ / "stereo" / "framesRectified" / "00000000L.png").string(), grey));
  ASSERT_TRUE(cv::imwrite((dir_ / "stereo" / "framesRectified" / "00000000R.png").string(), grey));
  std::ofstream(dir_ / "stereo" / "calibration.yaml") << "%YAML:1.0\n---\nimageSize: [64, 48]\n";
  CliRun r = run_cli((dir_ / "stereo").string() + " -q", dir_);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("calibration.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("M1"), std::string::npos) << r.err;
  // A directory with a calibration but no frames.
  fs::remove_all(dir_ / "stereo" / "framesRectified");
  fs::create_directories(dir_ / "stereo" / "framesRectified");
  r = run_cli((dir_ / "stereo").string() + " -q", dir_);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("no frames"), std::string::npos) << r.err;
}

TEST_F(CmdDetect, StereoSequenceWithMissingImuAndSizeMismatch) {
  const fs::path seq = dir_ / "sim";
  const std::string sim = std::string(TIDEWATCH_CLI_PATH) + " sim maritime -o " + seq.string() +
                          " --frames 3 --seed 4 -q --set camera.width_px=320 --set camera.height_px=240 2>/dev/null";
  ASSERT_EQ(std::system(sim.c_str()), 0);
  fs::remove(seq / "imu" / "00000001.txt");
  CliRun r = run_cli(seq.string() + " -o " + (dir_ / "o1").string() + " -q --set stereo.num_disparities=48", dir_);
  EXPECT_EQ(r.code, 0) << r.err;
  {
    // The annotated video: the left image's size, one frame per stereo pair.
    cv::VideoCapture video((dir_ / "o1" / "annotated.mp4").string());
    ASSERT_TRUE(video.isOpened());
    cv::Mat frame;
    int n = 0;
    while (video.read(frame)) {
      EXPECT_EQ(frame.cols, 320);
      EXPECT_EQ(frame.rows, 240);
      ++n;
    }
    EXPECT_EQ(n, 3);
  }
  EXPECT_NE(r.err.find("IMU missing on 1 frames"), std::string::npos) << r.err;
  {
    // --score reads DIR/ground_truth/%08d.json: a "score" per line and the totals on stderr.
    r = run_cli(seq.string() + " -o " + (dir_ / "o3").string() + " -q --no-video --score --set stereo.num_disparities=48",
                dir_);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("F = "), std::string::npos) << r.err;
    std::ifstream in(dir_ / "o3" / "detections.jsonl");
    std::string line;
    int lines = 0;
    while (std::getline(in, line)) {
      const auto j = nlohmann::json::parse(line);
      ASSERT_TRUE(j.contains("score")) << line.substr(0, 200);
      EXPECT_EQ(j["score"]["truth"].size(), j["score"]["tp"].get<std::size_t>() + j["score"]["fn"].get<std::size_t>() +
                                                static_cast<std::size_t>(std::count_if(
                                                    j["score"]["truth"].begin(), j["score"]["truth"].end(),
                                                    [](const auto& t) { return t["status"] != "counts"; })));
      // The enclosure test's count is that of the obstacles whose reading says dropped, none of them kept.
      ASSERT_TRUE(j["rejected"].contains("enclosed")) << j["rejected"].dump();
      int enclosed = 0;
      for (const auto& o : j["obstacles"]) {
        if (!o.contains("enclosed") || !o["enclosed"]["dropped"].get<bool>()) continue;
        ++enclosed;
        EXPECT_FALSE(o["box_kept"].get<bool>()) << o.dump();
      }
      EXPECT_EQ(j["rejected"]["enclosed"].get<int>(), enclosed);
      // Likewise the boxes joined across a gap: each names the obstacle that took its box.
      int bridged = 0;
      for (const auto& o : j["obstacles"]) {
        if (!o.contains("bridge")) continue;
        ++bridged;
        EXPECT_FALSE(o["box_kept"].get<bool>()) << o.dump();
        EXPECT_LT(o["bridge"]["into"].get<std::size_t>(), j["obstacles"].size());
      }
      EXPECT_EQ(j["rejected"]["bridged"].get<int>(), bridged);
      ++lines;
    }
    EXPECT_EQ(lines, 3);
  }
  // A right image of another size in frame 2: that frame is skipped with the reason, exit code 6.
  const cv::Mat small(100, 100, CV_8UC3, cv::Scalar(90, 120, 60));
  ASSERT_TRUE(cv::imwrite((seq / "framesRectified" / "00000002R.jpg").string(), small));
  r = run_cli(seq.string() + " -o " + (dir_ / "o2").string() + " -q --no-video --set stereo.num_disparities=48", dir_);
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("frame 2 skipped"), std::string::npos) << r.err;
}

TEST_F(CmdDetect, UnreadableImuFileIsNamedOnStderrAndCountedApartFromMissing) {
  // 000001 has an IMU file that does not parse, 000002 none at all.
  std::ofstream(dir_ / "clouds" / "imu" / "000001.txt") << "roll pitch\n";
  const fs::path out = dir_ / "imu_out";
  const CliRun r = run_cli((dir_ / "clouds").string() + " -o " + out.string() +
                               " -q --no-video --set density.focal_px=250", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("frame 1: IMU file unreadable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir_ / "clouds" / "imu" / "000001.txt").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("IMU missing on 2 frames (unreadable on 1)"), std::string::npos) << r.err;
  std::ifstream in(out / "detections.jsonl");
  std::string line;
  std::vector<nlohmann::json> lines;
  while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_FALSE(lines[0].contains("imu_error"));
  ASSERT_TRUE(lines[1].contains("imu_error")) << lines[1]["imu_missing"];
  EXPECT_NE(lines[1]["imu_error"].get<std::string>().find("not a number"), std::string::npos) << lines[1]["imu_error"];
  EXPECT_NE(lines[2]["imu_error"].get<std::string>().find("missing"), std::string::npos) << lines[2]["imu_error"];
}

TEST_F(CmdDetect, TruncatedJpegFrameIsSkippedAndNamed) {
  const fs::path seq = dir_ / "cut";
  const std::string sim = std::string(TIDEWATCH_CLI_PATH) + " sim maritime -o " + seq.string() +
                          " --frames 3 --seed 4 -q --set camera.width_px=320 --set camera.height_px=240 2>/dev/null";
  ASSERT_EQ(std::system(sim.c_str()), 0);
  // Frame 1's left image cut to half its bytes: libjpeg would decode it with a grey lower half.
  const fs::path left = seq / "framesRectified" / "00000001L.jpg";
  std::string bytes;
  {
    std::ifstream in(left, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 1000u);
  std::ofstream(left, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  const CliRun r = run_cli(seq.string() + " -o " + (dir_ / "cut_out").string() +
                               " -q --no-video --set stereo.num_disparities=48", dir_);
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("frame 1 skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("00000001L.jpg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 frames (1 skipped)"), std::string::npos) << r.err;
}
