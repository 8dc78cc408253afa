#include "tidewatch/underwater/control.hpp"

#include <algorithm>
#include <cmath>

namespace tidewatch::underwater {

ControlErrors control_errors(const cv::Point2d& escape_px, double roi_mean_depth, cv::Size size) {
  const double cx = size.width / 2.0;
  const double cy = size.height / 2.0;
  ControlErrors e;
  if (cx <= 0.0 || cy <= 0.0) return e;
  e.e_x = std::isfinite(roi_mean_depth) ? roi_mean_depth : 0.0;
  e.e_y = std::clamp((escape_px.x - cx) / cx, -1.0, 1.0);
  e.e_z = std::clamp(-(escape_px.y - cy) / cy, -1.0, 1.0);
  return e;
}

Setpoints p_control(const ControlErrors& e, const ControlOptions& options) {
  return Setpoints{options.kp_surge * e.e_x, options.kp_yaw * e.e_y, options.kp_heave * e.e_z};
}

EscapeController::EscapeController(const ControlOptions& control, const ThrusterOptions& thrusters)
    : control_(control), mixer_(thrusters) {}

ControlOutput EscapeController::update_roi(const cv::Point2d& escape_px, double roi_mean_depth, cv::Size size) {
  ControlOutput out;
  out.source = EscapeSource::kRoi;
  out.raw_escape_px = escape_px;
  // Stable escape direction: the average of the current and the previous valid escape point.
  out.escape_px = (control_.stable_escape && previous_valid_) ? (escape_px + *previous_valid_) * 0.5 : escape_px;
  previous_valid_ = escape_px;
  out.errors = control_errors(out.escape_px, roi_mean_depth, size);
  out.setpoints = p_control(out.errors, control_);
  out.thrusters = mixer_.mix(out.setpoints);
  return out;
}

ControlOutput EscapeController::update_no_roi(cv::Size size) {
  ControlOutput out;
  out.source = EscapeSource::kUpwardFallback;
  // Escape upward: the top edge of the field of view, straight ahead; no forward motion.
  out.raw_escape_px = out.escape_px = cv::Point2d(size.width / 2.0, 0.0);
  out.errors = control_errors(out.escape_px, 0.0, size);
  out.setpoints = p_control(out.errors, control_);
  out.setpoints.surge = 0.0;
  if (control_.fallback == "turn") {
    // Option: turn in place towards the side of the last valid escape point (right if none), no heave.
    const bool left = previous_valid_ && previous_valid_->x < size.width / 2.0;
    out.escape_px = cv::Point2d(left ? 0.0 : size.width, size.height / 2.0);
    out.errors = control_errors(out.escape_px, 0.0, size);
    out.setpoints = Setpoints{control_.fallback_surge, left ? -control_.fallback_yaw : control_.fallback_yaw, 0.0};
  }
  out.thrusters = mixer_.mix(out.setpoints);
  return out;
}

ControlOutput EscapeController::neutral() const {
  ControlOutput out;
  out.source = EscapeSource::kNeutral;
  out.thrusters = mixer_.neutral();
  return out;
}

}  // namespace tidewatch::underwater
