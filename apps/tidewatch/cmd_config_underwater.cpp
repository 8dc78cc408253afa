// Registers the underwater pipeline's parameters with `tidewatch config --dump`.
#include "cli.hpp"
#include "tidewatch/underwater/config.hpp"

namespace tidewatch::cli {
namespace {
const bool kRegistered = register_config("underwater", [](const std::string& file, const std::vector<std::string>& sets) {
  underwater::UnderwaterConfig config;
  ParamList list = describe(config);
  ConfigOptions{file, sets}.apply(list);
  config.validate();
  return list.dump_yaml();
});
}  // namespace
}  // namespace tidewatch::cli
