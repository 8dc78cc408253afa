#pragma once
// What the stereo matcher saw (not in the paper; stereo input only): the mask of matched pixels and the
// image window below an object, for the hidden-base rule (ObstacleOptions::min_hidden_below), the
// enclosure test and the gap bridge.
//
// Hidden base: an obstacle standing behind a nearer one (a buoy behind a boat) is seen only above the
// nearer one, so it floats above the water (the floating rule, max_base_height_m, would drop it as a false
// match), over a window that is matched -- but matched on the nearer body, at a smaller depth than the
// obstacle. Below a false match (a reflection or glint matched with k times the water's disparity) the
// window shows the water behind it, farther than the false match. The depth of the window's matched
// pixels tells the two apart. A LIDAR cloud has no such mask and keeps the plain floating rule.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <utility>
#include <vector>

#include "tidewatch/surface/plane_frame.hpp"

namespace tidewatch::surface {

/// Where the matcher returned a disparity, in the left rectified image.
struct MatchedMask {
  cv::Mat matched;  ///< CV_8U, non-zero where a disparity was found (before the range limits)
  Eigen::Matrix<double, 3, 4> p1 = Eigen::Matrix<double, 3, 4>::Zero();  ///< left rectified projection
  /// Columns left of this can never be matched (the disparity search range and half the block), px.
  int first_column = 0;
  /// The disparity image (CV_16S, 16 x px; shares the caller's data) and f b (px m), for the depths of
  /// the window's pixels (Z = f b / d); f b = 0: unknown, no hidden-base decision.
  cv::Mat disparity16;
  double focal_baseline_px_m = 0.0;
};

/// The matched mask of a CV_16S disparity image (16 x px, as OpenCV's matchers write it): a pixel is
/// matched when its disparity is at least min_disparity (invalid ones are min_disparity - 1 or less).
/// first_column = min_disparity + num_disparities - 1 + block_size / 2, clamped to [0, width].
/// focal_baseline_px_m: f b of the rectified pair (0: unknown).
MatchedMask matched_mask(const cv::Mat& disparity16, int min_disparity, int num_disparities, int block_size_px,
                         const Eigen::Matrix<double, 3, 4>& p1, double focal_baseline_px_m = 0.0);

/// The window below an object and how much of it was matched.
struct BaseWindow {
  cv::Rect rect;       ///< image window (clipped to the image and to first_column); empty when off-image
  long pixels = 0;     ///< rect.area()
  long matched = 0;    ///< of which matched
  long nearer = 0;     ///< of which matched nearer than a given depth (nearer_pixels)
  double seen_fraction() const { return pixels > 0 ? static_cast<double>(matched) / static_cast<double>(pixels) : 1.0; }
  double nearer_fraction() const { return pixels > 0 ? static_cast<double>(nearer) / static_cast<double>(pixels) : 0.0; }
};

/// The window below an object whose lowest point is base_m above the water: the plane-frame rectangle
/// lateral [lateral_lo_m, lateral_hi_m], height [0, base_m], at the object's near side (forward
/// near_m), projected into the left image (bounding box of its four corners), clipped. Corners behind
/// the camera give an empty window.
BaseWindow base_window(double lateral_lo_m, double lateral_hi_m, double near_m, double base_m, const PlaneFrame& frame,
                       const MatchedMask& mask);

/// The pixels of the window matched at a depth (camera z) less than depth_m: disparity above
/// f b / depth_m. 0 when f b is unknown, the window empty or depth_m not positive.
long nearer_pixels(const BaseWindow& window, const MatchedMask& mask, double depth_m);

}  // namespace tidewatch::surface
