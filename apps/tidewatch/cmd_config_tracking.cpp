// Registers the tracker's parameters with `tidewatch config --dump`.
#include "cli.hpp"
#include "tidewatch/tracking/config.hpp"

namespace tidewatch::cli {
namespace {
const bool kRegistered = register_config_of<tracking::TrackerConfig>("tracking");
}  // namespace
}  // namespace tidewatch::cli

// The evaluation protocol's options (paper 002, section 4; MODD2 variant) for `tidewatch config --dump eval`.
#include "tidewatch/eval/protocol.hpp"

namespace tidewatch::cli {
namespace {
const bool kEvalRegistered = register_config("eval", [](const ConfigOptions& config_options) {
  eval::EvalOptions options = eval::paper_protocol();
  ParamList list = describe(options);
  config_options.apply(list);
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  return list.dump_yaml();
});
}  // namespace
}  // namespace tidewatch::cli
