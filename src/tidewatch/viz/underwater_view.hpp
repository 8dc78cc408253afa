#pragma once
// The paper's Fig. 2 in one picture per frame: the input beside the depth map with the RoIs
// (selected in blue, others green), the fitted ellipse (cyan), the escape circle (yellow) and
// thruster bars.
#include <opencv2/core.hpp>

#include <string>

#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::viz {

struct UnderwaterViewOptions {
  std::string title;        ///< drawn top-left of the input panel (e.g. method name)
  bool show_times = true;   ///< per-frame time in the corner
};

/// 2W x H BGR image (W x H = working resolution).
cv::Mat render_underwater_view(const underwater::UnderwaterFrameResult& r, const UnderwaterViewOptions& options = {});

/// The escape circle (or the upward-escape arrow) and thruster bars drawn into the `panel` of `canvas`
/// whose top-left is the image's (0, 0) (shared with other methods' views).
void draw_control_overlay(cv::Mat& canvas, const ControlOutput& control, double radius_px, cv::Rect panel);

}  // namespace tidewatch::viz
