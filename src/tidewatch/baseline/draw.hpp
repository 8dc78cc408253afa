#pragma once
// Picture of one baseline frame in the style of paper 000, Fig. 3 i-l: superpixel boundaries, a blue dot per
// free superpixel, a red dot per obstacle, the escape circle (yellow when valid, red at the upward escape).
#include <opencv2/core.hpp>

#include "tidewatch/baseline/detector.hpp"

namespace tidewatch::baseline {

struct DrawStyle {
  cv::Scalar boundary{200, 200, 200};  ///< BGR of superpixel boundaries
  cv::Scalar free{255, 0, 0};          ///< BGR dot of a free superpixel (blue)
  cv::Scalar obstacle{0, 0, 255};      ///< BGR dot of an obstacle superpixel (red)
  cv::Scalar escape{0, 255, 255};      ///< BGR circle of a valid escape (yellow)
  cv::Scalar no_escape{0, 0, 255};     ///< BGR circle at the upward escape point (red)
  int dot_radius_px = 2;
  int line_px = 2;
};

/// Superpixel centres of mass at the working size (from labels_px), one per superpixel.
std::vector<cv::Point2d> superpixel_centroids(const SuperpixelFrameResult& result);

/// Draws on a copy of `bgr` resized to the result's working size.
cv::Mat draw_superpixel_result(const cv::Mat& bgr, const SuperpixelFrameResult& result, const DrawStyle& style = {});

}  // namespace tidewatch::baseline
