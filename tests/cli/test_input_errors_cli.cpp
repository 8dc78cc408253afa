// Bad input that used to pass unnoticed, through the real executable: a config path that is a directory,
// duplicate config keys, a section given a value, a truncated JPEG among the frames, and what --frames 0
// means.
#include <gtest/gtest.h>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/cli_run.hpp"

namespace {
namespace fs = std::filesystem;
using tidewatch::testing::fresh_temp_dir;
using tidewatch::testing::run_cli;

TEST(InputErrorsCli, ConfigPathThatIsADirectoryIsAConfigError) {
  const fs::path dir = fresh_temp_dir("cfg_dir");
  const auto r = run_cli("avoid synthetic:1 --frames 1 -q -o " + (dir / "out").string() + " -c " + dir.string());
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find(dir.string() + ": is a directory"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(InputErrorsCli, DuplicateKeyAndSectionValueNameTheKey) {
  const fs::path dir = fresh_temp_dir("cfg_dup");
  std::ofstream(dir / "dup.yaml") << "udcp:\n  patch_size_px: 15\n  patch_size_px: 9\n";
  auto r = run_cli("config --dump underwater -c " + (dir / "dup.yaml").string());
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("'udcp.patch_size_px' appears twice (line 2 and line 3)"), std::string::npos) << r.output;
  std::ofstream(dir / "section.yaml") << "udcp: 5\n";
  r = run_cli("config --dump underwater -c " + (dir / "section.yaml").string());
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_EQ(r.output.find("unknown key"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'udcp' is a section"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("expected a mapping"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(InputErrorsCli, AvoidHelpSaysFramesZeroMeansNoLimit) {
  const auto r = run_cli("avoid --help");
  EXPECT_EQ(r.code, 0) << r.output;
  const auto at = r.output.find("--frames");
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
  EXPECT_NE(line.find("0, the default, means no limit"), std::string::npos) << line;
}

TEST(InputErrorsCli, TruncatedJpegIsASkippedFrameNamedWithItsReason) {
  const fs::path dir = fresh_temp_dir("cut_jpeg");
  fs::create_directories(dir / "frames");
  cv::Mat img(120, 160, CV_8UC3);
  cv::randu(img, 0, 255);  // noise: a large file, so half of it ends inside the compressed data
  for (const char* name : {"a.jpg", "b.jpg", "c.jpg"}) ASSERT_TRUE(cv::imwrite((dir / "frames" / name).string(), img));
  const fs::path cut = dir / "frames" / "b.jpg";
  std::string bytes;
  {
    std::ifstream in(cut, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::ofstream(cut, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  const auto r = run_cli("avoid " + (dir / "frames").string() + " -q --no-video --independent -o " + (dir / "out").string());
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_NE(r.output.find("skipped: " + cut.string() + ": JPEG data ends inside the compressed image data"),
            std::string::npos)
      << r.output;
  std::ifstream in(dir / "out" / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["frames"], 2);
  EXPECT_EQ(summary["skipped"], 1);
  fs::remove_all(dir);
}

}  // namespace
