#pragma once
// Quality of one frame's result against a ground-truth free-space mask (SUIM BW pixels, or the synthetic
// free-space truth): is the escape circle in free space, and how well does the free mask match? Works on the
// method-independent AvoidanceFrame, so both methods are scored alike.
#include <opencv2/core.hpp>

#include "tidewatch/baseline/avoidance_frame.hpp"

namespace tidewatch::baseline {

struct FrameScore {
  bool escape_found = false;
  /// The escape was found and every pixel of its circle of radius r (inside the image) is free in the truth.
  bool safe_escape = false;
  double free_share_truth = 0.0;   ///< share of pixels free in the truth
  double free_share_said = 0.0;    ///< share of pixels the method calls free
  double free_recall = 0.0;        ///< truly free pixels called free (1 if the truth has none)
  double obstacle_recall = 0.0;    ///< obstacle pixels called obstacle (1 if the truth has none)
  double balanced_accuracy = 0.0;  ///< (free_recall + obstacle_recall) / 2
};

/// `truth_free` is CV_8U (>= 128 = free) of any size with the frame's aspect ratio; it is resized (nearest)
/// to frame.size. Throws std::invalid_argument for an empty or non-CV_8U truth or a frame without a free mask.
FrameScore score_frame(const AvoidanceFrame& frame, const cv::Mat& truth_free);

}  // namespace tidewatch::baseline
