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

/// Thruster bars and the escape circle drawn onto `canvas` (shared with other methods' views).
void draw_control_overlay(cv::Mat& canvas, const underwater::ControlOutput& control, double radius_px, cv::Point offset);

}  // namespace tidewatch::viz
