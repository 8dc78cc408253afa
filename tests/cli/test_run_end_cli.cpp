// How a run of `tidewatch avoid` ends when it does not end well: interrupted by SIGINT / SIGTERM (the
// outputs are closed as valid files, the summary says "interrupted", exit 128 + signal, a vehicle gets a
// neutral command last), or out of disk (exit 4, the file named, nothing under a final name), and what
// --overwrite leaves of an earlier run (nothing).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "support/cli_process.hpp"
#include "support/cli_run.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/udp.hpp"

namespace {
namespace fs = std::filesystem;
using tidewatch::testing::count_lines;
using tidewatch::testing::run_cli;
using tidewatch::testing::start_cli;
using tidewatch::testing::video_frames;
using tidewatch::testing::wait_exit_code;
using tidewatch::testing::wait_for_lines;

class RunEnd : public tidewatch::testing::RunDirTest {
 protected:
  RunEnd() : RunDirTest("end_") {}
};

void expect_interrupted_run_is_valid(const std::string& out) {
  std::ifstream in(out + "/summary.json");
  ASSERT_TRUE(in) << "no summary.json";
  const auto summary = nlohmann::json::parse(in);
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  const long frames = summary["frames"].get<long>();
  EXPECT_GE(frames, 5);
  EXPECT_EQ(count_lines(out + "/frames.jsonl"), frames);
  std::ifstream jl(out + "/frames.jsonl");
  std::string line;
  while (std::getline(jl, line)) EXPECT_TRUE(nlohmann::json::accept(line)) << line;
  EXPECT_EQ(video_frames(out + "/annotated.mp4"), frames);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
  }
}

TEST_F(RunEnd, SigintStopsAfterTheFrameWithValidOutputs) {
  const pid_t pid = start_cli({"avoid", "synthetic", "--frames", "100000", "-q", "-o", p("out")}, p("log"));
  wait_for_lines(p("out/frames.partial.jsonl"), 5);
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit_code(pid), 130);
  expect_interrupted_run_is_valid(p("out"));
}

TEST_F(RunEnd, SigtermStopsTheSameWay) {
  const pid_t pid = start_cli({"avoid", "synthetic:2", "--frames", "100000", "-q", "-o", p("out")}, p("log"));
  wait_for_lines(p("out/frames.partial.jsonl"), 5);
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit_code(pid), 143);
  expect_interrupted_run_is_valid(p("out"));
}

TEST_F(RunEnd, AnInterruptedFlightEndsWithANeutralCommand) {
  tidewatch::link::UdpSocket vehicle(tidewatch::link::SocketAddress{0x7F000001u, 0});
  const std::string endpoint = "udp:127.0.0.1:" + std::to_string(vehicle.local_address().port);
  const pid_t pid = start_cli({"avoid", "synthetic", "--frames", "100000", "--no-video", "-q", "--mavlink", endpoint,
                               "-o", p("out")},
                              p("log"));
  wait_for_lines(p("out/frames.partial.jsonl"), 20);
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit_code(pid), 130);
  tidewatch::link::FrameParser parser;
  std::vector<tidewatch::link::ManualControl> controls;
  while (auto d = vehicle.receive(0.2)) {
    for (const auto& f : parser.push(d->bytes)) {
      if (auto mc = tidewatch::link::decode<tidewatch::link::ManualControl>(f)) controls.push_back(*mc);
    }
  }
  ASSERT_GE(controls.size(), 20u);
  bool moved = false;
  for (const auto& c : controls) moved = moved || c.x != 0;
  EXPECT_TRUE(moved) << "no command before the interrupt moved the vehicle";
  EXPECT_EQ(controls.back().x, 0);
  EXPECT_EQ(controls.back().y, 0);
  EXPECT_EQ(controls.back().z, 500);
  EXPECT_EQ(controls.back().r, 0);
}

TEST_F(RunEnd, AFullDiskIsAnErrorNamingTheFileAndLeavesNothingFinished) {
  // ulimit -f: past 1000 blocks every write fails (EFBIG), as on a full disk; SIGXFSZ ignored.
  const auto r = tidewatch::testing::run_cli_shell("trap '' XFSZ; ulimit -f 1000; exec " + std::string(TIDEWATCH_CLI_PATH) +
                                                   " avoid synthetic --frames 80 -q -o " + p("out"));
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find(".partial."), std::string::npos) << r.output;
  for (const char* name : {"summary.json", "frames.jsonl", "annotated.mp4"}) {
    EXPECT_FALSE(fs::exists(p("out/") + name)) << name;
  }
}

TEST_F(RunEnd, OverwriteLeavesNothingOfTheEarlierRun) {
  ASSERT_EQ(run_cli("avoid synthetic --frames 3 --save-depth -q -o " + p("out")).code, 0);
  ASSERT_TRUE(fs::exists(p("out/000002_depth.tiff")));
  ASSERT_TRUE(fs::exists(p("out/annotated.mp4")));
  const auto r = run_cli("avoid synthetic --frames 2 --no-video -q --overwrite -o " + p("out"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(p("out/annotated.mp4")));
  EXPECT_FALSE(fs::exists(p("out/000002_depth.tiff")));
  EXPECT_EQ(count_lines(p("out/frames.jsonl")), 2);
}

}  // namespace
