#include "tidewatch/image/disk_erosion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#endif

#include "tidewatch/core/cpu_dispatch.hpp"
#include "tidewatch/image/min_filter.hpp"

namespace tidewatch::image {
namespace {

// The row kernels of the two passes, branch-free so that they vectorise (SSE2 and AVX2 builds).
TIDEWATCH_CLONE_AVX2
void down_row(const uchar* m, short* v, short* run, int w, short cap) {
  for (int x = 0; x < w; ++x) {
    const short d = m[x] ? run[x] : short{0};
    v[x] = d;
    run[x] = static_cast<short>(d < cap ? d + 1 : cap);
  }
}
TIDEWATCH_CLONE_AVX2
void up_row(short* v, short* run, int w, short cap) {
  for (int x = 0; x < w; ++x) {
    const short d = v[x] < run[x] ? v[x] : run[x];
    v[x] = d;
    run[x] = static_cast<short>(d < cap ? d + 1 : cap);
  }
}
TIDEWATCH_CLONE_AVX2
void forward_row(const short* r, short* rem, uchar* o, int n) {
  for (int y = 0; y < n; ++y) {
    const short cur = r[y] > rem[y] ? r[y] : rem[y];
    o[y] = cur >= 0 ? 0 : 255;
    rem[y] = static_cast<short>(cur - 1);
  }
}
TIDEWATCH_CLONE_AVX2
void backward_row(const short* r, short* rem, uchar* o, int n) {
  for (int y = 0; y < n; ++y) {
    const short cur = r[y] > rem[y] ? r[y] : rem[y];
    o[y] = cur >= 0 ? 0 : o[y];
    rem[y] = static_cast<short>(cur - 1);
  }
}

// r[x] = table[v[x]] for a table of at most 64 int16 entries (v in [0, size)): 32 lookups per
// two-register permute with AVX-512BW (checked at run time); a plain loop otherwise or for larger tables.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target("avx512f,avx512bw"))) void lookup16_avx512(const short* v, short* r, int n, const short* table64) {
  const __m512i t0 = _mm512_loadu_si512(table64), t1 = _mm512_loadu_si512(table64 + 32);
  int x = 0;
  for (; x + 32 <= n; x += 32) {
    _mm512_storeu_si512(r + x, _mm512_permutex2var_epi16(t0, _mm512_loadu_si512(v + x), t1));
  }
  for (; x < n; ++x) r[x] = table64[v[x]];
}
bool have_avx512bw() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
  }();
  return yes;
}
#endif

void lookup16(const short* v, short* r, int n, const std::vector<short>& table) {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  if (table.size() <= 64 && have_avx512bw()) {
    short t64[64];
    for (int i = 0; i < 64; ++i) t64[i] = table[std::min<std::size_t>(static_cast<std::size_t>(i), table.size() - 1)];
    lookup16_avx512(v, r, n, t64);
    return;
  }
#endif
  for (int x = 0; x < n; ++x) r[x] = table[static_cast<std::size_t>(v[x])];
}

}  // namespace

void erode_disk(const cv::Mat& mask, cv::Mat& dst, double radius_px, const DiskErosionOptions& options,
                DiskErosionBuffers* buffers) {
  if (mask.type() != CV_8UC1) throw std::invalid_argument("erode_disk: expected CV_8UC1");
  if (!(radius_px >= 0.0) || !std::isfinite(radius_px) || radius_px > 16000.0) {
    throw std::invalid_argument("erode_disk: radius must be finite, >= 0 and <= 16000 px");
  }
  DiskErosionBuffers local;
  DiskErosionBuffers& b = buffers ? *buffers : local;
  const int w = mask.cols, h = mask.rows;
  dst.create(h, w, CV_8UC1);
  if (mask.empty()) return;
  const double r2 = radius_px * radius_px;
  const int R = static_cast<int>(std::floor(radius_px));
  const bool outside_bg = options.outside_is_background;
  // Half-width of the blocked interval for a background pixel at vertical distance v <= R:
  // floor(sqrt(r^2 - v^2)); -1 = blocks nothing. Distances are capped at R + 1.
  const int cap = R + 1;
  std::vector<short> half_width(cap + 1, -1);
  for (int v = 0; v <= R; ++v) {
    int hw = static_cast<int>(std::floor(std::sqrt(std::max(0.0, r2 - static_cast<double>(v) * v))));
    while (static_cast<double>(hw + 1) * (hw + 1) + static_cast<double>(v) * v <= r2) ++hw;  // guard rounding
    while (hw > 0 && static_cast<double>(hw) * hw + static_cast<double>(v) * v > r2) --hw;
    half_width[v] = static_cast<short>(hw);
  }

  // Pass 1, down and up the columns (rows are vectors): v = vertical distance to background, capped.
  b.vertical.create(h, w, CV_16SC1);
  {
    std::vector<short> run(w, static_cast<short>(outside_bg ? 1 : cap));
    for (int y = 0; y < h; ++y) down_row(mask.ptr<uchar>(y), b.vertical.ptr<short>(y), run.data(), w, static_cast<short>(cap));
    std::fill(run.begin(), run.end(), static_cast<short>(outside_bg ? 1 : cap));
    for (int y = h - 1; y >= 0; --y) up_row(b.vertical.ptr<short>(y), run.data(), w, static_cast<short>(cap));
  }
  // Each pixel's blocked half-width along its row.
  b.reach.create(h, w, CV_16SC1);
  for (int y = 0; y < h; ++y) lookup16(b.vertical.ptr<short>(y), b.reach.ptr<short>(y), w, half_width);
  // Pass 2, along the rows (on the transpose, so again rows are vectors): a pixel is blocked when
  // an interval reaches it from the left or from the right. `rem` = how far the longest interval
  // started so far still reaches; the border columns -1 and w block with half-width R when outside
  // is background.
  transpose_16(b.reach, b.reach_t);  // w x h
  b.out_t.create(w, h, CV_8UC1);
  const short start = static_cast<short>(outside_bg ? R - 1 : -1);
  {
    std::vector<short> rem(h, start);
    for (int x = 0; x < w; ++x) forward_row(b.reach_t.ptr<short>(x), rem.data(), b.out_t.ptr<uchar>(x), h);
    std::fill(rem.begin(), rem.end(), start);
    for (int x = w - 1; x >= 0; --x) backward_row(b.reach_t.ptr<short>(x), rem.data(), b.out_t.ptr<uchar>(x), h);
  }
  transpose_u8(b.out_t, dst);
}

}  // namespace tidewatch::image
