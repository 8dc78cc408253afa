#pragma once
// Square minimum filter (grey-scale erosion by a k x k square) whose cost is bounded whatever k:
// the vertical pass is van Herk / Gil-Werman (three comparisons per pixel whatever the size), down the
// columns with whole rows as vectors. The horizontal pass is, for k <= kMaxDoublingK, ceil(log2 k)
// shifted minima along each row (at most 5 passes over a row in L1); for larger k, van Herk again on
// the transpose (two transposes of the image, then constant in k). Either way the result is exact.
#include <opencv2/core.hpp>

#include <vector>

namespace tidewatch::image {

/// Scratch memory reused across calls (keeps a video loop free of allocations).
struct MinFilterBuffers {
  cv::Mat g, h;      ///< running minima of the vertical pass
  cv::Mat g_t, h_t;  ///< the same for the pass on the transpose (another shape: kept apart, not reallocated)
  cv::Mat transposed, vertical, horizontal_t;
  std::vector<uchar> row_a, row_b;  ///< one padded row of the horizontal doubling pass
};

/// Largest k whose horizontal pass is done by doubling (5 passes); above it, van Herk on the transpose.
inline constexpr int kMaxDoublingK = 31;

/// dst(x, y) = min of src over the k x k window centred at (x, y); pixels outside the image are
/// ignored (as cv::erode with its default border). src: CV_8UC1; k: odd, >= 1. dst must not alias src.
void min_filter_square(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers = nullptr);

/// The same result with van Herk on both axes whatever k (the horizontal pass on the transpose): the
/// path min_filter_square takes above kMaxDoublingK, kept callable for tests and benchmarks.
void min_filter_square_transposed(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers = nullptr);

/// dst = the transpose of src (CV_8UC1), by 16 x 16 SSE2 blocks (cv::transpose is 3-5x slower on 8 bits).
void transpose_u8(const cv::Mat& src, cv::Mat& dst);

/// The same for 16-bit one-channel images (CV_16U / CV_16S), by 8 x 8 SSE2 blocks.
void transpose_16(const cv::Mat& src, cv::Mat& dst);

/// The vertical half: dst(x, y) = min of src(x, y - k/2 .. y + k/2).
void min_filter_vertical(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers = nullptr);

}  // namespace tidewatch::image
