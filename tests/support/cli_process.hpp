#pragma once
// Running the real `tidewatch` executable as a child process a test can signal: start it, wait until its
// output shows progress, send SIGINT / SIGTERM, collect the exit code; a fixture with a fresh directory
// per test and readers of what the run left.
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "support/cli_run.hpp"

namespace tidewatch::testing {

/// Starts `tidewatch ARGS` with its stderr in `log` (and its stdout in `out` when given); returns the pid.
inline pid_t start_cli(const std::vector<std::string>& args, const std::string& log, const std::string& out = "") {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    static std::string cli = TIDEWATCH_CLI_PATH;
    argv.push_back(cli.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!freopen(log.c_str(), "w", stderr)) _exit(97);
    if (!out.empty() && !freopen(out.c_str(), "w", stdout)) _exit(97);
    execv(cli.c_str(), argv.data());
    _exit(98);
  }
  return pid;
}

inline long count_lines(const std::string& path) {
  std::ifstream in(path);
  long n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

/// Waits until `done()` holds (or 60 s have passed); returns whether it holds.
inline bool wait_until(const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!done() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return done();
}

/// Waits until `path` has at least `lines` lines (or 60 s).
inline void wait_for_lines(const std::string& path, long lines) {
  wait_until([&] { return count_lines(path) >= lines; });
}

/// Files in `dir` whose name ends with `suffix`.
inline long count_files(const std::string& dir, const std::string& suffix) {
  std::error_code ec;
  long n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) ++n;
  }
  return n;
}

/// The child's exit code, -1 if it did not exit normally.
inline int wait_exit_code(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The whole text of a file ("" when it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Frames of a video that can be decoded.
inline long video_frames(const std::string& path) {
  cv::VideoCapture video(path, cv::CAP_FFMPEG);
  long n = 0;
  cv::Mat f;
  while (video.read(f)) ++n;
  return n;
}

/// A fresh temporary directory per test, named by `tag` and the test, removed after it; p(name) is a path
/// in it.
class RunDirTest : public ::testing::Test {
 protected:
  explicit RunDirTest(std::string tag) : tag_(std::move(tag)) {}
  void SetUp() override {
    dir_ = fresh_temp_dir(tag_ + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;

 private:
  std::string tag_;
};

}  // namespace tidewatch::testing
