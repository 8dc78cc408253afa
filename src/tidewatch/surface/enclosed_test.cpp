#include "tidewatch/surface/enclosed_test.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

void validate(const EnclosedOptions& o) {
  const auto bad = [](const char* field, double v, const char* range) {
    throw std::invalid_argument(std::string("enclosed.") + field + ": expected a number in " + range + ", got " +
                                std::to_string(v));
  };
  if (!(o.min_cover > 0.0 && o.min_cover <= 1.0)) bad("min_cover", o.min_cover, "(0, 1]");
  if (o.ring_px < 1 || o.ring_px > 1000) bad("ring_px", o.ring_px, "[1, 1000]");
  if (!(o.min_ring_matched >= 0.0 && o.min_ring_matched <= 1.0)) bad("min_ring_matched", o.min_ring_matched, "[0, 1]");
  if (!(o.min_nearer_share > 0.0 && o.min_nearer_share <= 1.0)) bad("min_nearer_share", o.min_nearer_share, "(0, 1]");
}

namespace {

/// The share of b's area inside a.
double covered_share(const ImageBox& b, const ImageBox& a) { return b.area() > 0 ? b.intersection_area(a) / b.area() : 0.0; }

}  // namespace

EnclosedResult drop_enclosed_fragments(const std::vector<Obstacle>& obstacles, const MatchedMask& mask,
                                       double depth_spread_per_m2, double tolerance_m, const EnclosedOptions& options,
                                       BoxResult& boxes) {
  validate(options);
  if (boxes.boxes.size() != obstacles.size() || boxes.kept.size() != obstacles.size()) {
    throw std::invalid_argument("drop_enclosed_fragments: one box per obstacle expected");
  }
  EnclosedResult result;
  result.checks.resize(obstacles.size());
  if (!options.enabled || mask.matched.empty() || mask.disparity16.empty() || !(mask.focal_baseline_px_m > 0.0)) {
    return result;
  }
  const cv::Size image = mask.matched.size();
  // Decided on the kept boxes as they were before this test (dropping one cannot change another's reading).
  const std::vector<bool> kept_before = boxes.kept;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (!kept_before[i]) continue;
    const Obstacle& b = obstacles[i];
    int enclosing = -1;
    for (std::size_t j = 0; j < obstacles.size(); ++j) {
      if (j == i || !kept_before[j]) continue;
      const Obstacle& a = obstacles[j];
      if (a.point_count > b.point_count && a.range_m < b.range_m &&
          covered_share(boxes.boxes[i], boxes.boxes[j]) >= options.min_cover) {
        enclosing = static_cast<int>(j);
        break;
      }
    }
    if (enclosing < 0) continue;
    EnclosedCheck& c = result.checks[i];
    c.checked = true;
    c.enclosing = enclosing;
    const cv::Rect inner = boxes.boxes[i].pixel_rect() & cv::Rect(0, 0, image.width, image.height);
    const int r = options.ring_px;
    const cv::Rect outer = cv::Rect(inner.x - r, inner.y - r, inner.width + 2 * r, inner.height + 2 * r) &
                           cv::Rect(0, 0, image.width, image.height);
    const double depth = b.min_camera.z();
    const double margin = tolerance_m + 3.0 * depth * depth * depth_spread_per_m2;
    const auto window = [](const cv::Rect& rect) {
      BaseWindow w;
      w.rect = rect;
      w.pixels = rect.area();
      return w;
    };
    const auto matched_in = [&](const cv::Rect& rect) { return rect.area() > 0 ? cv::countNonZero(mask.matched(rect)) : 0; };
    c.ring_pixels = static_cast<long>(outer.area()) - inner.area();
    c.ring_matched = matched_in(outer) - matched_in(inner);
    c.ring_nearer = depth - margin > 0.0
                        ? nearer_pixels(window(outer), mask, depth - margin) - nearer_pixels(window(inner), mask, depth - margin)
                        : 0;
    c.dropped = c.ring_pixels > 0 &&
                static_cast<double>(c.ring_matched) >= options.min_ring_matched * static_cast<double>(c.ring_pixels) &&
                c.ring_matched > 0 &&
                static_cast<double>(c.ring_nearer) >= options.min_nearer_share * static_cast<double>(c.ring_matched);
    if (c.dropped) {
      boxes.kept[i] = false;
      ++result.dropped;
    }
  }
  return result;
}

}  // namespace tidewatch::surface
