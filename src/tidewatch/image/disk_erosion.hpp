#pragma once
// Binary erosion by an exact Euclidean disk {dx^2 + dy^2 <= r^2}, at a cost independent of r.
//
// Pass 1 gives v(x', y), the vertical distance from (x', y) to the nearest background pixel of
// column x'. A background pixel of column x' then lies within r of p = (x, y) exactly when
// (x - x')^2 + v(x', y)^2 <= r^2, i.e. when |x - x'| <= floor(sqrt(r^2 - v^2)): each pixel blocks an
// interval of its row. Pass 2 sweeps each row left-to-right and right-to-left with a running
// "remaining reach" counter, so coverage is decided in O(1) per pixel whatever r. It is the separable
// structure of the exact Euclidean distance transforms (Meijster et al.; Felzenszwalb-Huttenlocher)
// thresholded at r, which needs no lower envelope. Both passes run with whole rows as vectors (pass 2
// on the transpose).
#include <opencv2/core.hpp>

namespace tidewatch::image {

struct DiskErosionOptions {
  /// Treat everything outside the image as background (obstacle): a surviving pixel's disk then
  /// lies inside the image. When false, outside counts as foreground (as cv::erode's default).
  bool outside_is_background = true;
};

struct DiskErosionBuffers {
  cv::Mat vertical, reach, reach_t, out_t;
};

/// dst = 255 where the disk of `radius_px` centred at the pixel lies in the foreground (non-zero) of
/// `mask` (CV_8UC1), else 0. The disk is exact (not OpenCV's MORPH_ELLIPSE element).
void erode_disk(const cv::Mat& mask, cv::Mat& dst, double radius_px, const DiskErosionOptions& options = {},
                DiskErosionBuffers* buffers = nullptr);

}  // namespace tidewatch::image
