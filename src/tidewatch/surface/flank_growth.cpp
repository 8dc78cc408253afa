#include "tidewatch/surface/flank_growth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

void validate(const FlankOptions& o) {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  validate(o.clearance, "flanks");
  if (!in(o.min_column_share, 1e-9, 1.0))
    throw std::invalid_argument("flanks.min_column_share must be in (0, 1], got " + std::to_string(o.min_column_share));
  if (o.max_gap_columns < 0 || o.max_gap_columns > 1000)
    throw std::invalid_argument("flanks.max_gap_columns must be in [0, 1000], got " + std::to_string(o.max_gap_columns));
  if (!in(o.fattening_blocks, 0.0, 0.5))
    throw std::invalid_argument("flanks.fattening_blocks must be in [0, 0.5], got " + std::to_string(o.fattening_blocks));
  if (!in(o.max_growth_m, 0.0, 50.0))
    throw std::invalid_argument("flanks.max_growth_m must be in [0, 50] m, got " + std::to_string(o.max_growth_m));
}

int grow_flanks(std::vector<Obstacle>& obstacles, const PlaneFrame& frame, const FlankInput& input,
                const FlankOptions& options, const BoxOptions& boxes) {
  validate(options);
  if (!options.enabled || input.mask == nullptr) return 0;
  const MatchedMask& mask = *input.mask;
  if (mask.disparity16.empty() || !(mask.focal_baseline_px_m > 0.0) || !(options.max_growth_m > 0.0)) return 0;
  const int width = mask.disparity16.cols, height = mask.disparity16.rows;
  const double fx = mask.p1(0, 0), fy = mask.p1(1, 1), cx = mask.p1(0, 2), cy = mask.p1(1, 2);
  const double fb16 = 16.0 * mask.focal_baseline_px_m;
  const Eigen::Matrix3f rot = frame.rotation.cast<float>();
  const Eigen::Vector3f origin = frame.origin.cast<float>();
  int grown = 0;
  std::vector<cv::Rect> nearer;
  for (Obstacle& o : obstacles) {
    const ImageBox box = obstacle_box(o, frame, mask.p1, width, height, boxes, input.water_level);
    const cv::Rect rect = box.area() > 0.0 ? box.pixel_rect() : cv::Rect();
    if (rect.area() <= 0) {
      nearer.push_back(rect);
      continue;
    }
    const double range = std::max(0.5, o.min_plane.y());
    const double dz = input.depth_spread_per_m2 * range * range;
    const double forward_lo = o.min_plane.y() - input.forward_tolerance_m - 3.0 * dz;
    const double forward_hi = o.max_plane.y() + input.forward_tolerance_m + 3.0 * dz;
    const double rise = options.clearance.clearance_m(range, input.height_spread_per_m);
    const double top = o.max_plane.z() + rise;
    const int need = std::max(2, static_cast<int>(std::ceil(options.min_column_share * rect.height)));
    const int max_walk = static_cast<int>(std::min<double>(width, fx * options.max_growth_m / range));
    const Eigen::Matrix3d to_view = view_from_plane(o.view_bearing_rad);
    double lat_lo = o.min_plane.x(), lat_hi = o.max_plane.x();
    double view_lo = o.min_view.x(), view_hi = o.max_view.x();
    bool grew = false;
    struct Column {
      int walked;
      double lat_lo, lat_hi, view_lo, view_hi;
    };
    std::vector<Column> columns;
    for (const int step : {-1, 1}) {
      int gap = 0;
      columns.clear();
      const int start = step < 0 ? rect.x - 1 : rect.x + rect.width;
      for (int u = start, walked = 0; walked < max_walk && u >= mask.first_column && u < width; u += step, ++walked) {
        bool blocked = false;
        for (const cv::Rect& r : nearer)
          if (u >= r.x && u < r.x + r.width && r.y < rect.y + rect.height && rect.y < r.y + r.height) blocked = true;
        if (blocked) break;
        int hits = 0;
        Column c{walked, lat_lo, lat_hi, view_lo, view_hi};
        for (int v = rect.y; v < rect.y + rect.height; ++v) {
          const short d16 = mask.disparity16.at<short>(v, u);
          if (d16 <= 0 || mask.matched.at<std::uint8_t>(v, u) == 0) continue;
          const double z = fb16 / d16;
          const Eigen::Vector3f p(static_cast<float>((u - cx) * z / fx), static_cast<float>((v - cy) * z / fy),
                                  static_cast<float>(z));
          const Eigen::Vector3f q = rot * (p - origin);
          if (q.y() < forward_lo || q.y() > forward_hi) continue;
          const double level = input.water_level != nullptr ? input.water_level->level_at(q.y()) : 0.0;
          if (q.z() < level + rise || q.z() > top || input.cut.keeps(q.y(), q.z())) continue;
          ++hits;
          const Eigen::Vector3d qv = to_view * q.cast<double>();
          c.lat_lo = std::min<double>(c.lat_lo, q.x());
          c.lat_hi = std::max<double>(c.lat_hi, q.x());
          c.view_lo = std::min(c.view_lo, qv.x());
          c.view_hi = std::max(c.view_hi, qv.x());
        }
        if (hits >= need) {
          gap = 0;
          columns.push_back(c);
        } else if (++gap > options.max_gap_columns) {
          break;
        }
      }
      // The matcher's window puts the obstacle's disparity on up to half a window of what lies beside it
      // (foreground fattening): the side is taken fattening_px inside the last flank column.
      if (columns.empty()) continue;
      const int last = columns.back().walked - input.fattening_px;
      const Column* side = nullptr;
      for (const Column& c : columns)
        if (c.walked <= last) side = &c;
      if (side == nullptr) continue;
      grew = true;
      if (step < 0) {
        lat_lo = std::min(lat_lo, side->lat_lo), view_lo = std::min(view_lo, side->view_lo);
      } else {
        lat_hi = std::max(lat_hi, side->lat_hi), view_hi = std::max(view_hi, side->view_hi);
      }
    }
    if (grew) {
      ++grown;
      o.min_plane.x() = lat_lo, o.max_plane.x() = lat_hi;
      o.min_view.x() = view_lo, o.max_view.x() = view_hi;
    }
    const ImageBox after = obstacle_box(o, frame, mask.p1, width, height, boxes, input.water_level);
    nearer.push_back(after.area() > 0.0 ? after.pixel_rect() : cv::Rect());
  }
  return grown;
}

}  // namespace tidewatch::surface
