#include "tidewatch/surface/box_bridge.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

void validate(const BridgeOptions& o) {
  const auto bad = [](const char* field, double v, const char* range) {
    throw std::invalid_argument(std::string("bridge.") + field + ": expected a number in " + range + ", got " +
                                std::to_string(v));
  };
  if (!(o.max_gap_m > 0.0 && o.max_gap_m <= 100.0)) bad("max_gap_m", o.max_gap_m, "(0, 100]");
  if (!(o.forward_margin_m >= 0.0 && o.forward_margin_m <= 100.0)) bad("forward_margin_m", o.forward_margin_m, "[0, 100]");
  if (!(o.min_row_overlap > 0.0 && o.min_row_overlap <= 1.0)) bad("min_row_overlap", o.min_row_overlap, "(0, 1]");
  if (!(o.max_farther_share >= 0.0 && o.max_farther_share < 1.0)) bad("max_farther_share", o.max_farther_share, "[0, 1)");
  if (!(o.min_occluded_share > 0.0 && o.min_occluded_share <= 1.0))
    bad("min_occluded_share", o.min_occluded_share, "(0, 1]");
  if (!(o.min_occluder_cover > 0.0 && o.min_occluder_cover <= 1.0))
    bad("min_occluder_cover", o.min_occluder_cover, "(0, 1]");
}

BridgeResult bridge_occluded_gaps(const std::vector<Obstacle>& obstacles, const MatchedMask& mask,
                                   double depth_spread_per_m2, double tolerance_m, const BridgeOptions& options,
                                   BoxResult& boxes) {
  validate(options);
  if (boxes.boxes.size() != obstacles.size() || boxes.kept.size() != obstacles.size()) {
    throw std::invalid_argument("bridge_occluded_gaps: one box per obstacle expected");
  }
  BridgeResult result;
  result.joined_into.assign(obstacles.size(), -1);
  result.gap_unmatched.assign(obstacles.size(), 0.0);
  result.gap_farther.assign(obstacles.size(), 0.0);
  result.gap_nearer.assign(obstacles.size(), 0.0);
  if (!options.occluded_gaps || mask.matched.empty() || mask.disparity16.empty() || !(mask.focal_baseline_px_m > 0.0)) {
    return result;
  }
  const double focal_px = mask.p1(0, 0);
  std::vector<std::size_t> by_points(obstacles.size());
  std::iota(by_points.begin(), by_points.end(), 0);
  std::stable_sort(by_points.begin(), by_points.end(), [&](std::size_t a, std::size_t b) {
    return obstacles[a].point_count > obstacles[b].point_count;
  });
  // From the fewest points up; each B looks for an A with more points, most points first.
  for (auto it = by_points.rbegin(); it != by_points.rend(); ++it) {
    const std::size_t bi = *it;
    if (!boxes.kept[bi]) continue;
    const Obstacle& b = obstacles[bi];
    for (const std::size_t ai : by_points) {
      if (ai == bi || !boxes.kept[ai] || obstacles[ai].point_count <= b.point_count) continue;
      const Obstacle& a = obstacles[ai];
      const double m = options.forward_margin_m;
      if (b.min_plane.y() > a.max_plane.y() + 2 * m || a.min_plane.y() > b.max_plane.y() + 2 * m) continue;
      // ... and their nearest points at one depth (a long pier's extent covers a boat beside it).
      const double z = std::max(a.range_m, b.range_m);
      if (std::abs(a.range_m - b.range_m) > m + tolerance_m + 3.0 * z * z * depth_spread_per_m2) continue;
      const ImageBox& ba = boxes.boxes[ai];
      const ImageBox& bb = boxes.boxes[bi];
      const double top = std::max(ba.y, bb.y), bottom = std::min(ba.y + ba.height, bb.y + bb.height);
      if (!(bottom - top >= options.min_row_overlap * std::min(ba.height, bb.height)) || !(bottom - top >= 1.0)) continue;
      // The gap of columns between the two boxes (none when they overlap in the image).
      const double gap_lo = std::min(ba.x + ba.width, bb.x + bb.width), gap_hi = std::max(ba.x, bb.x);
      if (!(gap_hi > gap_lo)) continue;
      const double depth = std::max(0.1, a.min_camera.z());
      if (gap_hi - gap_lo > focal_px * options.max_gap_m / depth) continue;
      const int x0 = static_cast<int>(std::ceil(gap_lo)), x1 = static_cast<int>(std::floor(gap_hi));
      const int y0 = static_cast<int>(std::ceil(top)), y1 = static_cast<int>(std::floor(bottom));
      const cv::Rect gap = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, mask.matched.cols, mask.matched.rows);
      if (gap.area() <= 0 || gap.x < mask.first_column) continue;
      // Matched farther than both far sides: matched, and not nearer than that depth.
      const double far_m = std::max(a.max_camera.z(), b.max_camera.z());
      const double beyond_m = far_m + tolerance_m + 3.0 * far_m * far_m * depth_spread_per_m2;
      BaseWindow window;
      window.rect = gap;
      window.pixels = gap.area();
      const long matched = cv::countNonZero(mask.matched(gap));
      const long farther = matched - nearer_pixels(window, mask, beyond_m);
      const auto area = static_cast<double>(gap.area());
      if (static_cast<double>(farther) > options.max_farther_share * area) continue;
      // Not seen through: something nearer than both in front.
      const double near_z = std::min(a.range_m, b.range_m);
      const double nearer_than_m = near_z - tolerance_m - 3.0 * near_z * near_z * depth_spread_per_m2;
      long nearer = nearer_than_m > 0.0 ? nearer_pixels(window, mask, nearer_than_m) : 0;
      // ... and, with occluder_boxes, the unmatched pixels inside the box of a kept obstacle nearer than
      // both (the plain body of a buoy in front, which the matcher left).
      if (options.occluder_boxes && nearer_than_m > 0.0) {
        // Only obstacles standing between the two: their boxes within the columns the two span (a pier's
        // near end boxed across the whole image is in front of everything).
        const double span_lo = std::min(ba.x, bb.x), span_hi = std::max(ba.x + ba.width, bb.x + bb.width);
        cv::Mat covered(gap.size(), CV_8U, cv::Scalar(0));
        for (std::size_t k = 0; k < obstacles.size(); ++k) {
          if (k == ai || k == bi || !boxes.kept[k] || !(obstacles[k].range_m < nearer_than_m)) continue;
          const ImageBox& occluder = boxes.boxes[k];
          if (occluder.x < span_lo || occluder.x + occluder.width > span_hi) continue;
          const cv::Rect r = occluder.pixel_rect() & gap;
          if (r.area() > 0) covered(r - gap.tl()).setTo(255);
        }
        const long inside = cv::countNonZero(covered);
        const long unmatched_inside = inside > 0 ? cv::countNonZero(covered & (mask.matched(gap) == 0)) : 0;
        // Only where those boxes cover the gap: a gap half water and half buoy is not hidden.
        if (static_cast<double>(inside) >= options.min_occluder_cover * area) nearer += unmatched_inside;
      }
      if (static_cast<double>(nearer) < options.min_occluded_share * area) continue;
      ImageBox& grown = boxes.boxes[ai];
      const double gx0 = std::min(ba.x, bb.x), gy0 = std::min(ba.y, bb.y);
      const double gx1 = std::max(ba.x + ba.width, bb.x + bb.width), gy1 = std::max(ba.y + ba.height, bb.y + bb.height);
      grown = {gx0, gy0, gx1 - gx0, gy1 - gy0};
      boxes.kept[bi] = false;
      result.joined_into[bi] = static_cast<int>(ai);
      result.gap_unmatched[bi] = 1.0 - static_cast<double>(matched) / static_cast<double>(gap.area());
      result.gap_farther[bi] = static_cast<double>(farther) / area;
      result.gap_nearer[bi] = static_cast<double>(nearer) / area;
      ++result.joined;
      break;
    }
  }
  return result;
}

}  // namespace tidewatch::surface
