// tidewatch: the command-line front end. Each subcommand lives in its own cmd_*.cpp and
// registers itself; this file only parses, dispatches and maps errors to exit codes.
#include <iostream>
#include <map>

#include "cli.hpp"

namespace {
const std::map<std::string, std::string> kGroups = {
    {"sim", "synthetic data: scenes with ground truth, the simulated vehicle, the course benchmark"},
};
}  // namespace

int main(int argc, char** argv) {
  using namespace tidewatch::cli;
  for (int i = 0; i < argc; ++i) {
    std::string word = i == 0 ? "tidewatch" : argv[i];
    if (word.find_first_of(" \t'\"") != std::string::npos) word = "'" + word + "'";
    invoked_command_line() += (i == 0 ? "" : " ") + word;
  }
  CLI::App app{"tidewatch: real-time obstacle detection and avoidance for small marine robots"};
  app.require_subcommand(1);
  std::map<std::string, CLI::App*> groups;
  std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
  for (auto& command : registered_commands()) {
    CLI::App* parent = &app;
    if (!command.group.empty()) {
      auto& g = groups[command.group];
      if (!g) {
        const auto it = kGroups.find(command.group);
        g = app.add_subcommand(command.group, it == kGroups.end() ? command.group : it->second);
        g->require_subcommand(1);
      }
      parent = g;
    }
    const auto before = parent->get_subcommands([](const CLI::App*) { return true; });
    auto run = command.setup(*parent);
    const auto after = parent->get_subcommands([](const CLI::App*) { return true; });
    if (after.size() > before.size()) runners.emplace_back(after.back(), std::move(run));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  try {
    for (auto& [sub, run] : runners) {
      if (sub->parsed()) return run();
    }
    std::cerr << "tidewatch: no subcommand given (see --help)\n";
    return kExitUsage;
  } catch (const UserError& e) {
    std::cerr << "tidewatch: " << e.what() << "\n";
    return e.code;
  } catch (const tidewatch::ConfigError& e) {
    std::cerr << "tidewatch: " << e.what() << "\n";
    return kExitConfig;
  } catch (const std::exception& e) {
    std::cerr << "tidewatch: internal error: " << e.what() << "\n";
    return kExitFailure;
  }
}
