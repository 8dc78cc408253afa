#include "tidewatch/surface/colour_growth.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

namespace {

void require(bool ok, const char* field, const std::string& expected) {
  if (!ok) throw std::invalid_argument(std::string("colour growth options: ") + field + " must be " + expected);
}

/// Inside one of the kept boxes other than `self`.
bool in_other_box(const BoxResult& boxes, std::size_t self, int u, int v) {
  for (std::size_t j = 0; j < boxes.boxes.size(); ++j) {
    if (j == self || !boxes.kept[j]) continue;
    const ImageBox& b = boxes.boxes[j];
    if (u >= b.x && u < b.x + b.width && v >= b.y && v < b.y + b.height) return true;
  }
  return false;
}

}  // namespace

void validate(const ColourGrowthOptions& o) {
  require(o.max_growth_widths > 0.0 && o.max_growth_widths <= 100.0, "max_growth_widths", "in (0, 100]");
  require(o.min_column_share > 0.0 && o.min_column_share <= 1.0, "min_column_share", "in (0, 1]");
  require(o.colour_margin > 0.0 && o.colour_margin <= 1.0, "colour_margin", "in (0, 1]");
  require(o.min_contrast >= 0.0, "min_contrast", ">= 0");
}

ColourGrowthResult grow_boxes_by_colour(const std::vector<Obstacle>& obstacles, const MatchedMask& mask,
                                        const LeftImage& left, const ColourGrowthOptions& options, BoxResult& boxes) {
  validate(options);
  if (obstacles.size() != boxes.boxes.size() || boxes.kept.size() != boxes.boxes.size()) {
    throw std::invalid_argument("grow_boxes_by_colour: " + std::to_string(obstacles.size()) + " obstacles but " +
                                std::to_string(boxes.boxes.size()) + " boxes");
  }
  ColourGrowthResult result;
  result.left_px.assign(obstacles.size(), 0);
  result.right_px.assign(obstacles.size(), 0);
  if (!options.enabled || left.image.empty() || left.image.type() != CV_8UC3 || mask.matched.empty()) return result;
  const int cols = mask.matched.cols, rows = mask.matched.rows;
  // Judged against the boxes as they were before this stage, so the order does not matter.
  const BoxResult before = boxes;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (!before.kept[i]) continue;
    const ImageBox& b = before.boxes[i];
    const cv::Rect r = b.pixel_rect() & cv::Rect(0, 0, cols, rows);
    if (r.width <= 0 || r.height < 2) continue;
    const int v0 = r.y + r.height / 2, v1 = r.y + r.height;  // lower half of the box's rows
    const int reach = static_cast<int>(std::ceil(options.max_growth_widths * r.width));
    Eigen::Vector3d object, water;
    if (!mean_point_colour(obstacles[i].member_points, mask.p1, left, static_cast<double>(v0), 256, object)) continue;
    // The water: matched pixels in those rows beside the box, every 2nd, other kept boxes excluded, out to
    // the walk's reach and a box width more (at most kWaterColumns on each side).
    constexpr int kWaterColumns = 64;
    ColourSamples samples;
    for (const int side : {-1, 1}) {
      for (int k = 1; k <= std::min(reach + r.width, kWaterColumns); k += 2) {
        const int u = side < 0 ? r.x - k : r.x + r.width - 1 + k;
        if (u < 0 || u >= cols) break;
        for (int v = v0; v < v1; v += 2) {
          if (mask.matched.at<std::uint8_t>(v, u) && !in_other_box(before, i, u, v)) samples.add(left, u, v);
        }
      }
    }
    if (!samples.median(water)) continue;
    const double contrast = (object - water).norm();
    if (contrast < options.min_contrast) continue;
    const double margin = options.colour_margin * contrast;
    const int needed = std::max(1, static_cast<int>(std::ceil(options.min_column_share * (v1 - v0))));
    // The column joins: enough of its pixels in those rows unmatched and of the obstacle's colour.
    const auto joins = [&](int u) {
      if (u < 0 || u >= cols) return false;
      int count = 0;
      for (int v = v0; v < v1; ++v) {
        if (in_other_box(before, i, u, v)) return false;
        if (mask.matched.at<std::uint8_t>(v, u)) continue;
        Eigen::Vector3d c;
        if (left_pixel(left, u, v, c) && (c - object).norm() < margin) ++count;
      }
      return count >= needed;
    };
    int grow_left = 0, grow_right = 0;
    while (grow_left < reach && joins(r.x - 1 - grow_left)) ++grow_left;
    while (grow_right < reach && joins(r.x + r.width + grow_right)) ++grow_right;
    if (grow_left == 0 && grow_right == 0) continue;
    ImageBox& out = boxes.boxes[i];
    const double right_edge = grow_right > 0 ? r.x + r.width + grow_right : out.x + out.width;
    if (grow_left > 0) out.x = r.x - grow_left;
    out.width = right_edge - out.x;
    result.left_px[i] = grow_left;
    result.right_px[i] = grow_right;
    ++result.grown;
  }
  return result;
}

}  // namespace tidewatch::surface
