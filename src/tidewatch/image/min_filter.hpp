#pragma once
// Square minimum filter (grey-scale erosion by a k x k square) whose cost does not depend on k:
// the van Herk / Gil-Werman algorithm, three comparisons per pixel and pass whatever the size.
// Both passes run down the columns with whole rows as vectors (the horizontal pass on the transpose).
#include <opencv2/core.hpp>

namespace tidewatch::image {

/// Scratch memory reused across calls (keeps a video loop free of allocations).
struct MinFilterBuffers {
  cv::Mat g, h;      ///< running minima of the vertical pass
  cv::Mat g_t, h_t;  ///< the same for the pass on the transpose (another shape: kept apart, not reallocated)
  cv::Mat transposed, vertical, horizontal_t;
};

/// dst(x, y) = min of src over the k x k window centred at (x, y); pixels outside the image are
/// ignored (as cv::erode with its default border). src: CV_8UC1; k: odd, >= 1. dst must not alias src.
void min_filter_square(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers = nullptr);

/// dst = the transpose of src (CV_8UC1), by 16 x 16 SSE2 blocks (cv::transpose is 3-5x slower on 8 bits).
void transpose_u8(const cv::Mat& src, cv::Mat& dst);

/// The same for 16-bit one-channel images (CV_16U / CV_16S), by 8 x 8 SSE2 blocks.
void transpose_16(const cv::Mat& src, cv::Mat& dst);

/// The vertical half: dst(x, y) = min of src(x, y - k/2 .. y + k/2).
void min_filter_vertical(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers = nullptr);

}  // namespace tidewatch::image
