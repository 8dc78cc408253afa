#include "cli.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace tidewatch::cli {

std::string& invoked_command_line() {
  static std::string line;
  return line;
}

std::vector<RegisteredCommand>& registered_commands() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

bool register_command(CommandSetup setup, const std::string& group) {
  registered_commands().push_back({group, std::move(setup)});
  return true;
}

std::vector<RegisteredConfig>& registered_configs() {
  static std::vector<RegisteredConfig> configs;
  return configs;
}

bool register_config(const std::string& name, const std::string& title, ConfigDumper dumper) {
  registered_configs().push_back({name, title, std::move(dumper)});
  return true;
}

void ConfigOptions::add_to(CLI::App& sub) {
  sub.add_option("-c,--config", file, "YAML config file (see `tidewatch config --dump`)");
  sub.add_option("--set", sets, "override one parameter: key=value (repeatable)");
  sub.add_option("--preset", preset, "start from a named preset before -c/--set: default, or paper (the published method)");
}

void ConfigOptions::apply(ParamList& list, const std::vector<Preset>& presets) const {
  try {
    apply_preset(list, presets, preset);
    if (!file.empty()) list.load_yaml_file(file);
    for (const auto& s : sets) list.set_assignment(s);
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
}

Progress::Progress(std::string what, long total, bool enabled)
    : what_(std::move(what)), total_(total), enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {
  start_ = last_ = std::chrono::steady_clock::now();
}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(long done) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  // A terminal gets a line rewritten four times a second; a log gets a new line every five seconds.
  if (!enabled_ || now - last_ < (tty_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(5000))) return;
  last_ = now;
  const double rate = static_cast<double>(done) / std::max(1e-9, elapsed_s());
  const char* start = tty_ ? "\r" : "";
  const char* end = tty_ ? "   " : "\n";
  if (total_ > 0) {
    std::fprintf(stderr, "%s%s frame %ld/%ld  %.1f frames/s%s", start, what_.c_str(), done, total_, rate, end);
  } else {
    std::fprintf(stderr, "%s%s frame %ld  %.1f frames/s%s", start, what_.c_str(), done, rate, end);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_ && tty_ && done_ > 0) std::fprintf(stderr, "\n");
}

}  // namespace tidewatch::cli
