#pragma once
// Shared pieces of the `tidewatch` command line: the subcommand registry, exit codes,
// config loading (-c FILE, --set key=value) and the progress line.
#include <CLI/CLI.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "tidewatch/core/params.hpp"

namespace tidewatch::cli {

/// Documented exit codes (README "Exit codes").
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,      ///< unexpected internal error
  kExitUsage = 2,        ///< bad command line
  kExitInput = 3,        ///< unreadable / missing input (file, camera, directory without images)
  kExitOutput = 4,       ///< cannot write the output directory
  kExitConfig = 5,       ///< config file or --set value invalid
  kExitPartial = 6,      ///< ran to the end but skipped frames (counted in the summary)
};

/// An error a command reports to the user: message printed on stderr, process exits with `code`.
struct UserError : std::runtime_error {
  UserError(int exit_code, const std::string& message) : std::runtime_error(message), code(exit_code) {}
  int code;
};

/// The command line this process was started with (set by main), for the runs' summaries.
std::string& invoked_command_line();

/// A subcommand adds itself to `parent` (the app, or a group such as `sim`) and returns the
/// function to run when it was chosen on the command line.
using CommandSetup = std::function<std::function<int()>(CLI::App& parent)>;
struct RegisteredCommand {
  std::string group;  ///< "" for a top-level command, else e.g. "sim" for `tidewatch sim NAME`
  CommandSetup setup;
};
/// Called from a static initialiser in each cmd_*.cpp. `group` names a parent command.
bool register_command(CommandSetup setup, const std::string& group = "");
std::vector<RegisteredCommand>& registered_commands();

/// Standard --preset/-c/--set options shared by every pipeline command.
struct ConfigOptions {
  std::string file;
  std::vector<std::string> sets;
  std::string preset;  ///< "" / "default": the defaults; else a name of the config type's presets()
  void add_to(CLI::App& sub);
  /// Applies the preset, then the file, then the overrides to `list`; throws UserError(kExitConfig) with
  /// the library's message.
  void apply(ParamList& list, const std::vector<Preset>& presets = {}) const;
};

/// A pipeline config that `tidewatch config` can print, after --preset/-c/--set, as YAML (`--dump`, the
/// text of config/NAME.yaml) or as markdown tables (`--markdown`, the text of docs/config/NAME.md).
using ConfigDumper = std::function<std::string(const ConfigOptions& options, bool markdown)>;
struct RegisteredConfig {
  std::string name;
  std::string title;  ///< one line: whose parameters these are
  ConfigDumper dump;
};
bool register_config(const std::string& name, const std::string& title, ConfigDumper dumper);
std::vector<RegisteredConfig>& registered_configs();

template <class Config, class = void>
struct HasPresets : std::false_type {};
template <class Config>
struct HasPresets<Config, std::void_t<decltype(Config::presets())>> : std::true_type {};

/// The presets of a config type: its static presets() when it has one, else none.
template <class Config>
std::vector<Preset> presets_of() {
  if constexpr (HasPresets<Config>::value) {
    return Config::presets();
  } else {
    return {};
  }
}

/// register_config for a config struct with the usual interface: `describe(Config&)` (found by ADL) for
/// its ParamList and `validate()` for its cross-field checks. Returns true (for a static initialiser).
template <class Config>
bool register_config_of(const std::string& name, const std::string& title) {
  return register_config(name, title, [](const ConfigOptions& options, bool markdown) {
    Config config;
    ParamList list = describe(config);
    options.apply(list, presets_of<Config>());
    config.validate();
    return markdown ? list.dump_markdown() : list.dump_yaml();
  });
}

template <class Config>
Config load_config(const ConfigOptions& options) {
  Config config;
  ParamList list = describe(config);
  options.apply(list, presets_of<Config>());
  return config;
}

/// Rate-limited progress line on stderr: "avoid frame 120/300  57.3 frames/s" (rewritten in place on a
/// terminal, a new line every 5 s otherwise).
class Progress {
 public:
  Progress(std::string what, long total, bool enabled);
  void update(long done);
  void finish();
  double elapsed_s() const;

 private:
  std::string what_;
  long total_;
  bool enabled_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
  long done_ = 0;
};

}  // namespace tidewatch::cli
