#pragma once
// Unseen base (not in the paper): what the stereo matcher saw of the image window below an object.
//
// A block matcher returns nothing over a plain painted hull: its texture is too weak (measured on a
// synthetic dark hull: grey level s.d. 5 against 20 on the water). The boat's cabin or superstructure is
// matched and pops out of the water, but its lowest point is then half a metre or more above the water,
// and the floating-object rule (ObstacleOptions::max_base_height_m) would drop it as a false match. A
// false match -- a reflection or glint matched with k times the water's disparity -- floats in front of
// water that the matcher does see: the real water behind it, textured and matched. So the two differ in
// the window of the left image between the object's lowest point and the water at its near side: mostly
// matched below a false match, mostly unmatched below a body the matcher cannot see.
//
// This works on the matcher's validity mask, so it applies to stereo input only (a LIDAR cloud has no
// such mask and keeps the plain floating rule).
//
// Hidden base: an obstacle standing behind a nearer one (a buoy behind a boat) is seen only above the
// nearer one, so it also floats, over a window that is matched -- but matched on the nearer body, at a
// smaller depth than the obstacle. Below a false match the window shows the water behind it, farther
// than the false match. So the depth of the window's matched pixels tells the two apart as well.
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

/// The ray of pixel (u, v) of the left rectified image in the plane frame: the camera centre and a
/// direction (not normalised).
struct PixelRay {
  Eigen::Vector3d origin, direction;
};
PixelRay pixel_ray(double u, double v, const PlaneFrame& frame, const Eigen::Matrix<double, 3, 4>& p1);

/// How far the unmatched part of the window's rows reaches beyond the window, left and right. Per row a
/// walk outwards from the window's edge stops at the first pixel where at least half of the last run_px
/// walked pixels are matched (the water beside the body) or at the image edge; it gives up after
/// max_walk_px pixels or at first_column (beyond which nothing is ever matched, so the body's end is
/// unknown). A pixel inside one of the `blocked` rectangles (nearer objects, which hide what lies behind
/// them) also stops the walk, just before it. A side grows to the median of the rows' stopping columns
/// when at least half of the rows stopped, else not at all. Returns a column interval [left, right)
/// that contains the window.
std::pair<int, int> unmatched_span(const BaseWindow& window, const MatchedMask& mask, int max_walk_px,
                                   const std::vector<cv::Rect>& blocked = {}, int run_px = 8);

}  // namespace tidewatch::surface
