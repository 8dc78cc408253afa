#pragma once
// Escape point of the superpixel baseline: the centre of mass of the free region ([12], as paper 000
// describes it), accepted when the safety circle of radius r around it lies in free space.
#include <opencv2/core.hpp>

#include "tidewatch/baseline/config.hpp"

namespace tidewatch::baseline {

struct EscapeSearch {
  bool found = false;
  cv::Point2d escape_px{0, 0};  ///< centre of mass of the accepted region (pixel centres at integer coordinates)
  double region_area_px = 0.0;  ///< pixels of the accepted region
  int regions = 0;              ///< candidate regions (area >= pi r^2)
  int candidates_tried = 0;     ///< candidates examined, <= max_candidates
};

/// True if every image pixel within distance r of `centre` ((x - cx)^2 + (y - cy)^2 <= r^2) is free (>= 128).
/// Pixels of the circle outside the image are not looked at.
bool circle_in_free(const cv::Mat& free_mask, const cv::Point2d& centre, double radius_px);

/// Candidates: region "largest" = the 8-connected components of the free mask with area >= pi r^2, in
/// decreasing area (ties: lower component label, i.e. the one met first in raster order); "all" = the whole
/// free mask as one region (if its area is >= pi r^2). The first of at most `max_candidates` whose centre of
/// mass passes the circle test (when require_circle_free) is the escape point. `free_mask` is CV_8U.
EscapeSearch find_escape(const cv::Mat& free_mask, const EscapeOptions& options, double radius_px);

}  // namespace tidewatch::baseline
