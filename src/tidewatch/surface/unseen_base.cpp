#include "tidewatch/surface/unseen_base.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

namespace tidewatch::surface {

MatchedMask matched_mask(const cv::Mat& disparity16, int min_disparity, int num_disparities, int block_size_px,
                         const Eigen::Matrix<double, 3, 4>& p1, double focal_baseline_px_m) {
  if (disparity16.type() != CV_16SC1) throw std::invalid_argument("matched_mask: expected a CV_16S disparity image");
  MatchedMask mask;
  // Invalid disparities are (min_disparity - 1) * 16 (or smaller, e.g. after speckle filtering).
  cv::compare(disparity16, cv::Scalar(min_disparity * 16), mask.matched, cv::CMP_GE);
  mask.p1 = p1;
  mask.first_column = std::clamp(min_disparity + num_disparities - 1 + block_size_px / 2, 0, disparity16.cols);
  mask.disparity16 = disparity16;
  mask.focal_baseline_px_m = focal_baseline_px_m;
  return mask;
}

long nearer_pixels(const BaseWindow& window, const MatchedMask& mask, double depth_m) {
  if (!(mask.focal_baseline_px_m > 0.0) || !(depth_m > 0.0) || window.pixels <= 0 || mask.disparity16.empty()) return 0;
  // Z < depth  <=>  d > f b / depth, in the matcher's 1/16 px steps (invalid disparities are negative
  // or below the search range, and fail the test for any positive threshold).
  const double threshold16 = 16.0 * mask.focal_baseline_px_m / depth_m;
  if (threshold16 >= 32767.0) return 0;
  cv::Mat nearer;
  cv::compare(mask.disparity16(window.rect), cv::Scalar(threshold16), nearer, cv::CMP_GT);
  return cv::countNonZero(nearer);
}

BaseWindow base_window(double lateral_lo_m, double lateral_hi_m, double near_m, double base_m, const PlaneFrame& frame,
                       const MatchedMask& mask) {
  BaseWindow w;
  if (mask.matched.empty() || !(base_m > 0.0) || !(lateral_lo_m <= lateral_hi_m)) return w;
  double u_lo = std::numeric_limits<double>::infinity(), u_hi = -u_lo, v_lo = u_lo, v_hi = -u_lo;
  for (const double lateral : {lateral_lo_m, lateral_hi_m}) {
    for (const double height : {0.0, base_m}) {
      const Eigen::Vector3d x = frame.to_camera(Eigen::Vector3d(lateral, near_m, height));
      const Eigen::Vector3d uvw = mask.p1.leftCols<3>() * x + mask.p1.col(3);
      if (!(uvw.z() > 1e-6)) return w;  // behind the camera
      const double u = uvw.x() / uvw.z(), v = uvw.y() / uvw.z();
      u_lo = std::min(u_lo, u);
      u_hi = std::max(u_hi, u);
      v_lo = std::min(v_lo, v);
      v_hi = std::max(v_hi, v);
    }
  }
  const int cols = mask.matched.cols, rows = mask.matched.rows;
  // Pixel centres inside [u_lo, u_hi] x [v_lo, v_hi], clipped (clamped in double: no overflow for far-off values).
  const int x0 = static_cast<int>(std::clamp(std::ceil(u_lo), static_cast<double>(mask.first_column), static_cast<double>(cols)));
  const int x1 = static_cast<int>(std::clamp(std::floor(u_hi) + 1.0, static_cast<double>(x0), static_cast<double>(cols)));
  const int y0 = static_cast<int>(std::clamp(std::ceil(v_lo), 0.0, static_cast<double>(rows)));
  const int y1 = static_cast<int>(std::clamp(std::floor(v_hi) + 1.0, static_cast<double>(y0), static_cast<double>(rows)));
  w.rect = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  w.pixels = w.rect.area();
  if (w.pixels > 0) w.matched = cv::countNonZero(mask.matched(w.rect));
  return w;
}

}  // namespace tidewatch::surface
