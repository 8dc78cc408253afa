#pragma once
// Running the real `tidewatch` executable from a test: exit code and everything it printed, and a fresh
// temporary directory per test. TIDEWATCH_CLI_PATH is defined for every test target by CMakeLists.txt.
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace tidewatch::testing {

struct CliRun {
  int code = -1;        ///< exit code, -1 if the process did not exit normally
  std::string output;   ///< stdout and stderr together
};

/// Runs a shell command line and collects its output (stdout and stderr).
inline CliRun run_cli_shell(const std::string& command_line) {
  const std::string cmd = "( " + command_line + " ) 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) r.output += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// Runs `tidewatch ARGS` through the shell (ARGS may hold redirections) and collects its output.
inline CliRun run_cli(const std::string& args) { return run_cli_shell(std::string(TIDEWATCH_CLI_PATH) + " " + args); }

/// An empty directory under the system temp dir, unique to this process and `name`.
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("tidewatch_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace tidewatch::testing
