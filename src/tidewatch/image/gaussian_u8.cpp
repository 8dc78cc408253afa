#include "tidewatch/image/gaussian_u8.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace tidewatch::image {
namespace {

// acc[x] = sum_i w[i] * rows[i][x] over symmetric pairs (rows i and k-1-i share a weight), then
// out[x] = (acc[x] + 128) >> 8. The largest sum is 255 * 256, so 16 bits hold it.
__attribute__((always_inline)) inline void weighted_rows_body(const std::uint8_t* const* rows, const std::uint16_t* w, int k,
                                                            int n, std::uint16_t* acc,
                                                            std::uint8_t* out) {
  const int h = k / 2;
  const std::uint8_t* mid = rows[h];
  const std::uint16_t wm = w[h];
  for (int x = 0; x < n; ++x) acc[x] = static_cast<std::uint16_t>(wm * mid[x]);
  for (int i = 0; i < h; ++i) {
    const std::uint8_t* a = rows[i];
    const std::uint8_t* b = rows[k - 1 - i];
    const std::uint16_t wi = w[i];
    for (int x = 0; x < n; ++x) acc[x] = static_cast<std::uint16_t>(acc[x] + wi * (a[x] + b[x]));
  }
  for (int x = 0; x < n; ++x) out[x] = static_cast<std::uint8_t>((acc[x] + 128) >> 8);
}

using RowsFn = void (*)(const std::uint8_t* const*, const std::uint16_t*, int, int, std::uint16_t*, std::uint8_t*);
void weighted_rows_sse2(const std::uint8_t* const* rows, const std::uint16_t* w, int k, int n, std::uint16_t* acc,
                        std::uint8_t* out) {
  weighted_rows_body(rows, w, k, n, acc, out);
}
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target("avx2"))) void weighted_rows_avx2(const std::uint8_t* const* rows, const std::uint16_t* w, int k,
                                                        int n, std::uint16_t* acc, std::uint8_t* out) {
  weighted_rows_body(rows, w, k, n, acc, out);
}
__attribute__((target("avx512bw,avx512vl"))) void weighted_rows_avx512(const std::uint8_t* const* rows,
                                                                      const std::uint16_t* w, int k, int n,
                                                                      std::uint16_t* acc, std::uint8_t* out) {
  weighted_rows_body(rows, w, k, n, acc, out);
}
#endif
// The widest vector unit of this CPU, chosen once (as median5_u8.cpp).
RowsFn weighted_rows_for_cpu() {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl")) return weighted_rows_avx512;
  if (__builtin_cpu_supports("avx2")) return weighted_rows_avx2;
#endif
  return weighted_rows_sse2;
}
void weighted_rows(const std::uint8_t* const* rows, const std::uint16_t* w, int k, int n, std::uint16_t* acc,
                   std::uint8_t* out) {
  static const RowsFn fn = weighted_rows_for_cpu();
  fn(rows, w, k, n, acc, out);
}

int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * (n - 1) - i;
  return i;
}

}  // namespace

std::vector<std::uint16_t> gaussian_weights_q8(int k, double sigma) {
  if (k < 1 || k % 2 == 0 || k > 255) throw std::invalid_argument("gaussian_weights_q8: k must be odd in [1, 255], got " + std::to_string(k));
  const cv::Mat kernel = cv::getGaussianKernel(k, sigma, CV_64F);
  // Round to 1/256 keeping the sum at exactly 256: floor, then hand the remainder to the largest
  // fractional parts, in symmetric pairs (the centre takes an odd remainder).
  std::vector<double> exact(static_cast<std::size_t>(k));
  std::vector<std::uint16_t> w(static_cast<std::size_t>(k));
  int total = 0;
  for (int i = 0; i < k; ++i) {
    exact[static_cast<std::size_t>(i)] = kernel.at<double>(i) * 256.0;
    w[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(std::floor(exact[static_cast<std::size_t>(i)]));
    total += w[static_cast<std::size_t>(i)];
  }
  const int h = k / 2;
  int remainder = 256 - total;
  if (remainder % 2 == 1) {
    ++w[static_cast<std::size_t>(h)];
    --remainder;
  }
  std::vector<int> order(static_cast<std::size_t>(h));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double fa = exact[static_cast<std::size_t>(a)] - std::floor(exact[static_cast<std::size_t>(a)]);
    const double fb = exact[static_cast<std::size_t>(b)] - std::floor(exact[static_cast<std::size_t>(b)]);
    return fa != fb ? fa > fb : a > b;
  });
  for (std::size_t j = 0; remainder >= 2; j = (j + 1) % std::max<std::size_t>(1, order.size())) {
    if (order.empty()) {
      w[static_cast<std::size_t>(h)] = static_cast<std::uint16_t>(w[static_cast<std::size_t>(h)] + remainder);
      break;
    }
    ++w[static_cast<std::size_t>(order[j])];
    ++w[static_cast<std::size_t>(k - 1 - order[j])];
    remainder -= 2;
  }
  return w;
}

void gaussian_blur_u8(const cv::Mat& src, cv::Mat& dst, int k, GaussianBuffers* buffers) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("gaussian_blur_u8: expected CV_8UC1 input");
  const std::vector<std::uint16_t> w = gaussian_weights_q8(k);
  if (src.empty() || k == 1) {
    src.copyTo(dst);
    return;
  }
  GaussianBuffers local;
  GaussianBuffers& b = buffers ? *buffers : local;
  const int rows = src.rows, cols = src.cols, h = k / 2;
  b.acc.resize(static_cast<std::size_t>(cols + 2 * h));
  b.row.resize(static_cast<std::size_t>(cols + 2 * h));
  b.vertical.create(rows, cols, CV_8UC1);
  dst.create(rows, cols, CV_8UC1);
  // Vertical pass: each output row from the k source rows around it (reflect-101 at the top and bottom).
  std::vector<const std::uint8_t*> line(static_cast<std::size_t>(k));
  for (int y = 0; y < rows; ++y) {
    for (int i = 0; i < k; ++i) line[static_cast<std::size_t>(i)] = src.ptr<std::uint8_t>(reflect101(y + i - h, rows));
    weighted_rows(line.data(), w.data(), k, cols, b.acc.data(), b.vertical.ptr<std::uint8_t>(y));
  }
  // Horizontal pass: a reflect-101 padded copy of the row, whose k shifted views are the "rows".
  std::vector<const std::uint8_t*> shifted(static_cast<std::size_t>(k));
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* v = b.vertical.ptr<std::uint8_t>(y);
    std::uint8_t* padded = b.row.data();
    std::copy(v, v + cols, padded + h);
    for (int x = 1; x <= h; ++x) {
      padded[h - x] = v[reflect101(-x, cols)];
      padded[h + cols - 1 + x] = v[reflect101(cols - 1 + x, cols)];
    }
    for (int i = 0; i < k; ++i) shifted[static_cast<std::size_t>(i)] = padded + i;
    weighted_rows(shifted.data(), w.data(), k, cols, b.acc.data(), dst.ptr<std::uint8_t>(y));
  }
}

}  // namespace tidewatch::image
