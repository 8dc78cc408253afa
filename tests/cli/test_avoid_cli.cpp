// `tidewatch avoid` end to end through the real executable: outputs, exit codes, error messages.
#include <gtest/gtest.h>

#include "support/cli_run.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <unistd.h>

namespace {
namespace fs = std::filesystem;

using Run = tidewatch::testing::CliRun;
Run run(const std::string& args) { return tidewatch::testing::run_cli(args); }

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tw_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::vector<nlohmann::json> read_jsonl(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
  return out;
}

TEST_F(CliTest, SyntheticRunWritesEveryOutput) {
  const auto r = run("avoid synthetic:4 --frames 6 --save-depth -q -o " + p("out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const auto lines = read_jsonl(p("out/frames.jsonl"));
  ASSERT_EQ(lines.size(), 6u);
  for (const auto& j : lines) {
    for (const char* key : {"index", "time_s", "A", "escape", "valid", "fallback", "errors", "setpoints", "pwm_us", "times_ms"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_EQ(j["pwm_us"].size(), 3u);
    EXPECT_TRUE(j["escape"]["x_norm"].is_number());
  }
  EXPECT_TRUE(fs::exists(p("out/annotated.mp4")));
  EXPECT_TRUE(fs::exists(p("out/summary.json")));
  EXPECT_FALSE(fs::exists(p("out/frames.partial.jsonl")));
  const cv::Mat depth = cv::imread(p("out/000005_depth.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(depth.empty());
  EXPECT_EQ(depth.type(), CV_32FC1);
  EXPECT_EQ(depth.size(), cv::Size(640, 360));
  EXPECT_NE(r.output.find("6 frames"), std::string::npos) << r.output;
}

TEST_F(CliTest, ImageInputsNameDepthAfterTheirStem) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(180, 150, 60));
  cv::rectangle(img, cv::Rect(0, 0, 200, 480), cv::Scalar(30, 40, 50), -1);
  ASSERT_TRUE(cv::imwrite(p("reef_01.png"), img));
  const auto r = run("avoid " + p("reef_01.png") + " --save-depth -q -o " + p("out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat depth = cv::imread(p("out/reef_01_depth.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(depth.empty());
  EXPECT_EQ(depth.size(), cv::Size(640, 480)) << "depth is written at the input resolution";
}

TEST_F(CliTest, BadInputsGiveDocumentedExitCodes) {
  auto r = run("avoid " + p("nope.mp4") + " -q -o " + p("o1"));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("nope.mp4"), std::string::npos);
  fs::create_directories(p("empty"));
  r = run("avoid " + p("empty") + " -q -o " + p("o2"));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no image files"), std::string::npos) << r.output;
  r = run("avoid cam:97 -q -o " + p("o3"));
  EXPECT_EQ(r.code, 3) << r.output;
  r = run("avoid synthetic --frames 1 --set roi.radius_px=9999 -q -o " + p("o4"));
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("roi.radius_px"), std::string::npos) << r.output;
  r = run("avoid synthetic --frames 1 --set nonsense.key=1 -q -o " + p("o5"));
  EXPECT_EQ(r.code, 5) << r.output;
  r = run("avoid synthetic:abc --frames 1 -q -o " + p("o6"));
  EXPECT_EQ(r.code, 3) << r.output;
  std::ofstream(p("cfg.yaml")) << "udcp:\n  t_min: 2.0\n";
  r = run("avoid synthetic --frames 1 -c " + p("cfg.yaml") + " -q -o " + p("o7"));
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("udcp.t_min"), std::string::npos) << r.output;
}

TEST_F(CliTest, RefusesToOverwriteOutputsUnlessAsked) {
  fs::create_directories(p("out"));
  std::ofstream(p("out/keep.txt")) << "x";
  auto r = run("avoid synthetic --frames 1 -q -o " + p("out"));
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_TRUE(fs::exists(p("out/keep.txt")));
  // --overwrite replaces only the directory of an earlier run, never one holding someone else's files.
  r = run("avoid synthetic --frames 1 -q --overwrite -o " + p("out"));
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_TRUE(fs::exists(p("out/keep.txt")));
  ASSERT_EQ(run("avoid synthetic --frames 1 -q -o " + p("run")).code, 0);
  r = run("avoid synthetic --frames 1 -q --overwrite -o " + p("run"));
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST_F(CliTest, SkippedFramesAreCountedAndReported) {
  cv::Mat img(360, 640, CV_8UC3, cv::Scalar(180, 150, 60));
  fs::create_directories(p("frames"));
  ASSERT_TRUE(cv::imwrite(p("frames/000.png"), img));
  std::ofstream(p("frames/001.png")) << "broken";
  ASSERT_TRUE(cv::imwrite(p("frames/002.png"), img));
  const auto r = run("avoid " + p("frames") + " -q -o " + p("out"));
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_NE(r.output.find("001.png"), std::string::npos) << r.output;
  EXPECT_EQ(read_jsonl(p("out/frames.jsonl")).size(), 2u);
}

TEST_F(CliTest, ConfigDumpRoundTrips) {
  auto r = run("config --dump underwater --set roi.radius_px=33");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("radius_px: 33"), std::string::npos);
  std::ofstream(p("dump.yaml")) << r.output;
  r = run("config --dump underwater -c " + p("dump.yaml"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("radius_px: 33"), std::string::npos);
}

}  // namespace
