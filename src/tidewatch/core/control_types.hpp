#pragma once
// Value types of the control step (paper 000, section II-C), shared by the pipelines that steer
// (underwater, baseline), the vehicle link and the simulated vehicle.
#include <opencv2/core.hpp>

#include <vector>

namespace tidewatch {

/// Where the escape point of a frame came from.
enum class EscapeSource {
  kRoi,             ///< a valid RoI: its centre of mass, circle of radius r inside its ellipse
  kUpwardFallback,  ///< no valid RoI: escape upward (top centre of the field of view), no surge
  kNeutral,         ///< the frame could not be processed or trusted: every thruster at neutral (stop)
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

/// Normalised thrust per thruster and the ESC pulse widths it maps to.
struct ThrusterCommand {
  std::vector<double> thrust;  ///< in [-1, 1]
  std::vector<int> pwm_us;     ///< in [pwm_min_us, pwm_max_us]
  bool saturated = false;      ///< the mix exceeded +-1 and was scaled down uniformly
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

}  // namespace tidewatch
