// `tidewatch config --dump [PIPELINE]`: prints every parameter with its default (or the value after
// -c/--set), unit, valid range and doc, as YAML that `-c` reads back.
#include <iostream>

#include "cli.hpp"

namespace tidewatch::cli {
namespace {

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("config", "print the configuration of a pipeline");
  struct Opts {
    bool dump = false;
    std::string pipeline;
    ConfigOptions config;
  };
  auto opts = std::make_shared<Opts>();
  sub->add_flag("--dump", opts->dump, "print the parameters as YAML (defaults, or after -c/--set)");
  sub->add_option("pipeline", opts->pipeline, "pipeline name (default: all)");
  opts->config.add_to(*sub);
  return [opts]() -> int {
    if (!opts->dump) throw UserError(kExitUsage, "config: nothing to do (did you mean --dump?)");
    bool found = false;
    for (const auto& [name, dumper] : registered_configs()) {
      if (!opts->pipeline.empty() && opts->pipeline != name) continue;
      found = true;
      std::cout << "# --- pipeline: " << name << " (config/" << name << ".yaml)\n";
      try {
        std::cout << dumper(opts->config);
      } catch (const ConfigError& e) {
        throw UserError(kExitConfig, e.what());
      }
    }
    if (!found) {
      std::string names;
      for (const auto& c : registered_configs()) names += " " + c.first;
      throw UserError(kExitUsage, "config: unknown pipeline '" + opts->pipeline + "' (one of:" + names + ")");
    }
    return kExitOk;
  };
});

}  // namespace
}  // namespace tidewatch::cli
