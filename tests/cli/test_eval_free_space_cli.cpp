// `tidewatch eval-free-space` through the real executable: the per-image and total tables, the presets,
// and its errors.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <regex>

#include <unistd.h>

#include "support/cli_run.hpp"

namespace {
namespace fs = std::filesystem;
using tidewatch::testing::run_cli;

const std::string kSuim = std::string(TIDEWATCH_SOURCE_DIR) + "/../shared/data/suim-test";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tw_efs_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(EvalFreeSpaceCli, SyntheticStreamTotalsAddUp) {
  const auto r = run_cli("eval-free-space synthetic:2 --frames 6");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("| synthetic:2 | 6 |"), std::string::npos) << r.output;
  std::smatch m;
  const std::regex total(R"(\| all \| (\d+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \|)");
  ASSERT_TRUE(std::regex_search(r.output, m, total)) << r.output;
  EXPECT_EQ(std::stoi(m[1]), 6);
  EXPECT_EQ(std::stoi(m[3]) + std::stoi(m[4]) + std::stoi(m[5]) + std::stoi(m[6]), 6) << "the four outcomes cover every frame";
}

TEST(EvalFreeSpaceCli, LabelledImagesOneRowEachAndAFileWithOut) {
  const fs::path d = temp_dir("images");
  // One open-water picture (uniform blue above dark rock) and its binary mask.
  cv::Mat img(360, 640, CV_8UC3, cv::Scalar(40, 50, 30));
  img.rowRange(0, 200).setTo(cv::Scalar(200, 170, 60));
  cv::Mat mask(360, 640, CV_8UC1, cv::Scalar(0));
  mask.rowRange(0, 200).setTo(255);
  fs::create_directories(d / "im");
  fs::create_directories(d / "mk");
  ASSERT_TRUE(cv::imwrite((d / "im/a.png").string(), img));
  ASSERT_TRUE(cv::imwrite((d / "mk/a.png").string(), mask));
  const auto r = run_cli("eval-free-space " + (d / "im").string() + " --masks " + (d / "mk").string() +
                         " --mask-kind binary -o " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("| a | 56%"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("escape in open water"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(d / "out/eval_free_space.md"));
  // Images without masks: a usage error that says what is missing.
  const auto bad = run_cli("eval-free-space " + (d / "im").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--masks"), std::string::npos) << bad.output;
  fs::remove_all(d);
}

TEST(EvalFreeSpaceCli, SuimBothPresets) {
  if (!fs::exists(kSuim)) GTEST_SKIP() << "SUIM test data not found at " << kSuim << " (optional real data)";
  for (const std::string preset : {"paper", "default"}) {
    const auto r = run_cli("eval-free-space " + kSuim + " --preset " + preset);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("| w_r_147_ |"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("| all | 8 | 8 |"), std::string::npos) << "all 8 photographs show open water\n" << r.output;
  }
}

}  // namespace
