#pragma once
// A method-independent result of one frame of monocular obstacle avoidance: what the escape -> control ->
// thrusters part needs and what a comparison of methods measures. The superpixel baseline fills it; the UDCP
// pipeline can fill the same type, so both drive underwater::EscapeController through steer() alike.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "tidewatch/underwater/control.hpp"

namespace tidewatch::baseline {

/// Wall time of one named stage of a frame.
struct StageTime {
  std::string stage;  ///< e.g. "resize", "slic", "classify"
  double ms = 0.0;
};

struct AvoidanceFrame {
  cv::Size size;                ///< working size the pixel coordinates refer to
  cv::Mat free_mask;            ///< CV_8U, size `size`, 255 = free space as the method sees it
  bool escape_found = false;    ///< a valid escape point exists (else: upward escape)
  cv::Point2d escape_px{0, 0};  ///< this frame's escape point (centre of mass), valid if escape_found
  double radius_px = 0.0;       ///< safety circle radius r at the working size
  double surge_error = 0.0;     ///< e_x of Eq. 8 for a valid escape (UDCP: mean relative depth of the RoI)
  int candidates_tried = 0;     ///< free regions examined before accepting one or giving up
  std::vector<StageTime> times; ///< per-stage wall times, in processing order
  double total_ms() const;
};

/// Feeds one frame into the controller: a valid escape -> update_roi(escape_px, surge_error, size),
/// none -> update_no_roi(size) (upward escape). An empty size means the frame failed -> neutral().
ControlOutput steer(underwater::EscapeController& controller, const AvoidanceFrame& frame);

}  // namespace tidewatch::baseline
