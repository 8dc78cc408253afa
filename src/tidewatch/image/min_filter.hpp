#pragma once
// Square minimum filter (grey-scale erosion by a k x k square) whose cost does not depend on k:
// the van Herk / Gil-Werman algorithm, three comparisons per pixel and pass whatever the size.
#include <opencv2/core.hpp>

namespace tidewatch::image {

/// dst(x, y) = min of src over the k x k window centred at (x, y); pixels outside the image are
/// ignored (as cv::erode with its default border). src: CV_8UC1; k: odd, >= 1. dst may alias src.
void min_filter_square(const cv::Mat& src, cv::Mat& dst, int k);

}  // namespace tidewatch::image
