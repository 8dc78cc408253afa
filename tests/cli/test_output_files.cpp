// The CLI's output files: nothing is renamed to its final name unless every write, the flush and the close
// succeeded (a full disk is simulated with RLIMIT_FSIZE: writes past the limit fail with EFBIG);
// --overwrite replaces only an earlier run's directory; SIGINT/SIGTERM are a request to stop.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.hpp"
#include "interrupt.hpp"
#include "output_files.hpp"
#include "support/cli_run.hpp"

namespace tidewatch::cli {
namespace {
namespace fs = std::filesystem;

class OutputFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fresh_temp_dir(std::string("out_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

/// Runs `body` in a child process whose files may not grow past `limit_bytes`; returns the child's exit
/// code (the body returns it), or -1 when the child did not exit normally.
int with_file_size_limit(rlim_t limit_bytes, const std::function<int()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // past the limit, write() fails with EFBIG instead of killing us
    const rlimit limit{limit_bytes, limit_bytes};
    setrlimit(RLIMIT_FSIZE, &limit);
    int code = 99;
    try {
      code = body();
    } catch (...) {
      code = 98;
    }
    _exit(code);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// 0 when `f` throws UserError(kExitOutput) naming `file`; 1 when it does not throw; 2 for another error.
int expect_output_error(const std::function<void()>& f, const std::string& file) {
  try {
    f();
  } catch (const UserError& e) {
    return e.code == kExitOutput && std::string(e.what()).find(file) != std::string::npos ? 0 : 2;
  }
  return 1;
}

TEST_F(OutputFiles, TextFileAppearsUnderItsNameOnlyWhenCommitted) {
  PartialTextFile f(p("frames.jsonl"));
  f.write_line("{\"index\": 0}");
  f.write_line("{\"index\": 1}");
  EXPECT_TRUE(fs::exists(p("frames.partial.jsonl")));
  EXPECT_FALSE(fs::exists(p("frames.jsonl")));
  f.commit();
  EXPECT_FALSE(fs::exists(p("frames.partial.jsonl")));
  std::ifstream in(p("frames.jsonl"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{\"index\": 0}\n{\"index\": 1}\n");
}

TEST_F(OutputFiles, AFullDiskFailsTheTextFileAndLeavesItPartial) {
  const std::string path = p("frames.jsonl");
  const int code = with_file_size_limit(4096, [&] {
    return expect_output_error([&] {
      PartialTextFile f(path);
      for (int i = 0; i < 1000; ++i) f.write_line(std::string(100, 'x'));
      f.commit();
    }, "frames.partial.jsonl");
  });
  EXPECT_EQ(code, 0);
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(OutputFiles, AFullDiskFailsTheAtomicWriteOfASummary) {
  const std::string path = p("summary.json");
  const int code = with_file_size_limit(512, [&] {
    return expect_output_error([&] { write_file_atomic(path, std::string(5000, 'x')); }, "summary.partial.json");
  });
  EXPECT_EQ(code, 0);
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(OutputFiles, VideoIsReadBackWithEveryFrameWritten) {
  PartialVideo v(p("annotated.mp4"), 10.0);
  cv::Mat frame(120, 160, CV_8UC3);
  for (int i = 0; i < 7; ++i) {
    frame.setTo(cv::Scalar(20 * i, 100, 200 - 20 * i));
    v.write(frame);
  }
  v.commit();
  cv::VideoCapture back(p("annotated.mp4"), cv::CAP_FFMPEG);
  ASSERT_TRUE(back.isOpened());
  int frames = 0;
  cv::Mat f;
  while (back.read(f)) ++frames;
  EXPECT_EQ(frames, 7);
}

TEST_F(OutputFiles, AFullDiskFailsTheVideo) {
  const std::string path = p("annotated.mp4");
  const int code = with_file_size_limit(20000, [&] {
    return expect_output_error([&] {
      PartialVideo v(path, 10.0);
      cv::Mat frame(360, 640, CV_8UC3);
      cv::RNG rng(1);
      for (int i = 0; i < 30; ++i) {
        rng.fill(frame, cv::RNG::UNIFORM, 0, 256);  // noise: poorly compressible, so the limit is reached
        v.write(frame);
      }
      v.commit();
    }, "annotated.partial.mp4");
  });
  EXPECT_EQ(code, 0);
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(OutputFiles, OverwriteReplacesOnlyAnEarlierRunsDirectory) {
  const std::string run = p("run");
  prepare_output_dir(run, false);
  std::ofstream(fs::path(run) / "000001_depth.tiff") << "old";
  fs::create_directories(fs::path(run) / "clouds");
  EXPECT_THROW(prepare_output_dir(run, false), UserError);  // not empty
  prepare_output_dir(run, true);
  EXPECT_FALSE(fs::exists(fs::path(run) / "000001_depth.tiff"));
  EXPECT_FALSE(fs::exists(fs::path(run) / "clouds"));

  const std::string mine = p("mine");
  fs::create_directories(mine);
  std::ofstream(fs::path(mine) / "notes.txt") << "keep";
  EXPECT_EQ(expect_output_error([&] { prepare_output_dir(mine, true); }, "no .tidewatch-run"), 0);
  EXPECT_TRUE(fs::exists(fs::path(mine) / "notes.txt"));
}

TEST(Interrupt, FirstSignalIsARequestTheSecondEndsTheProcess) {
  const pid_t pid = fork();
  if (pid == 0) {
    install_interrupt_handlers();
    if (interrupt_requested()) _exit(2);
    raise(SIGINT);
    if (!interrupt_requested() || interrupt_signal() != SIGINT || interrupted_exit_code() != 130) _exit(3);
    raise(SIGTERM);  // the second signal: default action
    _exit(4);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
}

}  // namespace
}  // namespace tidewatch::cli
