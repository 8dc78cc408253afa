// Registers the tracker's parameters with `tidewatch config --dump`.
#include "cli.hpp"
#include "tidewatch/tracking/config.hpp"

namespace tidewatch::cli {
namespace {
const bool kRegistered = register_config("tracking", [](const std::string& file, const std::vector<std::string>& sets) {
  tracking::TrackerConfig config;
  ParamList list = describe(config);
  ConfigOptions{file, sets}.apply(list);
  config.validate();
  return list.dump_yaml();
});
}  // namespace
}  // namespace tidewatch::cli
