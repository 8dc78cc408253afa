#pragma once
// A `tidewatch` child process for tests that need it running while they act on it (signals, a second
// process, a proxy in between): started with posix_spawn, its stdout and stderr in a log file, killed
// (SIGKILL) on destruction if it is still running. TIDEWATCH_CLI_PATH is defined by CMakeLists.txt.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace tidewatch::testing {

class ChildProcess {
 public:
  /// Starts `tidewatch ARGS`; stdout and stderr go to `log_path`. started() is false if it could not.
  ChildProcess(const std::vector<std::string>& args, const std::string& log_path) : log_path_(log_path) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(TIDEWATCH_CLI_PATH));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    if (posix_spawn(&pid_, TIDEWATCH_CLI_PATH, &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~ChildProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      wait(10.0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void signal(int sig) const {
    if (pid_ > 0 && !exited_) ::kill(pid_, sig);
  }
  /// Exit code, waiting at most timeout_s; -1 if it is still running, 128 + signal if a signal ended it.
  int wait(double timeout_s) {
    if (exited_) return code_;
    const auto t0 = std::chrono::steady_clock::now();
    while (true) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return code_;
      }
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  /// Everything it printed so far.
  std::string log() const {
    std::ifstream in(log_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  std::string log_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

}  // namespace tidewatch::testing
