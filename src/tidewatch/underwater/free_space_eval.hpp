#pragma once
// Judging one frame's escape against a ground-truth open-water mask (SUIM BW pixels, or the synthetic
// renderer's free-space truth): was the safety circle wholly in open water, on an obstacle, or was there
// no escape although open water was visible?
#include <opencv2/core.hpp>

#include <string>

namespace tidewatch::underwater {

/// The four outcomes `tidewatch eval-free-space` counts.
enum class FreeSpaceOutcome {
  kEscapeInOpenWater,  ///< an escape, and every pixel of its circle of radius r is open water
  kEscapeOnObstacle,   ///< an escape whose circle covers at least one pixel that is not open water
  kMissedOpenWater,    ///< no escape, although open water was visible (see FreeSpaceTruth)
  kRefusedNoWater,     ///< no escape, and no open water was visible
};
const char* to_string(FreeSpaceOutcome outcome);

/// What the truth mask offers, at the working resolution.
struct FreeSpaceTruth {
  cv::Mat open_water;              ///< CV_8UC1, 255 = open water, at the working resolution
  double largest_open_disk_px = 0;  ///< radius of the largest disk lying wholly in open water (px)
  double open_share = 0;           ///< share of the frame that is open water
  /// Open water is "visible" when it holds a disk of the safety radius r: the circle the method must
  /// place fits wholly in open water somewhere in the frame.
  bool visible = false;
};

/// `open_water` is CV_8U (>= 128 = open water) of any size with the frame's aspect ratio, resized
/// (nearest) to `working`; `radius_px` is r at the working resolution. Throws std::invalid_argument for
/// an empty or non-CV_8UC1 mask.
FreeSpaceTruth make_free_space_truth(const cv::Mat& open_water, cv::Size working, double radius_px);

struct FreeSpaceJudgement {
  FreeSpaceOutcome outcome = FreeSpaceOutcome::kRefusedNoWater;
  double circle_open_share = 0;  ///< share of the circle's pixels in open water (escapes only)
  cv::Mat circle;                ///< CV_8UC1 255 inside the circle (escapes only), for naming what it covers
};

/// The circle of radius `radius_px` at `escape_px` (when `escape_found`) against the truth. Pixels of the
/// circle outside the image count as not open water.
FreeSpaceJudgement judge_free_space(bool escape_found, const cv::Point2d& escape_px, double radius_px,
                                    const FreeSpaceTruth& truth);

}  // namespace tidewatch::underwater
