#include "tidewatch/image/disk_erosion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace tidewatch::image {
namespace {

// Phase 1: per row, the distance to the nearest background pixel in that row, written transposed
// (column-major) so that phase 2 reads contiguous columns.
void row_distances_transposed(const cv::Mat& mask, std::vector<int>& g, int inf, bool outside_bg) {
  const int w = mask.cols;
  const int h = mask.rows;
  g.resize(static_cast<std::size_t>(w) * h);
  std::vector<int> row(w);
  for (int y = 0; y < h; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    int d = outside_bg ? 1 : inf;  // distance from the left border
    for (int x = 0; x < w; ++x) {
      d = m[x] ? std::min(d, inf - 1) : 0;
      row[x] = d;
      if (d < inf) ++d;
    }
    d = outside_bg ? 1 : inf;
    for (int x = w - 1; x >= 0; --x) {
      d = m[x] ? std::min(d, row[x]) : 0;
      row[x] = d;
      if (d < inf) ++d;
    }
    for (int x = 0; x < w; ++x) g[static_cast<std::size_t>(x) * h + y] = row[x];
  }
}

}  // namespace

void squared_distance_to_background(const cv::Mat& mask, cv::Mat& dist2, const DiskErosionOptions& options) {
  if (mask.type() != CV_8UC1) throw std::invalid_argument("squared_distance_to_background: expected CV_8UC1");
  const int w = mask.cols;
  const int h = mask.rows;
  dist2.create(h, w, CV_32SC1);
  if (mask.empty()) return;
  // "Infinite" distance that keeps every square below INT_MAX.
  const int inf = w + h + 2;
  const bool outside_bg = options.outside_is_background;
  std::vector<int> g;
  row_distances_transposed(mask, g, inf, outside_bg);

  // Phase 2: per column, the lower envelope of the parabolas f_i(y) = (y - i)^2 + g(i)^2 over the
  // sites i of that column (Meijster et al.). The image border as background adds the parabolas of
  // the sites -1 and h with g = 0, i.e. a final min with (y + 1)^2 and (h - y)^2.
  std::vector<int> s(h), t(h);
  for (int x = 0; x < w; ++x) {
    const int* gc = g.data() + static_cast<std::size_t>(x) * h;
    const auto f = [gc](int y, int i) { return (y - i) * (y - i) + gc[i] * gc[i]; };
    const auto sep = [gc](int i, int u) {
      const long num = static_cast<long>(u) * u - static_cast<long>(i) * i +
                       static_cast<long>(gc[u]) * gc[u] - static_cast<long>(gc[i]) * gc[i];
      const long den = 2L * (u - i);
      return static_cast<int>(num >= 0 ? num / den : -((-num + den - 1) / den));  // floor
    };
    int q = 0;
    s[0] = 0;
    t[0] = 0;
    for (int u = 1; u < h; ++u) {
      while (q >= 0 && f(t[q], s[q]) > f(t[q], u)) --q;
      if (q < 0) {
        q = 0;
        s[0] = u;
      } else {
        const int wpos = 1 + sep(s[q], u);
        if (wpos < h) {
          ++q;
          s[q] = u;
          t[q] = wpos;
        }
      }
    }
    for (int y = h - 1; y >= 0; --y) {
      int d = f(y, s[q]);
      if (outside_bg) d = std::min(d, std::min((y + 1) * (y + 1), (h - y) * (h - y)));
      dist2.at<int>(y, x) = d;
      if (y == t[q]) --q;
    }
  }
}

void erode_disk(const cv::Mat& mask, cv::Mat& dst, double radius_px, const DiskErosionOptions& options) {
  if (!(radius_px >= 0.0) || !std::isfinite(radius_px)) {
    throw std::invalid_argument("erode_disk: radius must be finite and >= 0");
  }
  cv::Mat dist2;
  squared_distance_to_background(mask, dist2, options);
  const double r2 = radius_px * radius_px;
  // Surviving pixels: every background pixel q has |q - p|^2 > r^2; integer squares, so compare
  // against floor(r^2).
  const int limit = static_cast<int>(std::min<double>(std::floor(r2), std::numeric_limits<int>::max() - 1));
  dst.create(mask.size(), CV_8UC1);
  for (int y = 0; y < mask.rows; ++y) {
    const int* d = dist2.ptr<int>(y);
    uchar* o = dst.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) o[x] = d[x] > limit ? 255 : 0;
  }
}

}  // namespace tidewatch::image
