#include "tidewatch/image/min_filter.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace tidewatch::image {
namespace {

// One van Herk / Gil-Werman pass along the rows of `src` (n x len), written transposed into `dst`
// (len x n), so that two passes filter both directions with contiguous reads. The signal is split
// into blocks of k; g is the running minimum from each block start, h from each block end; the
// window [i - k/2, i + k/2] spans at most two blocks: out = min(h[lo], g[hi]).
void van_herk_rows_transposed(const cv::Mat& src, cv::Mat& dst, int k) {
  const int rows = src.rows;
  const int len = src.cols;
  const int half = k / 2;
  const int padded = len + 2 * half;
  const int blocks = (padded + k - 1) / k;
  const int n = blocks * k;
  dst.create(len, rows, CV_8UC1);
  std::vector<uchar> line(n), g(n), h(n);
  for (int r = 0; r < rows; ++r) {
    const uchar* s = src.ptr<uchar>(r);
    std::fill(line.begin(), line.begin() + half, uchar{255});
    std::copy(s, s + len, line.begin() + half);
    std::fill(line.begin() + half + len, line.end(), uchar{255});
    for (int b = 0; b < n; b += k) {
      g[b] = line[b];
      for (int i = b + 1; i < b + k; ++i) g[i] = std::min(g[i - 1], line[i]);
      h[b + k - 1] = line[b + k - 1];
      for (int i = b + k - 2; i >= b; --i) h[i] = std::min(h[i + 1], line[i]);
    }
    // Output x covers padded indices [x, x + k - 1].
    uchar* d = dst.ptr<uchar>(0) + r;
    const std::size_t stride = dst.step[0];
    for (int x = 0; x < len; ++x) d[x * stride] = std::min(h[x], g[x + k - 1]);
  }
}

}  // namespace

void min_filter_square(const cv::Mat& src, cv::Mat& dst, int k) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("min_filter_square: expected CV_8UC1 input");
  if (k < 1 || k % 2 == 0) throw std::invalid_argument("min_filter_square: k must be odd and >= 1, got " + std::to_string(k));
  if (k == 1 || src.empty()) {
    src.copyTo(dst);
    return;
  }
  cv::Mat transposed;
  van_herk_rows_transposed(src, transposed, k);  // horizontal pass, result transposed
  cv::Mat out;
  van_herk_rows_transposed(transposed, out, k);  // vertical pass, transposed back
  dst = out;
}

}  // namespace tidewatch::image
