#include "tidewatch/surface/skirt_test.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

namespace {

void require(bool ok, const char* field, const std::string& expected) {
  if (!ok) throw std::invalid_argument(std::string("skirt options: ") + field + " must be " + expected);
}

double level_under(const Obstacle& o, const WaterLevelResult* water_level) {
  return water_level != nullptr ? water_level->level_at(o.min_plane.y()) : 0.0;
}

/// `o` without the members flagged in `drop` (same order otherwise).
void remove_members(Obstacle& o, const std::vector<char>& drop) {
  std::size_t k = 0;
  for (std::size_t m = 0; m < o.members.size(); ++m) {
    if (drop[m]) continue;
    o.members[k] = o.members[m];
    o.member_points[k] = o.member_points[m];
    ++k;
  }
  o.members.resize(k);
  o.member_points.resize(k);
}

}  // namespace

void validate(const SkirtOptions& o) {
  require(o.min_object_height_m >= 0.0 && o.min_object_height_m <= 100.0, "min_object_height_m", "in [0, 100]");
  require(o.slice_m > 0.0 && o.slice_m <= 10.0, "slice_m", "in (0, 10]");
  require(o.max_skirt_height_m > 0.0 && o.max_skirt_height_m <= 100.0, "max_skirt_height_m", "in (0, 100]");
  require(o.max_height_fraction > 0.0 && o.max_height_fraction <= 1.0, "max_height_fraction", "in (0, 1]");
  require(o.min_skirt_width_m >= 0.0 && o.min_skirt_width_m <= 100.0, "min_skirt_width_m", "in [0, 100]");
  require(o.min_skirt_points >= 1 && o.min_skirt_points <= 10000000, "min_skirt_points", "in [1, 10^7]");
}

SkirtMembers find_skirts(const Obstacle& o, const PlaneFrame& frame, const WaterLevelResult* water_level,
                         const SkirtOptions& options) {
  SkirtMembers skirts;
  if (o.base_hidden || o.members.size() != o.member_points.size() || o.member_points.empty()) {
    return skirts;
  }
  const double level = level_under(o, water_level);
  const double height = o.max_plane.z() - level;
  if (!(height >= options.min_object_height_m)) return skirts;
  const double low = std::min(options.max_skirt_height_m, options.max_height_fraction * height);
  const double x0 = o.min_view.x(), span = o.max_view.x() - o.min_view.x();
  if (!(span > 0.0) || !std::isfinite(span)) return skirts;
  const int n = std::max(1, static_cast<int>(std::ceil(span / options.slice_m)));
  const double cb = std::cos(o.view_bearing_rad), sb = std::sin(o.view_bearing_rad);
  std::vector<int> slice_of(o.member_points.size());
  std::vector<double> top(static_cast<std::size_t>(n), -std::numeric_limits<double>::infinity());
  for (std::size_t m = 0; m < o.member_points.size(); ++m) {
    const Eigen::Vector3d q = frame.to_plane(o.member_points[m].cast<double>());
    const double lateral = view_lateral(q.x(), q.y(), cb, sb);
    const int s = std::clamp(static_cast<int>(std::floor((lateral - x0) / options.slice_m)), 0, n - 1);
    slice_of[m] = s;
    top[static_cast<std::size_t>(s)] = std::max(top[static_cast<std::size_t>(s)], q.z() - level);
  }
  const auto is_low = [&](int s) { return top[static_cast<std::size_t>(s)] <= low; };
  // The low run from each end; none when every slice is low.
  int left_end = 0;
  while (left_end < n && is_low(left_end)) ++left_end;
  if (left_end == n) return skirts;
  int right_start = n;
  while (right_start > 0 && is_low(right_start - 1)) --right_start;
  const int runs[2][2] = {{0, left_end}, {right_start, n}};
  for (int side = 0; side < 2; ++side) {
    const int a = runs[side][0], b = runs[side][1];
    if ((b - a) * options.slice_m < options.min_skirt_width_m || b <= a) continue;
    std::vector<int> members;
    for (std::size_t m = 0; m < slice_of.size(); ++m) {
      if (slice_of[m] >= a && slice_of[m] < b) members.push_back(static_cast<int>(m));
    }
    if (static_cast<int>(members.size()) >= options.min_skirt_points) skirts.side[side] = std::move(members);
  }
  return skirts;
}

void summarise_members(Obstacle& o, const PlaneFrame& frame) {
  const double inf = std::numeric_limits<double>::infinity();
  o.point_count = static_cast<int>(o.member_points.size());
  if (o.member_points.empty()) return;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_camera = Eigen::Vector3d::Constant(inf), max_camera = Eigen::Vector3d::Constant(-inf);
  Eigen::Vector3d min_plane = min_camera, max_plane = max_camera;
  double nearest2 = inf;
  for (const Point3f& pf : o.member_points) {
    const Eigen::Vector3d p = pf.cast<double>();
    sum += p;
    min_camera = min_camera.cwiseMin(p);
    max_camera = max_camera.cwiseMax(p);
    const Eigen::Vector3d q = frame.to_plane(p);
    min_plane = min_plane.cwiseMin(q);
    max_plane = max_plane.cwiseMax(q);
    nearest2 = std::min(nearest2, p.squaredNorm());
  }
  o.centre = sum / o.point_count;
  o.min_camera = min_camera;
  o.max_camera = max_camera;
  o.min_plane = min_plane;
  o.max_plane = max_plane;
  const Eigen::Vector3d c_plane = frame.to_plane(o.centre);
  o.view_bearing_rad = std::atan2(c_plane.x(), c_plane.y());
  const double cb = std::cos(o.view_bearing_rad), sb = std::sin(o.view_bearing_rad);
  Eigen::Vector3d min_view(inf, inf, min_plane.z()), max_view(-inf, -inf, max_plane.z());
  for (const Point3f& pf : o.member_points) {
    grow_view_extents(frame.to_plane(pf.cast<double>()), cb, sb, min_view, max_view);
  }
  o.min_view = min_view;
  o.max_view = max_view;
  o.range_m = std::sqrt(nearest2);
  o.centre_range_m = o.centre.norm();
}

SkirtResult cut_reflected_skirts(std::vector<Obstacle>& obstacles, const SkirtInput& input, const SkirtOptions& options) {
  validate(options);
  SkirtResult result;
  if (!options.enabled || !input.reflections.enabled || input.frame == nullptr || input.left == nullptr ||
      input.left->image.empty() || input.left->image.type() != CV_8UC3) {
    return result;
  }
  const PlaneFrame& frame = *input.frame;
  // The objects' boxes, the objects a skirt may mirror (computed at the first skirt).
  std::vector<ImageBox> boxes;
  std::vector<bool> kept;
  const std::size_t n = obstacles.size();
  for (std::size_t i = 0; i < n; ++i) {
    const SkirtMembers skirts = find_skirts(obstacles[i], frame, input.water_level, options);
    if (skirts.side[0].empty() && skirts.side[1].empty()) continue;
    if (boxes.empty()) {
      boxes.resize(n);
      kept.assign(n, true);
      for (std::size_t j = 0; j < n; ++j) {
        boxes[j] = obstacle_box(obstacles[j], frame, input.p1, input.image_width, input.image_height, input.boxes,
                                input.water_level);
      }
    }
    std::vector<char> drop(obstacles[i].members.size(), 0);
    bool any = false;
    for (const std::vector<int>& side : skirts.side) {
      if (side.empty()) continue;
      ++result.found;
      Obstacle skirt;
      skirt.members.reserve(side.size());
      skirt.member_points.reserve(side.size());
      for (int m : side) {
        skirt.members.push_back(obstacles[i].members[static_cast<std::size_t>(m)]);
        skirt.member_points.push_back(obstacles[i].member_points[static_cast<std::size_t>(m)]);
      }
      summarise_members(skirt, frame);
      const ImageBox box =
          obstacle_box(skirt, frame, input.p1, input.image_width, input.image_height, input.boxes, input.water_level);
      if (!(box.area() > 0.0)) continue;
      // The water beside the skirt on its outer side only: its own object lies on the other.
      const ImageBox& own = boxes[i];
      const WaterSides water =
          box.x + 0.5 * box.width < own.x + 0.5 * own.width ? WaterSides::kLeft : WaterSides::kRight;
      const ReflectionCheck check =
          check_reflection(skirt, box, obstacles, boxes, kept, i, input.p1, *input.left, input.reflections, water);
      if (!check.reflection) continue;
      for (int m : side) drop[static_cast<std::size_t>(m)] = 1;
      any = true;
      ++result.dropped;
    }
    if (!any) continue;
    remove_members(obstacles[i], drop);
    summarise_members(obstacles[i], frame);
  }
  if (result.dropped > 0) {  // the objects stay sorted by range (a skirt may have held the nearest member)
    std::stable_sort(obstacles.begin(), obstacles.end(),
                     [](const Obstacle& a, const Obstacle& b) { return a.range_m < b.range_m; });
  }
  return result;
}

}  // namespace tidewatch::surface
