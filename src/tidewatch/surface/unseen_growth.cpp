#include "tidewatch/surface/unseen_growth.hpp"

#include <algorithm>
#include <cmath>

namespace tidewatch::surface {

namespace {
/// The image rectangle of an obstacle's box as project_obstacles computes it (pixels, rounded outwards).
cv::Rect image_rect(const Obstacle& o, const PlaneFrame& frame, const MatchedMask& mask, const BoxOptions& boxes,
                    const WaterLevelResult* water_level) {
  const ImageBox b = obstacle_box(o, frame, mask.p1, mask.matched.cols, mask.matched.rows, boxes, water_level);
  if (!(b.area() > 0.0)) return {};
  return b.pixel_rect();
}
}  // namespace

int grow_unseen_bodies(std::vector<Obstacle>& obstacles, const PlaneFrame& frame, const MatchedMask& mask,
                       double max_growth_m, const BoxOptions& boxes, const WaterLevelResult* water_level) {
  if (!(max_growth_m > 0.0) || mask.matched.empty()) return 0;
  int widened = 0;
  std::vector<cv::Rect> nearer;
  for (Obstacle& o : obstacles) {
    if (o.base_unseen && o.unseen_window_px.area() > 0) {
      BaseWindow window;
      window.rect = o.unseen_window_px;
      const double near_m = std::max(0.5, o.min_plane.y());
      const double max_walk_px = std::min(1e6, mask.p1(0, 0) * max_growth_m / near_m);
      const auto [left, right] = unmatched_span(window, mask, static_cast<int>(max_walk_px), nearer);
      const double v = window.rect.y + window.rect.height - 1;
      const Eigen::Matrix3d to_view = view_from_plane(o.view_bearing_rad);
      bool grew = false;
      for (const int u : {left, right - 1}) {
        // The side on the pixel's ray: in the plane frame at the near side's forward distance (the
        // extents), and in the view frame at the cuboid's near face (the box: a side taken at the plane's
        // forward distance would sit in front of that face, off the bearing, and raise the box's top).
        const PixelRay ray = pixel_ray(u, v, frame, mask.p1);
        const Eigen::Vector3d origin_v = to_view * ray.origin, dir_v = to_view * ray.direction;
        if (!(ray.direction.y() > 1e-9) || !(dir_v.y() > 1e-9)) continue;
        const double lateral = ray.origin.x() + ray.direction.x() * (o.min_plane.y() - ray.origin.y()) / ray.direction.y();
        const double lateral_v = origin_v.x() + dir_v.x() * (o.min_view.y() - origin_v.y()) / dir_v.y();
        const double lo = o.min_plane.x() - max_growth_m, hi = o.max_plane.x() + max_growth_m;
        if (!(lateral < o.min_plane.x() || lateral > o.max_plane.x()) || !std::isfinite(lateral_v)) continue;
        grew = true;
        o.min_plane.x() = std::max(lo, std::min(o.min_plane.x(), lateral));
        o.max_plane.x() = std::min(hi, std::max(o.max_plane.x(), lateral));
        const double lo_v = o.min_view.x() - max_growth_m, hi_v = o.max_view.x() + max_growth_m;
        o.min_view.x() = std::max(lo_v, std::min(o.min_view.x(), lateral_v));
        o.max_view.x() = std::min(hi_v, std::max(o.max_view.x(), lateral_v));
      }
      widened += grew ? 1 : 0;
    }
    nearer.push_back(image_rect(o, frame, mask, boxes, water_level));
  }
  return widened;
}

}  // namespace tidewatch::surface
