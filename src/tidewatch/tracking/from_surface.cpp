#include "tidewatch/tracking/from_surface.hpp"

#include <algorithm>
#include <stdexcept>

namespace tidewatch::tracking {

Detection detection_from_obstacle(const surface::Obstacle& o, const surface::ImageBox* box) {
  Detection d;
  d.centre_m = o.centre;
  d.min_m = o.min_camera;
  d.max_m = o.max_camera;
  d.range_m = o.range_m;
  if (box) d.box_px = cv::Rect2d(box->x, box->y, box->width, box->height);
  d.point_depths_m.reserve(o.member_points.size());
  for (const Point3f& p : o.member_points) d.point_depths_m.push_back(p.z());
  return d;
}

std::vector<Detection> detections_from_surface(const surface::DetectionResult& result) {
  std::vector<Detection> out;
  out.reserve(result.obstacles.size());
  for (std::size_t i = 0; i < result.obstacles.size(); ++i) {
    const surface::ImageBox* box = i < result.boxes.boxes.size() ? &result.boxes.boxes[i] : nullptr;
    out.push_back(detection_from_obstacle(result.obstacles[i], box));
  }
  return out;
}

std::optional<double> cloud_median_depth_in_box(const std::vector<Point3f>& points,
                                                const Eigen::Matrix<double, 3, 4>& p1, const cv::Rect2d& box) {
  std::vector<double> z;
  for (const Point3f& p : points) {
    if (!(p.z() > 0.0f)) continue;
    const Eigen::Vector3d h = p1 * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
    if (!(h.z() > 0.0)) continue;
    const double u = h.x() / h.z();
    const double v = h.y() / h.z();
    if (u >= box.x && u < box.x + box.width && v >= box.y && v < box.y + box.height) z.push_back(p.z());
  }
  if (z.empty()) return std::nullopt;
  const std::size_t mid = z.size() / 2;
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(mid), z.end());
  const double upper = z[mid];
  if (z.size() % 2 == 1) return upper;
  const double lower = *std::max_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

}  // namespace tidewatch::tracking
