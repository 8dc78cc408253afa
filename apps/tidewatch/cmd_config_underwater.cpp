// Registers the underwater pipeline's parameters with `tidewatch config --dump`.
#include "cli.hpp"
#include "tidewatch/underwater/config.hpp"

namespace tidewatch::cli {
namespace {
const bool kRegistered = register_config_of<underwater::UnderwaterConfig>("underwater");
}  // namespace
}  // namespace tidewatch::cli
