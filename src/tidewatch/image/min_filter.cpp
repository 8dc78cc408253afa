#include "tidewatch/image/min_filter.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace tidewatch::image {
namespace {

inline void min_rows(const uchar* a, const uchar* b, uchar* out, int n) {
  for (int i = 0; i < n; ++i) out[i] = a[i] < b[i] ? a[i] : b[i];
}

}  // namespace

void min_filter_vertical(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("min_filter_vertical: expected CV_8UC1 input");
  if (k < 1 || k % 2 == 0) {
    throw std::invalid_argument("min_filter: k must be odd and >= 1, got " + std::to_string(k));
  }
  MinFilterBuffers local;
  MinFilterBuffers& b = buffers ? *buffers : local;
  const int rows = src.rows, cols = src.cols, half = k / 2;
  dst.create(rows, cols, CV_8UC1);
  if (k == 1 || src.empty()) {
    src.copyTo(dst);
    return;
  }
  // Padded signal of n rows: `half` rows of 255 above and below, rounded up to whole blocks of k.
  const int n = (rows + 2 * half + k - 1) / k * k;
  std::vector<uchar> pad(cols, 255);
  std::vector<const uchar*> line(n);
  for (int i = 0; i < n; ++i) {
    const int y = i - half;
    line[i] = (y >= 0 && y < rows) ? src.ptr<uchar>(y) : pad.data();
  }
  b.g.create(n, cols, CV_8UC1);
  b.h.create(n, cols, CV_8UC1);
  // g: running minimum from each block start; h: from each block end.
  for (int blk = 0; blk < n; blk += k) {
    std::copy(line[blk], line[blk] + cols, b.g.ptr<uchar>(blk));
    for (int i = blk + 1; i < blk + k; ++i) min_rows(b.g.ptr<uchar>(i - 1), line[i], b.g.ptr<uchar>(i), cols);
    std::copy(line[blk + k - 1], line[blk + k - 1] + cols, b.h.ptr<uchar>(blk + k - 1));
    for (int i = blk + k - 2; i >= blk; --i) min_rows(b.h.ptr<uchar>(i + 1), line[i], b.h.ptr<uchar>(i), cols);
  }
  // Output row y covers padded rows [y, y + k - 1]: at most two blocks.
  for (int y = 0; y < rows; ++y) min_rows(b.h.ptr<uchar>(y), b.g.ptr<uchar>(y + k - 1), dst.ptr<uchar>(y), cols);
}

void min_filter_square(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("min_filter_square: expected CV_8UC1 input");
  if (k < 1 || k % 2 == 0) {
    throw std::invalid_argument("min_filter_square: k must be odd and >= 1, got " + std::to_string(k));
  }
  if (k == 1 || src.empty()) {
    src.copyTo(dst);
    return;
  }
  MinFilterBuffers local;
  MinFilterBuffers& b = buffers ? *buffers : local;
  min_filter_vertical(src, b.vertical, k, &b);  // vertical pass
  cv::transpose(b.vertical, b.transposed);
  min_filter_vertical(b.transposed, b.horizontal_t, k, &b);  // horizontal pass, on the transpose
  cv::transpose(b.horizontal_t, dst);
}

}  // namespace tidewatch::image
