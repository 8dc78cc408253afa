#include "tidewatch/underwater/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace tidewatch::underwater {

std::array<long, 256> histogram_u8(const cv::Mat& image) {
  if (image.type() != CV_8UC1) throw std::invalid_argument("histogram_u8: expected CV_8UC1");
  // Four sub-histograms so that runs of equal values (a plateau of the patch minimum) do not serialise
  // on one counter.
  std::array<std::array<long, 256>, 4> sub{};
  for (int y = 0; y < image.rows; ++y) {
    const uchar* p = image.ptr<uchar>(y);
    int x = 0;
    for (; x + 4 <= image.cols; x += 4) {
      ++sub[0][p[x]];
      ++sub[1][p[x + 1]];
      ++sub[2][p[x + 2]];
      ++sub[3][p[x + 3]];
    }
    for (; x < image.cols; ++x) ++sub[0][p[x]];
  }
  std::array<long, 256> h{};
  for (int b = 0; b < 256; ++b) h[b] = sub[0][b] + sub[1][b] + sub[2][b] + sub[3][b];
  return h;
}

int otsu_level(const std::array<long, 256>& hist, const std::array<double, 256>& value) {
  double n = 0, sum = 0;
  int occupied = 0;
  for (int b = 0; b < 256; ++b) {
    n += static_cast<double>(hist[b]);
    sum += static_cast<double>(hist[b]) * value[b];
    occupied += hist[b] > 0;
  }
  if (occupied < 2) return 0;
  // Between-class variance of {b < t} and {b >= t}: n0 n1 (m0 - m1)^2 / n^2.
  double n0 = 0, s0 = 0, best = -1;
  int best_t = 0;
  for (int t = 1; t < 256; ++t) {
    n0 += static_cast<double>(hist[t - 1]);
    s0 += static_cast<double>(hist[t - 1]) * value[t - 1];
    const double n1 = n - n0;
    if (n0 <= 0 || n1 <= 0) continue;
    const double m0 = s0 / n0, m1 = (sum - s0) / n1;
    const double between = n0 * n1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_t = t;
    }
  }
  return best_t;
}

namespace {

// N = 1 - t_r = 1 - exp(-D) of a depth code.
double fraction_of_A(int code, double depth_scale) { return 1.0 - std::exp(-code * depth_scale); }

// The smallest code whose N is at least `n` (256 when none is).
int level_for(double n, double depth_scale) {
  if (n >= 1.0) return 256;
  const double depth = -std::log(1.0 - n);
  return std::clamp(static_cast<int>(std::ceil(depth / depth_scale - 1e-9)), 0, 256);
}

// The code at quantile q of the histogram (the smallest code with at least q of the pixels at or below it).
int quantile_code(const std::array<long, 256>& hist, long total, double q) {
  const double want = q * static_cast<double>(total);
  long seen = 0;
  for (int b = 0; b < 256; ++b) {
    seen += hist[b];
    if (static_cast<double>(seen) >= want) return b;
  }
  return 255;
}

}  // namespace

FreeSpaceLevel decide_free_space(const cv::Mat& depth_code, double depth_scale, const SegmentationOptions& options) {
  if (depth_code.empty() || depth_code.type() != CV_8UC1) {
    throw std::invalid_argument("decide_free_space: expected a non-empty CV_8UC1 depth code");
  }
  if (!(depth_scale > 0)) throw std::invalid_argument("decide_free_space: depth_scale must be > 0");
  FreeSpaceLevel out;
  const std::array<long, 256> hist = histogram_u8(depth_code);
  const long total = static_cast<long>(depth_code.total());
  // Structure: a frame whose N hardly varies (one uniform surface, a featureless view) cannot be told
  // from open water by any rule relative to A, so it is not trusted.
  out.contrast_N = fraction_of_A(quantile_code(hist, total, 0.98), depth_scale) -
                   fraction_of_A(quantile_code(hist, total, 0.02), depth_scale);
  if (out.contrast_N < options.min_contrast) {
    char text[160];
    std::snprintf(text, sizeof text, "featureless frame: N varies by %.3f over the frame (2nd-98th percentile), below segmentation.min_contrast %.3f",
                  out.contrast_N, options.min_contrast);
    out.reason = text;
    return out;
  }
  out.trusted = true;
  double threshold = options.free_fraction_of_A;
  if (options.rule == "split") {
    // Otsu on D itself (the code is linear in D). Measured against Otsu on N = 1 - exp(-D), which
    // compresses the far end: on SUIM-8 (floor 0.5) 6 against 4 escapes in open water (2 on an
    // obstacle), on the synthetic stream (seeds 1-4, 100 frames) 395 against 384 of 400 (13 on an obstacle).
    std::array<double, 256> value{};
    for (int b = 0; b < 256; ++b) value[b] = b;
    const int split = otsu_level(hist, value);
    out.split_N = fraction_of_A(split, depth_scale);
    threshold = std::clamp(out.split_N, options.split_floor, options.free_fraction_of_A);
  }
  out.threshold_N = threshold;
  out.level = level_for(threshold, depth_scale);
  return out;
}

}  // namespace tidewatch::underwater
