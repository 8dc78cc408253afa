#include "tidewatch/image/min_filter.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "tidewatch/core/cpu_dispatch.hpp"

namespace tidewatch::image {
namespace {

TIDEWATCH_CLONE_AVX2
void min_rows(const uchar* a, const uchar* b, uchar* out, int n) {
  for (int i = 0; i < n; ++i) out[i] = a[i] < b[i] ? a[i] : b[i];
}

#if defined(__SSE2__)
// 16 x 16 bytes: rows of src (stride ss) become columns of dst (stride ds), by four rounds of unpacks.
inline void transpose16x16(const uchar* src, std::size_t ss, uchar* dst, std::size_t ds) {
  __m128i r[16];
  for (int i = 0; i < 16; ++i) r[i] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i * ss));
  __m128i t[16];
  for (int i = 0; i < 8; ++i) {  // bytes of row pairs
    t[i] = _mm_unpacklo_epi8(r[2 * i], r[2 * i + 1]);
    t[i + 8] = _mm_unpackhi_epi8(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 4; ++i) {  // 16-bit pairs
    r[i] = _mm_unpacklo_epi16(t[2 * i], t[2 * i + 1]);
    r[i + 4] = _mm_unpackhi_epi16(t[2 * i], t[2 * i + 1]);
    r[i + 8] = _mm_unpacklo_epi16(t[8 + 2 * i], t[8 + 2 * i + 1]);
    r[i + 12] = _mm_unpackhi_epi16(t[8 + 2 * i], t[8 + 2 * i + 1]);
  }
  for (int g = 0; g < 4; ++g) {  // 32-bit pairs
    for (int i = 0; i < 2; ++i) {
      t[4 * g + i] = _mm_unpacklo_epi32(r[4 * g + 2 * i], r[4 * g + 2 * i + 1]);
      t[4 * g + i + 2] = _mm_unpackhi_epi32(r[4 * g + 2 * i], r[4 * g + 2 * i + 1]);
    }
  }
  for (int g = 0; g < 4; ++g) {  // 64-bit halves
    r[4 * g + 0] = _mm_unpacklo_epi64(t[4 * g + 0], t[4 * g + 1]);
    r[4 * g + 1] = _mm_unpackhi_epi64(t[4 * g + 0], t[4 * g + 1]);
    r[4 * g + 2] = _mm_unpacklo_epi64(t[4 * g + 2], t[4 * g + 3]);
    r[4 * g + 3] = _mm_unpackhi_epi64(t[4 * g + 2], t[4 * g + 3]);
  }
  for (int i = 0; i < 16; ++i) _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i * ds), r[i]);
}

// 8 x 8 16-bit values, strides in bytes: three rounds of unpacks.
inline void transpose8x8_16(const uchar* src, std::size_t ss, uchar* dst, std::size_t ds) {
  __m128i r[8], t[8];
  for (int i = 0; i < 8; ++i) r[i] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i * ss));
  for (int i = 0; i < 4; ++i) {
    t[i] = _mm_unpacklo_epi16(r[2 * i], r[2 * i + 1]);
    t[i + 4] = _mm_unpackhi_epi16(r[2 * i], r[2 * i + 1]);
  }
  for (int g = 0; g < 2; ++g) {
    for (int i = 0; i < 2; ++i) {
      r[4 * g + i] = _mm_unpacklo_epi32(t[4 * g + 2 * i], t[4 * g + 2 * i + 1]);
      r[4 * g + i + 2] = _mm_unpackhi_epi32(t[4 * g + 2 * i], t[4 * g + 2 * i + 1]);
    }
  }
  for (int g = 0; g < 2; ++g) {
    t[4 * g + 0] = _mm_unpacklo_epi64(r[4 * g + 0], r[4 * g + 1]);
    t[4 * g + 1] = _mm_unpackhi_epi64(r[4 * g + 0], r[4 * g + 1]);
    t[4 * g + 2] = _mm_unpacklo_epi64(r[4 * g + 2], r[4 * g + 3]);
    t[4 * g + 3] = _mm_unpackhi_epi64(r[4 * g + 2], r[4 * g + 3]);
  }
  for (int i = 0; i < 8; ++i) _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i * ds), t[i]);
}
#endif

}  // namespace

namespace {

// The vertical pass with its running-minimum buffers g and h (kept per image shape by the callers, so
// that a video loop reallocates nothing).
void vertical_pass(const cv::Mat& src, cv::Mat& dst, int k, cv::Mat& g, cv::Mat& h) {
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
  g.create(n, cols, CV_8UC1);
  h.create(n, cols, CV_8UC1);
  // g: running minimum from each block start; h: from each block end.
  for (int blk = 0; blk < n; blk += k) {
    std::copy(line[blk], line[blk] + cols, g.ptr<uchar>(blk));
    for (int i = blk + 1; i < blk + k; ++i) min_rows(g.ptr<uchar>(i - 1), line[i], g.ptr<uchar>(i), cols);
    std::copy(line[blk + k - 1], line[blk + k - 1] + cols, h.ptr<uchar>(blk + k - 1));
    for (int i = blk + k - 2; i >= blk; --i) min_rows(h.ptr<uchar>(i + 1), line[i], h.ptr<uchar>(i), cols);
  }
  // Output row y covers padded rows [y, y + k - 1]: at most two blocks.
  for (int y = 0; y < rows; ++y) min_rows(h.ptr<uchar>(y), g.ptr<uchar>(y + k - 1), dst.ptr<uchar>(y), cols);
}

// One row of the horizontal pass by doubling: over the row padded with k/2 values of 255 on each side,
// a[i] = min of p consecutive values becomes min of 2p by one shifted minimum, until 2p > k; the window
// of k is then the union of two windows of p (overlapping). ceil(log2 k) passes over one row in L1,
// vectorised along the row, instead of two transposes of the whole image.
TIDEWATCH_CLONE_AVX2
void horizontal_min_row(const uchar* src, int cols, int k, uchar* a, uchar* b, uchar* dst) {
  const int half = k / 2;
  const int len = cols + 2 * half;
  std::fill(a, a + half, static_cast<uchar>(255));
  std::copy(src, src + cols, a + half);
  std::fill(a + half + cols, a + len, static_cast<uchar>(255));
  int p = 1;  // a[i] = min of padded[i .. i + p - 1], for i <= len - p
  while (2 * p <= k) {
    const int n = len - 2 * p + 1;
    for (int i = 0; i < n; ++i) b[i] = a[i] < a[i + p] ? a[i] : a[i + p];
    std::swap(a, b);
    p *= 2;
  }
  const int far = k - p;  // [x, x + k - 1] = [x, x + p - 1] U [x + k - p, x + k - 1]
  for (int x = 0; x < cols; ++x) dst[x] = a[x] < a[x + far] ? a[x] : a[x + far];
}

// The horizontal pass as van Herk on the transpose: vertical (the vertical pass's output) -> dst.
void horizontal_pass_transposed(const cv::Mat& vertical, cv::Mat& dst, int k, MinFilterBuffers& b) {
  transpose_u8(vertical, b.transposed);
  vertical_pass(b.transposed, b.horizontal_t, k, b.g_t, b.h_t);
  transpose_u8(b.horizontal_t, dst);
}

void check_k(int k) {
  if (k < 1 || k % 2 == 0) throw std::invalid_argument("min_filter: k must be odd and >= 1, got " + std::to_string(k));
}

}  // namespace

void min_filter_vertical(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("min_filter_vertical: expected CV_8UC1 input");
  check_k(k);
  MinFilterBuffers local;
  MinFilterBuffers& b = buffers ? *buffers : local;
  dst.create(src.rows, src.cols, CV_8UC1);
  if (k == 1 || src.empty()) {
    src.copyTo(dst);
    return;
  }
  vertical_pass(src, dst, k, b.g, b.h);
}

void transpose_u8(const cv::Mat& src, cv::Mat& dst) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("transpose_u8: expected CV_8UC1 input");
#if !defined(__SSE2__)
  cv::transpose(src, dst);
#else
  dst.create(src.cols, src.rows, CV_8UC1);
  const int rows = src.rows, cols = src.cols;
  const int rows16 = rows / 16 * 16, cols16 = cols / 16 * 16;
  for (int y = 0; y < rows16; y += 16)
    for (int x = 0; x < cols16; x += 16) transpose16x16(src.ptr<uchar>(y) + x, src.step, dst.ptr<uchar>(x) + y, dst.step);
  // The ragged right and bottom strips, one byte at a time.
  for (int y = 0; y < rows; ++y) {
    const uchar* s = src.ptr<uchar>(y);
    for (int x = y < rows16 ? cols16 : 0; x < cols; ++x) dst.at<uchar>(x, y) = s[x];
  }
#endif
}

void transpose_16(const cv::Mat& src, cv::Mat& dst) {
  if (src.elemSize() != 2 || src.channels() != 1) throw std::invalid_argument("transpose_16: expected a 16-bit one-channel image");
#if !defined(__SSE2__)
  cv::transpose(src, dst);
#else
  dst.create(src.cols, src.rows, src.type());
  const int rows = src.rows, cols = src.cols;
  const int rows8 = rows / 8 * 8, cols8 = cols / 8 * 8;
  for (int y = 0; y < rows8; y += 8)
    for (int x = 0; x < cols8; x += 8) transpose8x8_16(src.ptr<uchar>(y) + 2 * x, src.step, dst.ptr<uchar>(x) + 2 * y, dst.step);
  for (int y = 0; y < rows; ++y) {
    const std::uint16_t* s = src.ptr<std::uint16_t>(y);
    for (int x = y < rows8 ? cols8 : 0; x < cols; ++x) dst.ptr<std::uint16_t>(x)[y] = s[x];
  }
#endif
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
  vertical_pass(src, b.vertical, k, b.g, b.h);  // vertical pass
  if (k > kMaxDoublingK) {
    horizontal_pass_transposed(b.vertical, dst, k, b);
    return;
  }
  dst.create(src.rows, src.cols, CV_8UC1);
  b.row_a.resize(static_cast<std::size_t>(src.cols + k));
  b.row_b.resize(static_cast<std::size_t>(src.cols + k));
  for (int y = 0; y < src.rows; ++y) {
    horizontal_min_row(b.vertical.ptr<uchar>(y), src.cols, k, b.row_a.data(), b.row_b.data(), dst.ptr<uchar>(y));
  }
}

void min_filter_square_transposed(const cv::Mat& src, cv::Mat& dst, int k, MinFilterBuffers* buffers) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("min_filter_square_transposed: expected CV_8UC1 input");
  check_k(k);
  if (k == 1 || src.empty()) {
    src.copyTo(dst);
    return;
  }
  MinFilterBuffers local;
  MinFilterBuffers& b = buffers ? *buffers : local;
  vertical_pass(src, b.vertical, k, b.g, b.h);
  horizontal_pass_transposed(b.vertical, dst, k, b);
}

}  // namespace tidewatch::image
