#pragma once
// Segmentation, RoIs and the escape test (paper 000, sections II-B and II-C).
#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace tidewatch::underwater {

/// A connected region of safe (eroded free) space.
struct Roi {
  int label = 0;             ///< value in the label image
  int area_px = 0;
  cv::Rect bbox;
  cv::Point2d centroid_px;   ///< centre of mass
  cv::Point2d escape_px;     ///< escape point of the selected RoI (roi.escape_point), set by the pipeline
  double mean_depth = 0.0;   ///< mean relative depth D over the region (e_x of Eq. 8)
};

/// Connected regions (8-connectivity) of `safe_mask` with area >= min_area_px, sorted by area
/// (largest first, ties by label). `depth` (CV_32FC1) gives each region's mean D.
std::vector<Roi> find_rois(const cv::Mat& safe_mask, const cv::Mat& depth, double min_area_px, cv::Mat& labels);

/// The pixel of `roi` (label image `labels`) nearest to `p`: `p` itself when it is one (rounded to the
/// pixel grid), else the nearest by Euclidean distance, ties by raster order.
cv::Point2d nearest_roi_pixel(const cv::Mat& labels, const Roi& roi, const cv::Point2d& p);

/// Outer boundary pixels of one RoI (from the label image).
std::vector<cv::Point> roi_boundary(const cv::Mat& labels, const Roi& roi);

/// Direct least-squares ellipse fit (Fitzgibbon et al.) to boundary points; empty when fewer than
/// five points or the fit is degenerate (non-finite or zero axes).
std::optional<cv::RotatedRect> fit_ellipse_direct(const std::vector<cv::Point>& points);

/// Euclidean distance from `p` to the boundary of `ellipse` (cv::RotatedRect: size = full axes).
/// Exact up to a bisection tolerance of 1e-9 of the axis length (Eberly's method).
double distance_to_ellipse_boundary(const cv::Point2d& p, const cv::RotatedRect& ellipse);

/// True when `p` lies inside (or on) the ellipse.
bool inside_ellipse(const cv::Point2d& p, const cv::RotatedRect& ellipse);

/// True when the closed disk of radius r centred at c lies inside the ellipse (exact geometric test).
bool circle_inside_ellipse(const cv::Point2d& c, double r, const cv::RotatedRect& ellipse);

}  // namespace tidewatch::underwater
