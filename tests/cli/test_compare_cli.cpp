// `tidewatch compare` and `tidewatch avoid --method superpixel` through the real executable.
#include <gtest/gtest.h>

#include "support/cli_run.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace {
namespace fs = std::filesystem;

using Run = tidewatch::testing::CliRun;
Run run(const std::string& args) { return tidewatch::testing::run_cli(args); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tw_cmp_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CompareCli, ShortSyntheticClipHasBothRowsAndQuality) {
  const fs::path d = temp_dir("synthetic");
  const auto r = run("compare synthetic:2 --frames 12 -o " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("| Rodriguez-Teiles et al. [12] (superpixel baseline) | "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| our method (UDCP) | "), std::string::npos) << r.output;
  // UDCP is timed alone and right after each baseline frame; both rows and both ratios are reported.
  EXPECT_NE(r.output.find("| our method (UDCP), right after each baseline frame | "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("faster than the baseline"), std::string::npos);
  EXPECT_NE(r.output.find("x when it runs right after each baseline frame"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("safe escape"), std::string::npos);
  // Default: 2-fold cross-validation, and the note says which frames trained and tested each fold.
  EXPECT_NE(r.output.find("2-fold cross-validation"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trained on frames 6-11, tested on frames 0-5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trained on frames 0-5, tested on frames 6-11"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| 12 |"), std::string::npos) << "every frame is tested once\n" << r.output;
  EXPECT_NE(r.output.find("Safe escapes per fold"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(d / "out/compare.md"));
  EXPECT_TRUE(fs::exists(d / "out/compare.mp4"));
  fs::remove_all(d);
}

TEST(CompareCli, SingleSplitAndFoldLimits) {
  const fs::path d = temp_dir("folds");
  auto r = run("compare synthetic:2 --frames 6 --folds 1 --no-video -o " + (d / "one").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("baseline trained on frames 0-2 (first half), both methods tested on frames 3-5 (second half)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("| 3 |"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("per fold"), std::string::npos) << r.output;
  // More folds than labelled frames is a usage error naming the option.
  r = run("compare synthetic:2 --frames 3 --folds 4 --no-video -o " + (d / "many").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--folds 4"), std::string::npos) << r.output;
  fs::remove_all(d);
}

TEST(CompareCli, InputErrors) {
  const fs::path d = temp_dir("errors");
  auto r = run("compare " + (d / "no-such-input").string() + " -o " + (d / "o1").string());
  EXPECT_EQ(r.code, 3) << r.output;
  // Images without masks and no model: nothing to train the baseline on.
  r = run("sim underwater -o " + (d / "sim").string() + " --frames 2 --seed 1");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("compare " + (d / "sim/images").string() + " -o " + (d / "o2").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--model"), std::string::npos) << r.output;
  fs::remove_all(d);
}

TEST(AvoidCli, SuperpixelMethodRunsWithATrainedModel) {
  const fs::path d = temp_dir("superpixel");
  auto r = run("sim underwater -o " + (d / "sim").string() + " --frames 4 --seed 3");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("baseline train " + (d / "sim/images").string() + " --masks " + (d / "sim/masks").string() +
          " --mask-kind binary -o " + (d / "model.yml").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("avoid synthetic:3 --frames 3 -q --method superpixel --model " + (d / "model.yml").string() + " -o " +
          (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(d / "out/frames.jsonl");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    EXPECT_NE(line.find("\"method\":\"superpixel\""), std::string::npos) << line;
    EXPECT_NE(line.find("\"pwm_us\""), std::string::npos);
    ++n;
  }
  EXPECT_EQ(n, 3);
  r = run("avoid synthetic --frames 1 -q --method superpixel -o " + (d / "o2").string());
  EXPECT_EQ(r.code, 2) << r.output;  // --model missing
  r = run("avoid synthetic --frames 1 -q --method superpixel --model " + (d / "missing.yml").string() + " -o " +
          (d / "o3").string());
  EXPECT_EQ(r.code, 3) << r.output;
  fs::remove_all(d);
}

}  // namespace
