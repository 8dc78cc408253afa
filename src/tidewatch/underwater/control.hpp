#pragma once
// Escape direction to thruster commands (paper 000, section II-C): stable escape point,
// errors of Eq. 8, P controllers of Eq. 9, and mixing into thrusters with ESC pulse widths.
#include <opencv2/core.hpp>

#include <optional>
#include <vector>

#include "tidewatch/underwater/config.hpp"

namespace tidewatch::underwater {

/// Where the escape point of a frame came from.
enum class EscapeSource {
  kRoi,             ///< a valid RoI: its centre of mass, circle of radius r inside its ellipse
  kUpwardFallback,  ///< no valid RoI: escape upward (top centre of the field of view), no surge
  kNeutral,         ///< the frame could not be processed: every thruster at neutral (stop)
};
const char* to_string(EscapeSource source);

/// e = (e_x, e_y, e_z) of Eq. 8.
struct ControlErrors {
  double e_x = 0.0;  ///< mean relative depth D of the selected RoI (0 when no RoI)
  double e_y = 0.0;  ///< (x - c_x) / c_x, in [-1, 1], positive = escape point right of centre
  double e_z = 0.0;  ///< -(y - c_y) / c_y, in [-1, 1], positive = escape point above centre
};

/// u = (u_s, u_y, u_h) of Eq. 9.
struct Setpoints {
  double surge = 0.0;  ///< u_s
  double yaw = 0.0;    ///< u_y, positive = turn right (towards +e_y)
  double heave = 0.0;  ///< u_h, positive = up
};

/// Eq. 8 for an escape point in pixels of an image of `size`.
ControlErrors control_errors(const cv::Point2d& escape_px, double roi_mean_depth, cv::Size size);

/// Eq. 9.
Setpoints p_control(const ControlErrors& e, const ControlOptions& options);

/// Normalised thrust per thruster and the ESC pulse widths it maps to.
struct ThrusterCommand {
  std::vector<double> thrust;  ///< in [-1, 1]
  std::vector<int> pwm_us;     ///< in [pwm_min_us, pwm_max_us]
  bool saturated = false;      ///< the mix exceeded +-1 and was scaled down uniformly
};

/// Mixes setpoints into thrusters with the allocation matrix of the config.
/// Saturation scales all thrusters by the same factor, so the ratio of surge to yaw (the direction
/// of travel) is kept; each thrust then maps linearly to [min, neutral] or [neutral, max] microseconds.
class ThrusterMixer {
 public:
  explicit ThrusterMixer(const ThrusterOptions& options);
  ThrusterCommand mix(const Setpoints& u) const;
  ThrusterCommand neutral() const;
  std::size_t thruster_count() const { return rows_; }
  int pulse_width_us(double thrust) const;

 private:
  ThrusterOptions options_;
  std::size_t rows_;
};

/// Everything the control step produces for one frame.
struct ControlOutput {
  EscapeSource source = EscapeSource::kNeutral;
  cv::Point2d raw_escape_px{0, 0};  ///< this frame's escape point before averaging
  cv::Point2d escape_px{0, 0};      ///< the stable escape point actually steered to
  ControlErrors errors;
  Setpoints setpoints;
  ThrusterCommand thrusters;
};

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
