#include "tidewatch/baseline/escape.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace tidewatch::baseline {

bool circle_in_free(const cv::Mat& free_mask, const cv::Point2d& centre, double radius_px) {
  if (free_mask.empty() || free_mask.type() != CV_8U) throw std::invalid_argument("circle_in_free: expected a CV_8U mask");
  const double r2 = radius_px * radius_px;
  const int y0 = std::max(0, static_cast<int>(std::floor(centre.y - radius_px)));
  const int y1 = std::min(free_mask.rows - 1, static_cast<int>(std::ceil(centre.y + radius_px)));
  for (int y = y0; y <= y1; ++y) {
    const double dy = y - centre.y;
    const double rest = r2 - dy * dy;
    if (rest < 0.0) continue;
    const double half = std::sqrt(rest);
    const int x0 = std::max(0, static_cast<int>(std::ceil(centre.x - half)));
    const int x1 = std::min(free_mask.cols - 1, static_cast<int>(std::floor(centre.x + half)));
    const unsigned char* row = free_mask.ptr<unsigned char>(y);
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - centre.x;
      if (dx * dx + dy * dy <= r2 && row[x] < 128) return false;
    }
  }
  return true;
}

EscapeSearch find_escape(const cv::Mat& free_mask, const EscapeOptions& options, double radius_px) {
  if (free_mask.empty() || free_mask.type() != CV_8U) throw std::invalid_argument("find_escape: expected a CV_8U mask");
  if (options.region != "largest" && options.region != "all") {
    throw std::invalid_argument("escape.region = '" + options.region + "': expected largest or all");
  }
  constexpr double kPi = 3.14159265358979323846;
  const double min_area = kPi * radius_px * radius_px;
  struct Candidate {
    double area;
    cv::Point2d centre;
  };
  std::vector<Candidate> candidates;
  cv::Mat binary;
  cv::threshold(free_mask, binary, 127, 255, cv::THRESH_BINARY);
  if (options.region == "all") {
    const cv::Moments m = cv::moments(binary, true);
    if (m.m00 > 0.0 && m.m00 >= min_area) candidates.push_back({m.m00, {m.m10 / m.m00, m.m01 / m.m00}});
  } else {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    for (int i = 1; i < n; ++i) {
      const double area = stats.at<int>(i, cv::CC_STAT_AREA);
      if (area >= min_area) candidates.push_back({area, {centroids.at<double>(i, 0), centroids.at<double>(i, 1)}});
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.area > b.area; });
  }
  EscapeSearch out;
  out.regions = static_cast<int>(candidates.size());
  for (const auto& c : candidates) {
    if (out.candidates_tried >= options.max_candidates) break;
    ++out.candidates_tried;
    if (options.require_circle_free && !circle_in_free(binary, c.centre, radius_px)) continue;
    out.found = true;
    out.escape_px = c.centre;
    out.region_area_px = c.area;
    break;
  }
  return out;
}

}  // namespace tidewatch::baseline
