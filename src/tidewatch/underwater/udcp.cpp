#include "tidewatch/underwater/udcp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "tidewatch/core/cpu_dispatch.hpp"
#include "tidewatch/image/min_filter.hpp"

namespace tidewatch::underwater {
namespace {

// normalised_code's row by arithmetic (branch-free, vectorised; SSE2 and AVX2 builds).
TIDEWATCH_CLONE_AVX2
void code_row_arithmetic(const uchar* p, int n, std::uint32_t mul_g, std::uint32_t clamp_g, std::uint32_t mul_b,
                         std::uint32_t clamp_b, uchar* out) {
  for (int x = 0; x < n; ++x) {
    const std::uint32_t b = p[3 * x], g = p[3 * x + 1];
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

GlobalLight estimate_global_light(const cv::Mat& bgr, const cv::Mat& dark, const UdcpOptions& options) {
  GlobalLight out;
  if (bgr.empty() || dark.empty()) {
    out.reason = "empty frame";
    return out;
  }
  if (options.global_light == "robust") {
    // Pass 1: histogram of the dark channel over unsaturated pixels (four interleaved copies, so runs of
    // equal values do not serialise on one counter). The top fraction is a threshold on the value.
    const int sat = options.saturation_level;
    std::array<std::array<std::uint32_t, 257>, 4> hist{};
    for (int y = 0; y < bgr.rows; ++y) {
      const uchar* p = bgr.ptr<uchar>(y);
      const uchar* d = dark.ptr<uchar>(y);
      for (int x = 0; x < bgr.cols; ++x) {
        const int hi = std::max({p[3 * x], p[3 * x + 1], p[3 * x + 2]});
        ++hist[x & 3][hi >= sat ? 256 : d[x]];
      }
    }
    std::array<long, 256> count{};
    long usable = 0;
    for (int v = 0; v < 256; ++v) {
      count[v] = static_cast<long>(hist[0][v]) + hist[1][v] + hist[2][v] + hist[3][v];
      usable += count[v];
    }
    if (usable == 0) {
      out.reason = "every pixel saturated";
      return out;
    }
    const long wanted = std::max(1L, static_cast<long>(std::ceil(options.robust_top_fraction * usable)));
    int threshold = 255;
    for (long seen = 0; threshold > 0; --threshold) {
      seen += count[threshold];
      if (seen >= wanted) break;
    }
    // Pass 2: the mean colour of the unsaturated pixels at or above the threshold.
    double total[3] = {0, 0, 0};
    for (int y = 0; y < bgr.rows; ++y) {
      const uchar* p = bgr.ptr<uchar>(y);
      const uchar* d = dark.ptr<uchar>(y);
      for (int x = 0; x < bgr.cols; ++x) {
        if (d[x] < threshold) continue;
        if (p[3 * x] >= sat || p[3 * x + 1] >= sat || p[3 * x + 2] >= sat) continue;
        for (int c = 0; c < 3; ++c) total[c] += p[3 * x + c];
        ++out.candidates;
      }
    }
    for (int c = 0; c < 3; ++c) out.A[c] = static_cast<float>(total[c] / out.candidates);
  } else {
    double max_value = -1;
    cv::minMaxLoc(dark, nullptr, &max_value);
    const auto top = static_cast<uchar>(max_value);
    int best_sum = -1;
    for (int y = 0; y < bgr.rows; ++y) {
      const uchar* p = bgr.ptr<uchar>(y);
      const uchar* d = dark.ptr<uchar>(y);
      for (int x = 0; x < bgr.cols; ++x) {
        if (d[x] != top) continue;
        ++out.candidates;
        const int s = p[3 * x] + p[3 * x + 1] + p[3 * x + 2];
        if (s > best_sum) {
          best_sum = s;
          out.location = {x, y};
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

void normalised_code(const cv::Mat& bgr, const UdcpTables& tables, cv::Mat& code) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("normalised_code: expected CV_8UC3 BGR");
  code.create(bgr.size(), CV_8UC1);
  if (tables.arithmetic) {
    for (int y = 0; y < bgr.rows; ++y) {
      code_row_arithmetic(bgr.ptr<uchar>(y), bgr.cols, tables.mul_green, tables.clamp_green, tables.mul_blue,
                          tables.clamp_blue, code.ptr<uchar>(y));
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
