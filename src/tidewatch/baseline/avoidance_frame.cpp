#include "tidewatch/baseline/avoidance_frame.hpp"

namespace tidewatch::baseline {

double AvoidanceFrame::total_ms() const {
  double sum = 0.0;
  for (const auto& t : times) sum += t.ms;
  return sum;
}

ControlOutput steer(underwater::EscapeController& controller, const AvoidanceFrame& frame) {
  if (frame.size.width <= 0 || frame.size.height <= 0) return controller.neutral();
  if (frame.escape_found) return controller.update_roi(frame.escape_px, frame.surge_error, frame.size);
  return controller.update_no_roi(frame.size);
}

}  // namespace tidewatch::baseline
