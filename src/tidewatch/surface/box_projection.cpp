#include "tidewatch/surface/box_projection.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

std::vector<cv::Rect2d> BoxResult::kept_rects() const {
  std::vector<cv::Rect2d> out;
  for (std::size_t i = 0; i < boxes.size() && i < kept.size(); ++i) {
    if (kept[i]) out.emplace_back(boxes[i].x, boxes[i].y, boxes[i].width, boxes[i].height);
  }
  return out;
}

ImageBox project_cuboid(const std::array<Eigen::Vector3d, 8>& corners, const Eigen::Matrix<double, 3, 4>& p1,
                        int image_width, int image_height, double min_depth_m) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& c : corners) {
    Eigen::Vector3d p = c;
    if (p.z() < min_depth_m) p.z() = min_depth_m;
    const Eigen::Vector3d h = p1 * p.homogeneous();
    const double u = h.x() / h.z(), v = h.y() / h.z();
    x0 = std::min(x0, u);
    y0 = std::min(y0, v);
    x1 = std::max(x1, u);
    y1 = std::max(y1, v);
  }
  ImageBox b;
  x0 = std::clamp(x0, 0.0, static_cast<double>(image_width));
  x1 = std::clamp(x1, 0.0, static_cast<double>(image_width));
  y0 = std::clamp(y0, 0.0, static_cast<double>(image_height));
  y1 = std::clamp(y1, 0.0, static_cast<double>(image_height));
  b.x = x0;
  b.y = y0;
  b.width = std::max(0.0, x1 - x0);
  b.height = std::max(0.0, y1 - y0);
  return b;
}

Footprint obstacle_footprint(const Obstacle& obstacle, const PlaneFrame& frame, double percentile) {
  Footprint f;
  f.lo = obstacle.min_plane.head<2>();
  f.hi = obstacle.max_plane.head<2>();
  const std::size_t n = obstacle.member_points.size();
  if (percentile <= 0.0 || n == 0) return f;
  constexpr std::size_t kMaxSamples = 512;
  const std::size_t step = (n + kMaxSamples - 1) / kMaxSamples;
  std::vector<double> lateral, forward;
  for (std::size_t i = 0; i < n; i += step) {
    const Eigen::Vector3d q = frame.to_plane(obstacle.member_points[i].cast<double>());
    lateral.push_back(q.x());
    forward.push_back(q.y());
  }
  const std::size_t m = lateral.size();
  const auto lo_rank = static_cast<std::size_t>(std::floor(percentile / 100.0 * static_cast<double>(m - 1)));
  const std::size_t hi_rank = m - 1 - lo_rank;
  const auto at = [](std::vector<double>& v, std::size_t rank) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
    return v[rank];
  };
  f.lo = Eigen::Vector2d(at(lateral, lo_rank), at(forward, lo_rank));
  f.hi = Eigen::Vector2d(at(lateral, hi_rank), at(forward, hi_rank));
  return f;
}

namespace {

/// The plane-frame footprints (lateral x forward) of two obstacles, each grown by margin_m, intersect;
/// always true for a negative margin (image-only filter).
bool footprints_meet(const Footprint& a, const Footprint& b, double margin_m) {
  if (margin_m < 0.0) return true;
  return a.lo.x() - margin_m <= b.hi.x() + margin_m && b.lo.x() - margin_m <= a.hi.x() + margin_m &&
         a.lo.y() - margin_m <= b.hi.y() + margin_m && b.lo.y() - margin_m <= a.hi.y() + margin_m;
}

}  // namespace

double highest_member_row(const Obstacle& obstacle, const Eigen::Matrix<double, 3, 4>& p1) {
  // Only the row is needed: v = (P1 row 1 . p) / (P1 row 2 . p), in float (the members are float).
  const Eigen::Vector4f r1 = p1.row(1).transpose().cast<float>(), r2 = p1.row(2).transpose().cast<float>();
  float top = std::numeric_limits<float>::infinity();
  for (const Point3f& p : obstacle.member_points) {
    const float w = r2.head<3>().dot(p) + r2.w();
    if (!(w > 0.0f)) continue;
    top = std::min(top, (r1.head<3>().dot(p) + r1.w()) / w);
  }
  return static_cast<double>(top);
}

ImageBox obstacle_box(const Obstacle& obstacle, const PlaneFrame& frame, const Eigen::Matrix<double, 3, 4>& p1,
                      int image_width, int image_height, const BoxOptions& options,
                      const WaterLevelResult* water_level) {
  Eigen::Vector3d lo = obstacle.min_view;
  if (options.extend_to_water) {
    const double level = options.bottom_at_water_level && water_level != nullptr
                             ? water_level->level_at(obstacle.min_plane.y())
                             : 0.0;
    lo.z() = obstacle.base_hidden ? level : std::min(level, lo.z());
  }
  ImageBox b = project_cuboid(obstacle.view_cuboid_corners(frame, lo, obstacle.max_view), p1, image_width, image_height,
                              options.min_depth_m);
  if (options.top_from_members && b.area() > 0.0) {
    const double top = highest_member_row(obstacle, p1);
    if (top > b.y && top < b.y + b.height) {
      b.height -= top - b.y;
      b.y = top;
    }
  }
  return b;
}

BoxResult project_obstacles(const std::vector<Obstacle>& obstacles, const PlaneFrame& frame,
                            const Eigen::Matrix<double, 3, 4>& p1, int image_width, int image_height,
                            const BoxOptions& options, const WaterLevelResult* water_level) {
  if (!(options.max_overlap_fraction > 0.0 && options.max_overlap_fraction <= 1.0)) {
    throw std::invalid_argument("box options: max_overlap_fraction must be in (0, 1]");
  }
  if (!(options.footprint_percentile >= 0.0 && options.footprint_percentile < 50.0)) {
    throw std::invalid_argument("box options: footprint_percentile must be in [0, 50)");
  }
  if (image_width <= 0 || image_height <= 0) throw std::invalid_argument("project_obstacles: empty image size");
  BoxResult result;
  result.boxes.reserve(obstacles.size());
  for (const Obstacle& o : obstacles) {
    result.boxes.push_back(obstacle_box(o, frame, p1, image_width, image_height, options, water_level));
  }
  result.kept.assign(obstacles.size(), true);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (result.boxes[i].area() < options.min_area_px2 || result.boxes[i].area() <= 0.0) {
      result.kept[i] = false;
      ++result.dropped_small;
    }
  }
  std::vector<Footprint> footprints;
  footprints.reserve(obstacles.size());
  for (const Obstacle& o : obstacles) footprints.push_back(obstacle_footprint(o, frame, options.footprint_percentile));
  std::vector<std::size_t> order(obstacles.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return obstacles[a].point_count > obstacles[b].point_count;
  });
  std::vector<std::size_t> kept_so_far;
  for (std::size_t i : order) {
    if (!result.kept[i]) continue;
    const ImageBox& b = result.boxes[i];
    bool covered = false;
    for (std::size_t j : kept_so_far) {
      const ImageBox& k = result.boxes[j];
      const double inter = b.intersection_area(k);
      if (inter > 0 && inter >= options.max_overlap_fraction * b.area() &&
          footprints_meet(footprints[i], footprints[j], options.overlap_3d_margin_m)) {
        covered = true;
        break;
      }
    }
    if (covered) {
      result.kept[i] = false;
      ++result.dropped_overlap;
    } else {
      kept_so_far.push_back(i);
    }
  }
  return result;
}

int drop_wave_crests(const std::vector<Obstacle>& obstacles, double epsilon_m, const BoxOptions& options,
                     BoxResult& boxes) {
  if (!(options.crest_min_aspect >= 0.0)) {
    throw std::invalid_argument("box options: crest_min_aspect must be >= 0");
  }
  if (boxes.boxes.size() != obstacles.size() || boxes.kept.size() != obstacles.size()) {
    throw std::invalid_argument("drop_wave_crests: " + std::to_string(obstacles.size()) + " obstacles but " +
                                std::to_string(boxes.boxes.size()) + " boxes");
  }
  if (options.crest_min_aspect <= 0.0) return 0;
  int dropped = 0;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const ImageBox& b = boxes.boxes[i];
    if (!boxes.kept[i] || !(obstacles[i].max_plane.z() < epsilon_m)) continue;
    if (b.width > options.crest_min_aspect * b.height) {
      boxes.kept[i] = false;
      ++dropped;
    }
  }
  boxes.dropped_crest += dropped;
  return dropped;
}

}  // namespace tidewatch::surface
