#pragma once
// 5x5 median of an 8-bit image: per pixel, a comparator network that places the 13th smallest of the 25
// window values (Batcher's odd-even merge sort on 32 inputs, restricted to 25 and pruned to the
// comparators the median depends on: 113), written out as straight-line code that the compiler
// vectorises over the row: 64 pixels per instruction with AVX-512BW, 32 with AVX2, 16 with SSE2, the
// widest the CPU has chosen at run time. Border: replicate, as cv::medianBlur; the output equals
// cv::medianBlur(src, dst, 5) exactly.
#include <opencv2/core.hpp>

#include <array>
#include <utility>
#include <vector>

namespace tidewatch::image {

struct Median5Buffers {
  cv::Mat padded;
};

/// dst = 5x5 median of src (CV_8UC1, any size); dst must not alias src.
void median_5x5_u8(const cv::Mat& src, cv::Mat& dst, Median5Buffers* buffers = nullptr);

/// The network: comparator k orders (first, second) so that first holds the smaller value; applied in
/// order to 25 values (row-major window), position 12 ends as their median. For tests and docs.
std::vector<std::pair<int, int>> median25_network();

/// Which code path median_5x5_u8 runs on this CPU: "avx512bw", "avx2" or "sse2".
const char* median_5x5_isa();

}  // namespace tidewatch::image
