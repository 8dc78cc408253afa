#include "tidewatch/eval/surface_tracking_config.hpp"

#include <stdexcept>

namespace tidewatch::eval {

void SurfaceTrackingConfig::describe(ParamList& list) {
  {
    ScopedPrefix s(list, "surface");
    surface.describe(list);
  }
  {
    ScopedPrefix s(list, "tracking");
    tracking.describe(list);
  }
  {
    ScopedPrefix s(list, "eval");
    eval.describe(list);
  }
}

void SurfaceTrackingConfig::validate() const {
  surface.validate();
  tracking.validate();
  try {
    eval.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace tidewatch::eval
