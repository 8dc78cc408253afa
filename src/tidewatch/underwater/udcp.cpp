#include "tidewatch/underwater/udcp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "tidewatch/core/cpu_dispatch.hpp"
#include "tidewatch/image/lut_u8.hpp"
#include "tidewatch/image/min_filter.hpp"

namespace tidewatch::underwater {
namespace {

// B and G of a BGR row into two contiguous rows (the arithmetic below then widens contiguous bytes,
// which is far cheaper for the vector units than picking every third byte into 32-bit lanes).
TIDEWATCH_CLONE_AVX2
void split_blue_green(const uchar* p, int n, uchar* blue, uchar* green) {
  for (int x = 0; x < n; ++x) {
    blue[x] = p[3 * x];
    green[x] = p[3 * x + 1];
  }
}

// normalised_code's row by arithmetic (branch-free, vectorised; SSE2 and AVX2 builds).
TIDEWATCH_CLONE_AVX2
void code_row_arithmetic(const uchar* blue, const uchar* green, int n, std::uint32_t mul_g, std::uint32_t clamp_g,
                         std::uint32_t mul_b, std::uint32_t clamp_b, uchar* out) {
  for (int x = 0; x < n; ++x) {
    const std::uint32_t b = blue[x], g = green[x];
    // Below the clamp I * mul < 255 * 2^24, so the 32-bit product is exact there.
    const std::uint32_t cb = b >= clamp_b ? 255u : (b * mul_b + (1u << 23)) >> 24;
    const std::uint32_t cg = g >= clamp_g ? 255u : (g * mul_g + (1u << 23)) >> 24;
    out[x] = static_cast<uchar>(cb < cg ? cb : cg);
  }
}

TIDEWATCH_CLONE_AVX2
void min_green_blue_row(const uchar* p, int n, uchar* out) {
  for (int x = 0; x < n; ++x) {
    const uchar b = p[3 * x], g = p[3 * x + 1];
    out[x] = b < g ? b : g;
  }
}

// Global light, robust rule, pass 1: the usable dark values -- d where every channel is below `sat`, else
// 0 -- into `out`; returns the usable count and, in max_dark, the largest usable dark value (0 if none).
TIDEWATCH_CLONE_AVX2
long usable_dark_row(const uchar* p, const uchar* d, int n, int sat, uchar* out, int& max_dark) {
  const uchar below = static_cast<uchar>(sat - 1);  // usable: max(B, G, R) <= sat - 1 (sat in 1..256)
  int usable = 0;
  uchar m = 0;
  for (int x = 0; x < n; ++x) {
    const uchar b = p[3 * x], g = p[3 * x + 1], r = p[3 * x + 2];
    const uchar hi = std::max(std::max(b, g), r);
    const uchar ok = hi <= below ? 0xFF : 0;
    usable += ok & 1;
    const uchar v = static_cast<uchar>(d[x] & ok);
    out[x] = v;
    m = std::max(m, v);
  }
  max_dark = m;
  return usable;
}

// Pass 2: how many usable dark values are >= t (t >= 1, so the zeros of unusable pixels never count).
// Byte counters per lane, emptied every 255 blocks, so the vectoriser keeps 32 or 16 of them in a register.
TIDEWATCH_CLONE_AVX2
long count_at_or_above(const uchar* v, std::size_t n, uchar t) {
  constexpr std::size_t kLanes = 32;
  long count = 0;
  std::size_t i = 0;
  while (i + kLanes <= n) {
    uchar lane[kLanes] = {};
    const std::size_t blocks = std::min<std::size_t>(255, (n - i) / kLanes);
    for (std::size_t b = 0; b < blocks; ++b, i += kLanes) {
      for (std::size_t j = 0; j < kLanes; ++j) lane[j] = static_cast<uchar>(lane[j] + (v[i + j] >= t));
    }
    for (std::size_t j = 0; j < kLanes; ++j) count += lane[j];
  }
  for (; i < n; ++i) count += v[i] >= t;
  return count;
}

// Passes 3 and the brightest rule skip blocks of kBlock dark values whose maximum is below their
// threshold; block_max is that maximum (inlined into the callers' clones, where it vectorises).
constexpr int kBlock = 32;
__attribute__((always_inline)) inline uchar block_max(const uchar* d) {
  uchar m = 0;
  for (int j = 0; j < kBlock; ++j) m = std::max(m, d[j]);
  return m;
}

// Pass 3 (t >= 1): sums of B, G, R over the pixels whose usable dark value is >= t, and their number.
// Such pixels are few (the top fraction): blocks of 32 without one are skipped after a vectorised maximum.
TIDEWATCH_CLONE_AVX2
long sum_usable_at_or_above(const uchar* p, const uchar* usable_dark, int n, uchar t, long* sum_bgr) {
  long count = 0;
  const auto take = [&](int x) {
    ++count;
    sum_bgr[0] += p[3 * x];
    sum_bgr[1] += p[3 * x + 1];
    sum_bgr[2] += p[3 * x + 2];
  };
  int x = 0;
  for (; x + kBlock <= n; x += kBlock) {
    if (block_max(usable_dark + x) < t) continue;
    int c = 0, s0 = 0, s1 = 0, s2 = 0;  // branch-free in a block with a hit (a level often fills it)
    for (int j = 0; j < kBlock; ++j) {
      const int k = usable_dark[x + j] >= t;
      const uchar* q = p + 3 * (x + j);
      c += k;
      s0 += k * q[0];
      s1 += k * q[1];
      s2 += k * q[2];
    }
    count += c;
    sum_bgr[0] += s0;
    sum_bgr[1] += s1;
    sum_bgr[2] += s2;
  }
  for (; x < n; ++x) {
    if (usable_dark[x] >= t) take(x);
  }
  return count;
}

// Pass 3 for t = 0: sums of B, G, R over every usable pixel (every channel below `sat`), and their number.
TIDEWATCH_CLONE_AVX2
long sum_usable(const uchar* p, int n, int sat, long* sum_bgr) {
  long count = 0, sb = 0, sg = 0, sr = 0;
  for (int x = 0; x < n; ++x) {
    const int b = p[3 * x], g = p[3 * x + 1], r = p[3 * x + 2];
    const int take = std::max(std::max(b, g), r) < sat;
    count += take;
    sb += take ? b : 0;
    sg += take ? g : 0;
    sr += take ? r : 0;
  }
  sum_bgr[0] += sb;
  sum_bgr[1] += sg;
  sum_bgr[2] += sr;
  return count;
}

// Brightest rule: the largest B + G + R among pixels whose dark value is `top`, the image's maximum
// (-1 if none); `count` gains their number. Blocks of 32 whose (vectorised) maximum is below `top`
// hold no such pixel and are skipped without reading the colours; runs of the others are scanned
// branch-free (the patch minimum makes plateaus, so such pixels come in blocks).
TIDEWATCH_CLONE_AVX2
int best_sum_at(const uchar* p, const uchar* d, int n, int top, int& count) {
  int best = -1, c = 0;
  const auto scan = [&](int begin, int end) {
    for (int x = begin; x < end; ++x) {
      const int at_top = d[x] == top;
      c += at_top;
      best = std::max(best, (p[3 * x] + p[3 * x + 1] + p[3 * x + 2] + 1) * at_top - 1);
    }
  };
  // Consecutive blocks with a hit are scanned as one run (one reduction per run, not per block).
  int x = 0, run = -1;
  for (; x + kBlock <= n; x += kBlock) {
    if (block_max(d + x) >= top) {
      if (run < 0) run = x;
    } else if (run >= 0) {
      scan(run, x);
      run = -1;
    }
  }
  scan(run >= 0 ? run : x, n);
  count += c;
  return best;
}

}  // namespace

void min_green_blue(const cv::Mat& bgr, cv::Mat& out) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("min_green_blue: expected CV_8UC3 BGR");
  out.create(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) min_green_blue_row(bgr.ptr<uchar>(y), bgr.cols, out.ptr<uchar>(y));
}

void udcp_dark_channel(const cv::Mat& bgr, int patch_px, cv::Mat& dark) {
  cv::Mat gb;
  min_green_blue(bgr, gb);
  image::min_filter_square(gb, dark, patch_px);
}

GlobalLight estimate_global_light(const cv::Mat& bgr, const cv::Mat& dark, const UdcpOptions& options, cv::Mat* workspace) {
  GlobalLight out;
  if (bgr.empty() || dark.empty()) {
    out.reason = "empty frame";
    return out;
  }
  if (bgr.type() != CV_8UC3 || dark.type() != CV_8UC1 || bgr.size() != dark.size()) {
    throw std::invalid_argument("estimate_global_light: expected a CV_8UC3 frame and a CV_8UC1 dark channel of its size");
  }
  if (options.global_light == "robust") {
    // The top fraction of the usable (unsaturated) pixels' dark values is a threshold on the value: the
    // largest t with count(dark >= t) >= wanted, found by bisection over t with vectorised counts of
    // the usable dark values (one byte per pixel, 0 where unusable).
    // usable: every channel below sat (config range 1..255; 256 and above: every pixel).
    const int sat = std::min(options.saturation_level, 256);
    if (sat < 1) {
      out.reason = "every pixel saturated (saturation_level < 1)";
      return out;
    }
    cv::Mat local;
    cv::Mat& usable_dark = workspace ? *workspace : local;
    if (!usable_dark.isContinuous()) usable_dark.release();
    usable_dark.create(dark.size(), CV_8UC1);
    long usable = 0;
    int top = 0;
    for (int y = 0; y < bgr.rows; ++y) {
      int m = 0;
      usable += usable_dark_row(bgr.ptr<uchar>(y), dark.ptr<uchar>(y), bgr.cols, sat, usable_dark.ptr<uchar>(y), m);
      top = std::max(top, m);
    }
    if (usable == 0) {
      out.reason = "every pixel saturated";
      return out;
    }
    const long wanted = std::max(1L, static_cast<long>(std::ceil(options.robust_top_fraction * usable)));
    const auto count = [&](int t) {  // usable_dark is continuous: one run over all its bytes
      return count_at_or_above(usable_dark.ptr<uchar>(0), usable_dark.total(), static_cast<uchar>(t));
    };
    int threshold = 0;  // 0: every usable pixel (fewer than `wanted` have a dark value >= 1)
    if (top >= 1 && count(1) >= wanted) {
      int lo = 1, hi = top;  // invariant: count(lo) >= wanted; the answer is in [lo, hi]
      while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        if (count(mid) >= wanted) {
          lo = mid;
        } else {
          hi = mid - 1;
        }
      }
      threshold = lo;
    }
    // The mean colour of the usable pixels at or above the threshold.
    long total[3] = {0, 0, 0};
    long n = 0;
    for (int y = 0; y < bgr.rows; ++y) {
      n += threshold >= 1 ? sum_usable_at_or_above(bgr.ptr<uchar>(y), usable_dark.ptr<uchar>(y), bgr.cols,
                                                   static_cast<uchar>(threshold), total)
                          : sum_usable(bgr.ptr<uchar>(y), bgr.cols, sat, total);
    }
    out.candidates = static_cast<int>(n);
    for (int c = 0; c < 3; ++c) out.A[c] = static_cast<float>(static_cast<double>(total[c]) / static_cast<double>(n));
  } else {
    // Brightest: among the pixels at the largest dark value, the first (row-major) with the largest
    // B + G + R.
    double max_value = -1;
    cv::minMaxLoc(dark, nullptr, &max_value);
    const int top = static_cast<int>(max_value);
    int best_sum = -1, candidates = 0;
    for (int y = 0; y < bgr.rows; ++y) {
      best_sum = std::max(best_sum, best_sum_at(bgr.ptr<uchar>(y), dark.ptr<uchar>(y), bgr.cols, top, candidates));
    }
    out.candidates = candidates;
    bool found = false;
    for (int y = 0; y < bgr.rows && !found; ++y) {
      const uchar* p = bgr.ptr<uchar>(y);
      const uchar* d = dark.ptr<uchar>(y);
      for (int x = 0; x < bgr.cols; ++x) {
        if (d[x] == top && p[3 * x] + p[3 * x + 1] + p[3 * x + 2] == best_sum) {
          out.location = {x, y};
          found = true;
          break;
        }
      }
    }
    const cv::Vec3b a = bgr.at<cv::Vec3b>(out.location);
    out.A = cv::Vec3f(a[0], a[1], a[2]);
  }
  if (out.A[0] < 1.0f || out.A[1] < 1.0f) {
    out.reason = "global light A is zero in G or B (black frame)";
    return out;
  }
  out.valid = true;
  return out;
}

UdcpTables make_udcp_tables(const cv::Vec3f& A, double t_min) {
  UdcpTables t;
  const double n_max = 1.0 - t_min;
  t.code_step = static_cast<float>(n_max / 255.0);
  const double d_max = -std::log(t_min);
  t.depth_scale = static_cast<float>(d_max / 255.0);
  const auto code_of = [&](double ratio) {
    return static_cast<uchar>(std::lround(std::clamp(ratio / n_max, 0.0, 1.0) * 255.0));
  };
  const double ag = std::max(1e-6f, A[1]);
  const double ab = std::max(1e-6f, A[0]);
  // The code of I / A in steps of n_max / 255, rounded: code = (I * mul + 2^23) >> 24 with
  // mul = 2^24 * 255 / (A n_max), 255 from the clamp on (I >= clamp). normalised_code computes exactly
  // this per pixel (vectorised); the tables hold the same values. For A n_max below about 1 the
  // multiplier would not fit in 32 bits: then the tables are made from the division and used as they are.
  const auto channel = [&](double a, std::array<uchar, 256>& table, std::uint32_t& mul, std::uint32_t& clamp) {
    const double ideal = 16777216.0 * 255.0 / (a * n_max);
    if (!(ideal < 4.2e9)) {
      for (int v = 0; v < 256; ++v) table[static_cast<std::size_t>(v)] = code_of(v / a);
      return false;
    }
    mul = static_cast<std::uint32_t>(std::llround(ideal));
    clamp = 256;
    for (std::uint32_t v = 0; v < 256; ++v) {
      const std::uint64_t code = (std::uint64_t{v} * mul + (1u << 23)) >> 24;
      if (code >= 255 && clamp == 256) clamp = v;
      table[v] = static_cast<uchar>(v >= clamp ? 255 : code);
    }
    return true;
  };
  const bool green_arith = channel(ag, t.code_green, t.mul_green, t.clamp_green);
  const bool blue_arith = channel(ab, t.code_blue, t.mul_blue, t.clamp_blue);
  t.arithmetic = green_arith && blue_arith;
  for (int v = 0; v < 256; ++v) {
    const double transmission = std::max(t_min, 1.0 - v * n_max / 255.0);
    const double d = -std::log(transmission);
    t.depth[v] = static_cast<float>(d);
    t.depth_u8[v] = static_cast<uchar>(std::lround(std::clamp(d / d_max, 0.0, 1.0) * 255.0));
  }
  return t;
}

void normalised_code(const cv::Mat& bgr, const UdcpTables& tables, cv::Mat& code, CodePath path) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("normalised_code: expected CV_8UC3 BGR");
  code.create(bgr.size(), CV_8UC1);
  // Fastest first: two table lookups by vector permutes (AVX-512 VBMI), else the arithmetic form (any
  // vector unit), else the tables one pixel at a time. All three give the same codes.
  const bool can_permute = std::string(image::lut_u8_isa()) != "scalar";
  const bool permutes = can_permute && (path == CodePath::kFastest || path == CodePath::kPermutes);
  const bool arithmetic = !permutes && tables.arithmetic && (path == CodePath::kFastest || path == CodePath::kArithmetic);
  if (permutes || arithmetic) {
    std::vector<uchar> blue(static_cast<std::size_t>(bgr.cols)), green(static_cast<std::size_t>(bgr.cols));
    for (int y = 0; y < bgr.rows; ++y) {
      split_blue_green(bgr.ptr<uchar>(y), bgr.cols, blue.data(), green.data());
      if (permutes) {
        image::lut_min2_u8(blue.data(), green.data(), bgr.cols, tables.code_blue.data(), tables.code_green.data(),
                           code.ptr<uchar>(y));
      } else {
        code_row_arithmetic(blue.data(), green.data(), bgr.cols, tables.mul_green, tables.clamp_green,
                            tables.mul_blue, tables.clamp_blue, code.ptr<uchar>(y));
      }
    }
    return;
  }
  const uchar* lg = tables.code_green.data();
  const uchar* lb = tables.code_blue.data();
  for (int y = 0; y < bgr.rows; ++y) {
    const uchar* p = bgr.ptr<uchar>(y);
    uchar* o = code.ptr<uchar>(y);
    for (int x = 0; x < bgr.cols; ++x) o[x] = std::min(lb[p[3 * x]], lg[p[3 * x + 1]]);
  }
}

void transmission_from_code(const cv::Mat& code, const UdcpTables& tables, cv::Mat& transmission) {
  transmission.create(code.size(), CV_32FC1);
  const float t_min = 1.0f - 255.0f * tables.code_step;
  for (int y = 0; y < code.rows; ++y) {
    const uchar* c = code.ptr<uchar>(y);
    float* t = transmission.ptr<float>(y);
    for (int x = 0; x < code.cols; ++x) t[x] = std::max(t_min, 1.0f - c[x] * tables.code_step);
  }
}

}  // namespace tidewatch::underwater
