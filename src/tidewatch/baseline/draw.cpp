#include "tidewatch/baseline/draw.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace tidewatch::baseline {

std::vector<cv::Point2d> superpixel_centroids(const SuperpixelFrameResult& result) {
  const cv::Mat& labels = result.labels_px;
  const auto n = static_cast<std::size_t>(result.superpixels.count);
  std::vector<cv::Point2d> sum(n, cv::Point2d(0, 0));
  std::vector<long> count(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const auto k = static_cast<std::size_t>(row[x]);
      sum[k] += cv::Point2d(x, y);
      ++count[k];
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] > 0) sum[k] *= 1.0 / static_cast<double>(count[k]);
  }
  return sum;
}

cv::Mat draw_superpixel_result(const cv::Mat& bgr, const SuperpixelFrameResult& result, const DrawStyle& style) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::invalid_argument("draw_superpixel_result: expected 8-bit BGR");
  const cv::Size size = result.frame.size;
  if (result.labels_px.size() != size) throw std::invalid_argument("draw_superpixel_result: labels do not match the size");
  cv::Mat out;
  cv::resize(bgr, out, size, 0, 0, cv::INTER_AREA);
  // Boundaries: a pixel whose right or lower neighbour has another label.
  const cv::Vec3b boundary(static_cast<unsigned char>(style.boundary[0]), static_cast<unsigned char>(style.boundary[1]),
                           static_cast<unsigned char>(style.boundary[2]));
  for (int y = 0; y < size.height; ++y) {
    const int* row = result.labels_px.ptr<int>(y);
    const int* below = result.labels_px.ptr<int>(std::min(y + 1, size.height - 1));
    cv::Vec3b* px = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size.width; ++x) {
      if (row[std::min(x + 1, size.width - 1)] != row[x] || below[x] != row[x]) px[x] = boundary;
    }
  }
  const auto centres = superpixel_centroids(result);
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const cv::Point c(static_cast<int>(std::lround(centres[k].x)), static_cast<int>(std::lround(centres[k].y)));
    cv::circle(out, c, style.dot_radius_px, result.is_free[k] ? style.free : style.obstacle, cv::FILLED);
  }
  const double r = result.frame.radius_px;
  if (result.frame.escape_found) {
    const cv::Point c(static_cast<int>(std::lround(result.frame.escape_px.x)),
                      static_cast<int>(std::lround(result.frame.escape_px.y)));
    cv::circle(out, c, static_cast<int>(std::lround(r)), style.escape, style.line_px, cv::LINE_AA);
  } else {
    cv::circle(out, cv::Point(size.width / 2, 0), static_cast<int>(std::lround(r)), style.no_escape, style.line_px,
               cv::LINE_AA);
  }
  return out;
}

}  // namespace tidewatch::baseline
