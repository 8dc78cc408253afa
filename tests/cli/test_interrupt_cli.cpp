// SIGINT / SIGTERM in the frame loops of `sim underwater`, `baseline eval` and `compare`: the run stops after
// the frame it is working on, every file it leaves is complete (no `.partial` name left), what it reports
// covers exactly the frames done, and it exits with 128 + the signal's number.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "support/cli_process.hpp"
#include "support/cli_run.hpp"

namespace {
namespace fs = std::filesystem;
using tidewatch::testing::count_files;
using tidewatch::testing::count_lines;
using tidewatch::testing::run_cli;
using tidewatch::testing::start_cli;
using tidewatch::testing::read_text;
using tidewatch::testing::video_frames;
using tidewatch::testing::wait_exit_code;
using tidewatch::testing::wait_until;

class CommandInterrupt : public tidewatch::testing::RunDirTest {
 protected:
  CommandInterrupt() : RunDirTest("int_") {}

  // Labelled frames as `sim underwater` writes them (small, so they render fast), and a baseline model
  // trained on the first few.
  void make_labelled(int frames) {
    auto r = run_cli("sim underwater -o " + p("sim") + " --frames " + std::to_string(frames) +
                     " --seed 4 --set width_px=160 --set height_px=90");
    ASSERT_EQ(r.code, 0) << r.output;
    r = run_cli("baseline train " + p("sim/images/00000[0-3].png") + " --masks " + p("sim/masks/00000[0-3].png") +
                " --mask-kind binary -o " + p("model.yml"));
    ASSERT_EQ(r.code, 0) << r.output;
  }
};

void expect_no_partial_files(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
  }
}

TEST_F(CommandInterrupt, SimUnderwaterKeepsEveryFrameItWrote) {
  const pid_t pid = start_cli({"sim", "underwater", "-o", p("out"), "--frames", "100000", "--set", "width_px=64",
                               "--set", "height_px=36"},
                              p("log"));
  tidewatch::testing::wait_for_lines(p("out/frames.partial.jsonl"), 5);
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit_code(pid), 130) << read_text(p("log"));
  const long frames = count_lines(p("out/frames.jsonl"));
  EXPECT_GE(frames, 5);
  EXPECT_LT(frames, 100000);
  EXPECT_EQ(count_files(p("out/images"), ".png"), frames);
  EXPECT_EQ(count_files(p("out/range"), ".tiff"), frames);
  EXPECT_EQ(count_files(p("out/masks"), ".png"), frames);
  std::ifstream world(p("out/world.json"));
  EXPECT_TRUE(nlohmann::json::accept(world));
  expect_no_partial_files(p("out"));
  EXPECT_NE(read_text(p("log")).find("(interrupted)"), std::string::npos) << read_text(p("log"));
}

TEST_F(CommandInterrupt, BaselineEvalReportsTheImagesDone) {
  make_labelled(300);
  const pid_t pid = start_cli({"baseline", "eval", p("sim/images"), "--masks", p("sim/masks"), "--mask-kind", "binary",
                               "-m", p("model.yml"), "--draw", p("pics")},
                              p("log"), p("stdout"));
  wait_until([&] { return count_files(p("pics"), ".png") >= 3; });
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit_code(pid), 143) << read_text(p("log"));
  const std::string out = read_text(p("stdout"));
  const long drawn = count_files(p("pics"), ".png");
  EXPECT_GE(drawn, 3);
  EXPECT_LT(drawn, 300);
  const std::regex rows(R"(\n\| \d{6}\.png \|)");
  const long table_rows = std::distance(std::sregex_iterator(out.begin(), out.end(), rows), std::sregex_iterator());
  EXPECT_EQ(table_rows, drawn) << out;
  EXPECT_NE(out.find(std::to_string(drawn) + " images: safe escape"), std::string::npos) << out;
  EXPECT_NE(out.find("(interrupted after " + std::to_string(drawn) + " of 300 images)"), std::string::npos) << out;
  expect_no_partial_files(p("pics"));
}

TEST_F(CommandInterrupt, CompareWritesTheTableAndVideoOfTheFramesDone) {
  make_labelled(200);
  const pid_t pid = start_cli({"compare", p("sim"), "--mask-kind", "binary", "--model", p("model.yml"), "-o", p("out")},
                              p("log"), p("stdout"));
  wait_until([&] { return fs::exists(p("out/compare.partial.mp4")); });
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit_code(pid), 130) << read_text(p("log"));
  const std::string md = read_text(p("out/compare.md"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(md, m, std::regex(R"(Interrupted: the figures cover the (\d+) test frames done)"))) << md;
  const long frames = std::stol(m[1]);
  EXPECT_GE(frames, 1);
  EXPECT_LT(frames, 200);
  EXPECT_NE(md.find("| Rodriguez-Teiles et al. [12] (superpixel baseline) | "), std::string::npos) << md;
  EXPECT_NE(md.find(" | " + std::to_string(frames) + " |\n"), std::string::npos) << "the frame column\n" << md;
  EXPECT_EQ(video_frames(p("out/compare.mp4")), frames);
  EXPECT_EQ(read_text(p("stdout")), md);
  expect_no_partial_files(p("out"));
}

}  // namespace
