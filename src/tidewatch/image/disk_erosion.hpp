#pragma once
// Binary erosion by an exact Euclidean disk, at a cost independent of the radius: a pixel survives
// when its squared Euclidean distance to the nearest background pixel exceeds r^2. The distance is
// the exact two-pass transform of Meijster, Roerdink and Hesselink (2000), in integers.
#include <opencv2/core.hpp>

namespace tidewatch::image {

struct DiskErosionOptions {
  /// Treat everything outside the image as background (obstacle): a surviving pixel's disk then
  /// lies inside the image. When false, outside counts as foreground (as cv::erode's default).
  bool outside_is_background = true;
};

/// Squared Euclidean distance of each pixel to the nearest zero pixel of `mask` (CV_8UC1; non-zero =
/// foreground), CV_32SC1. Foreground pixels without any background anywhere get a large value.
void squared_distance_to_background(const cv::Mat& mask, cv::Mat& dist2, const DiskErosionOptions& options = {});

/// dst = 255 where the disk {dx^2 + dy^2 <= radius^2} centred at the pixel lies in the foreground of
/// `mask`, else 0. The disk is exact (not OpenCV's MORPH_ELLIPSE element).
void erode_disk(const cv::Mat& mask, cv::Mat& dst, double radius_px, const DiskErosionOptions& options = {});

}  // namespace tidewatch::image
