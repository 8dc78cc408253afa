// `tidewatch baseline train` end to end: inputs as directories and globs, pairing, and the error paths
// (count mismatch, unmatched stems, unreadable files, size mismatch, existing output, bad --set).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tidewatch/baseline/water_model.hpp"

namespace tidewatch::baseline {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class BaselineCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tidewatch_baseline_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "images");
    fs::create_directories(dir_ / "masks");
    // The layout `tidewatch sim underwater` writes: images/%06d.png, masks/%06d.png with 255 = free.
    for (int i = 1; i <= 3; ++i) {
      cv::Mat img(120, 160, CV_8UC3, cv::Scalar(150, 90, 20));
      cv::Mat mask(120, 160, CV_8U, cv::Scalar(255));
      const cv::Rect box(20 * i, 30, 50, 40);
      cv::rectangle(img, box, cv::Scalar(60, 140, 200), cv::FILLED);
      cv::rectangle(mask, box, cv::Scalar(0), cv::FILLED);
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", i);
      cv::imwrite((dir_ / "images" / name).string(), img);
      cv::imwrite((dir_ / "masks" / name).string(), mask);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string("'") + TIDEWATCH_CLI_PATH + "' " + args + " >'" + out.string() + "' 2>'" +
                            err.string() + "'";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  std::string d(const std::string& rel) const { return "'" + (dir_ / rel).string() + "'"; }
  std::string small_frame() const { return " --set frame.width_px=160 --set frame.height_px=120 --set slic.region_size_px=10"; }

  fs::path dir_;
};

TEST_F(BaselineCli, TrainsFromDirectoriesAndGlobsAndWritesALoadableModel) {
  CliRun r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " + d("m.yml") +
              small_frame());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("trained on 3 images"), std::string::npos) << r.out;
  const WaterModel m = load_model((dir_ / "m.yml").string());
  EXPECT_EQ(m.training.images, 3);
  EXPECT_EQ(m.training.width_px, 160);
  // Globs (quoted, so the program expands them) and pairing by order.
  r = run("baseline train " + d("images/*.png") + " --masks " + d("masks/00000?.png") +
          " --mask-kind binary --pair order -o " + d("m2.yml") + small_frame());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(load_model((dir_ / "m2.yml").string()).prototypes, m.prototypes) << "same pairs, same model";
}

TEST_F(BaselineCli, EvalPrintsTheTableAndDraws) {
  CliRun r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " + d("m.yml") +
                 small_frame());
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("baseline eval " + d("images") + " --masks " + d("masks") + " --mask-kind binary -m " + d("m.yml") +
          " --draw " + d("pics") + small_frame());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| 000001.png |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 images: safe escape "), std::string::npos) << r.out;
  // Box at x = 20..70 of 160: the free region's centre of mass lies right of it, its circle in water.
  EXPECT_NE(r.out.find("| found | yes |"), std::string::npos) << r.out;
  for (const char* name : {"000001.png", "000002.png", "000003.png"}) {
    const cv::Mat pic = cv::imread((dir_ / "pics" / name).string());
    EXPECT_EQ(pic.size(), cv::Size(160, 120)) << name;
  }
  // A model file that is not one: exit 3, named.
  { std::ofstream(dir_ / "bad.yml") << "kind: something-else\n"; }
  r = run("baseline eval " + d("images") + " --masks " + d("masks") + " --mask-kind binary -m " + d("bad.yml") +
          small_frame());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("bad.yml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tidewatch-superpixel-water-model"), std::string::npos) << r.err;
}

TEST_F(BaselineCli, CountMismatchAndUnmatchedStemsAreInputErrors) {
  fs::remove(dir_ / "masks" / "000003.png");
  CliRun r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary --pair order -o " +
              d("m.yml") + small_frame());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("3 images but 2 masks"), std::string::npos) << r.err;
  r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " + d("m.yml") +
          small_frame());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("000003.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("same file stem"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.yml"));
}

TEST_F(BaselineCli, UnreadableAndMissingFilesAreNamed) {
  { std::ofstream(dir_ / "images" / "000002.png") << "not a png"; }
  CliRun r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " + d("m.yml") +
              small_frame());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("cannot read image"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("000002.png"), std::string::npos) << r.err;
  r = run("baseline train " + d("nowhere") + " --masks " + d("masks") + " -o " + d("m.yml"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
  r = run("baseline train " + d("images/*.jpg") + " --masks " + d("masks") + " -o " + d("m.yml"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("matches no file"), std::string::npos) << r.err;
}

TEST_F(BaselineCli, MaskOfAnotherShapeIsAnInputError) {
  cv::imwrite((dir_ / "masks" / "000001.png").string(), cv::Mat(50, 200, CV_8U, cv::Scalar(255)));
  const CliRun r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " +
                    d("m.yml") + small_frame());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("160x120"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("200x50"), std::string::npos) << r.err;
}

TEST_F(BaselineCli, ExistingOutputBadConfigAndNoFreeSpace) {
  { std::ofstream(dir_ / "m.yml") << "keep me"; }
  CliRun r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " + d("m.yml") +
              small_frame());
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_EQ(slurp(dir_ / "m.yml"), "keep me");
  r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " + d("n.yml") +
          " --set slic.region_size_px=1000");
  EXPECT_EQ(r.code, 5);
  EXPECT_NE(r.err.find("slic.region_size_px"), std::string::npos) << r.err;
  // Binary masks read as SUIM: white = class SR (sea floor), black = water; the labels are inverted. It
  // trains, but warns.
  r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind suim -o " + d("n.yml") +
          small_frame());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("--mask-kind binary"), std::string::npos) << r.err;
  // Masks with no free pixel at all: an input error that names the likely cause.
  for (int i = 1; i <= 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    cv::imwrite((dir_ / "masks" / name).string(), cv::Mat(120, 160, CV_8U, cv::Scalar(0)));
  }
  r = run("baseline train " + d("images") + " --masks " + d("masks") + " --mask-kind binary -o " + d("z.yml") +
          small_frame());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("--mask-kind"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tidewatch::baseline
