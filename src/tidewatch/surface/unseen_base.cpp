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

PixelRay pixel_ray(double u, double v, const PlaneFrame& frame, const Eigen::Matrix<double, 3, 4>& p1) {
  // Left rectified camera: P1 = [K | K t]; the ray of (u, v) is K^-1 (u, v, 1) from the centre -t.
  const Eigen::Matrix3d k_inv = p1.leftCols<3>().inverse();
  return {frame.to_plane(-k_inv * p1.col(3)), frame.rotation * (k_inv * Eigen::Vector3d(u, v, 1.0))};
}

namespace {
/// A walk along a row from `start` in direction `step` (+1 / -1), at most max_steps pixels and not past
/// `limit` (exclusive). It stops at the first pixel at which at least half of the last run_px walked
/// pixels (fewer at the start) are matched, and returns the walked pixel nearest to `start` that is
/// matched within that run: the unmatched part ends just before it. A blocked pixel stops it at once
/// (returned). Returns `limit` when the walk reaches the limit, and nothing when it gives up after
/// max_steps.
std::optional<int> walk(const std::uint8_t* row, const std::uint8_t* blocked, int start, int step, int limit, int run_px,
                        int max_steps) {
  std::vector<std::uint8_t> last(static_cast<std::size_t>(run_px), 0);
  int matched_in_run = 0, walked = 0;
  for (int x = start; x != limit; x += step, ++walked) {
    if (walked >= max_steps) return std::nullopt;
    if (blocked[x]) return x;  // a nearer object: the unmatched part seen ends here
    const std::uint8_t m = row[x] != 0 ? 1 : 0;
    std::uint8_t& slot = last[static_cast<std::size_t>(walked % run_px)];
    matched_in_run += m - slot;
    slot = m;
    const int in_run = std::min(walked + 1, run_px);
    if (m && 2 * matched_in_run >= in_run) {
      int first = x;
      for (int k = 1; k < in_run; ++k) {
        if (row[x - k * step]) first = x - k * step;
      }
      return first;
    }
  }
  return limit;
}

int median_of(std::vector<int>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
}  // namespace

std::pair<int, int> unmatched_span(const BaseWindow& window, const MatchedMask& mask, int max_walk_px,
                                   const std::vector<cv::Rect>& blocked, int run_px) {
  if (run_px < 1 || run_px > 1000) throw std::invalid_argument("unmatched_span: run_px must be in [1, 1000]");
  const cv::Rect& r = window.rect;
  if (r.area() <= 0 || mask.matched.empty() || max_walk_px <= 0) return {r.x, r.x + std::max(0, r.width)};
  std::vector<int> lefts, rights;
  lefts.reserve(static_cast<std::size_t>(r.height));
  rights.reserve(static_cast<std::size_t>(r.height));
  // Left of first_column nothing is ever matched: a walk reaching it has not found the body's end, unless
  // first_column is the image edge.
  const int left_limit = mask.first_column - 1;
  std::vector<std::uint8_t> blocked_row(static_cast<std::size_t>(mask.matched.cols), 0);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const std::uint8_t* row = mask.matched.ptr<std::uint8_t>(y);
    std::fill(blocked_row.begin(), blocked_row.end(), std::uint8_t{0});
    for (const cv::Rect& b : blocked) {
      if (y < b.y || y >= b.y + b.height) continue;
      const int b0 = std::clamp(b.x, 0, mask.matched.cols), b1 = std::clamp(b.x + b.width, b0, mask.matched.cols);
      std::fill(blocked_row.begin() + b0, blocked_row.begin() + b1, std::uint8_t{1});
    }
    const std::optional<int> stop_left = walk(row, blocked_row.data(), r.x - 1, -1, left_limit, run_px, max_walk_px);
    if (stop_left && (*stop_left != left_limit || left_limit == -1)) lefts.push_back(*stop_left + 1);
    const std::optional<int> stop_right =
        walk(row, blocked_row.data(), r.x + r.width, +1, mask.matched.cols, run_px, max_walk_px);
    if (stop_right) rights.push_back(*stop_right);
  }
  // A side grows only when most rows found where the unmatched part ends.
  const auto enough = static_cast<std::size_t>(r.height + 1) / 2;
  const int left = lefts.size() >= enough ? std::min(median_of(lefts), r.x) : r.x;
  const int right = rights.size() >= enough ? std::max(median_of(rights), r.x + r.width) : r.x + r.width;
  return {left, right};
}

}  // namespace tidewatch::surface
