#pragma once
// Escape direction to thruster commands (paper 000, section II-C): stable escape point,
// errors of Eq. 8, P controllers of Eq. 9, and mixing into thrusters with ESC pulse widths.
#include <opencv2/core.hpp>

#include <optional>
#include <vector>

#include "tidewatch/core/control_types.hpp"
#include "tidewatch/core/thruster_mixer.hpp"
#include "tidewatch/underwater/config.hpp"

namespace tidewatch::underwater {

/// Eq. 8 for an escape point in pixels of an image of `size`.
ControlErrors control_errors(const cv::Point2d& escape_px, double roi_mean_depth, cv::Size size);

/// Eq. 9.
Setpoints p_control(const ControlErrors& e, const ControlOptions& options);

/// Stateful per stream: keeps the previous valid escape point for the stable average.
class EscapeController {
 public:
  EscapeController(const ControlOptions& control, const ThrusterOptions& thrusters);

  /// A frame with a valid RoI: its escape point (centre of mass) and mean depth D.
  ControlOutput update_roi(const cv::Point2d& escape_px, double roi_mean_depth, cv::Size size);
  /// A frame without a valid RoI: escape upward, surge 0.
  ControlOutput update_no_roi(cv::Size size);
  /// A frame that could not be processed: neutral thrust.
  ControlOutput neutral() const;
  void reset() { previous_valid_.reset(); }

 private:
  ControlOptions control_;
  ThrusterMixer mixer_;
  std::optional<cv::Point2d> previous_valid_;
};

}  // namespace tidewatch::underwater
