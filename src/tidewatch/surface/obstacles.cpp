#include "tidewatch/surface/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

FloodFillResult flood_fill(const std::vector<std::uint8_t>& mask, const std::array<int, 3>& dims, int connectivity) {
  if (connectivity != 6 && connectivity != 26) {
    throw std::invalid_argument("flood_fill: connectivity must be 6 or 26, got " + std::to_string(connectivity));
  }
  const long nx = dims[0], ny = dims[1], nz = dims[2];
  const long cells = nx * ny * nz;
  if (static_cast<long>(mask.size()) != cells) throw std::invalid_argument("flood_fill: mask size != dims");
  FloodFillResult result;
  result.labels.assign(static_cast<std::size_t>(cells), 0);
  std::vector<long> stack;
  for (long seed = 0; seed < cells; ++seed) {
    if (!mask[static_cast<std::size_t>(seed)] || result.labels[static_cast<std::size_t>(seed)]) continue;
    const auto label = static_cast<std::uint32_t>(++result.count);
    result.labels[static_cast<std::size_t>(seed)] = label;
    stack.clear();
    stack.push_back(seed);
    while (!stack.empty()) {
      const long c = stack.back();
      stack.pop_back();
      const long x = c % nx, y = (c / nx) % ny, z = c / (nx * ny);
      for (int dz = -1; dz <= 1; ++dz) {
        const long zz = z + dz;
        if (zz < 0 || zz >= nz) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const long yy = y + dy;
          if (yy < 0 || yy >= ny) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int manhattan = std::abs(dx) + std::abs(dy) + std::abs(dz);
            if (manhattan == 0 || (connectivity == 6 && manhattan != 1)) continue;
            const long xx = x + dx;
            if (xx < 0 || xx >= nx) continue;
            const long n = (zz * ny + yy) * nx + xx;
            const auto un = static_cast<std::size_t>(n);
            if (mask[un] && !result.labels[un]) {
              result.labels[un] = label;
              stack.push_back(n);
            }
          }
        }
      }
    }
  }
  return result;
}

std::array<Eigen::Vector3d, 8> cuboid_corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                              const PlaneFrame& frame) {
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d q((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    corners[static_cast<std::size_t>(i)] = frame.to_camera(q);
  }
  return corners;
}

namespace {
// Plane frame -> view frame of bearing b (forward axis along the bearing).
Eigen::Matrix3d view_from_plane(double b) {
  Eigen::Matrix3d r;
  r << std::cos(b), -std::sin(b), 0, std::sin(b), std::cos(b), 0, 0, 0, 1;
  return r;
}
}  // namespace

std::array<Eigen::Vector3d, 8> Obstacle::view_cuboid_corners(const PlaneFrame& frame, const Eigen::Vector3d& lo,
                                                             const Eigen::Vector3d& hi) const {
  const Eigen::Matrix3d plane_from_view = view_from_plane(view_bearing_rad).transpose();
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d v((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    corners[static_cast<std::size_t>(i)] = frame.to_camera(plane_from_view * v);
  }
  return corners;
}

ObstacleResult extract_obstacles(const std::vector<Point3f>& points, const VoxelGrid& grid,
                                 const DensityResult& density, const PlaneFrame& frame,
                                 const ObstacleOptions& options) {
  if (options.min_points < 1) throw std::invalid_argument("obstacle options: min_points must be >= 1");
  if (grid.point_cell.size() != points.size()) {
    throw std::invalid_argument("extract_obstacles: the grid was not built from these points");
  }
  ObstacleResult result;
  const FloodFillResult ff = flood_fill(density.mask, grid.dims, options.connectivity);
  result.components = ff.count;
  if (ff.count == 0) return result;
  std::vector<Obstacle> objects(static_cast<std::size_t>(ff.count));
  std::vector<int> cells_per(static_cast<std::size_t>(ff.count), 0);
  for (std::uint32_t l : ff.labels) {
    if (l) ++cells_per[l - 1];
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::int32_t c = grid.point_cell[i];
    if (c < 0) continue;
    const std::uint32_t l = ff.labels[static_cast<std::size_t>(c)];
    if (l) objects[l - 1].members.push_back(static_cast<int>(i));
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < objects.size(); ++k) {
    Obstacle& o = objects[k];
    o.voxels = cells_per[k];
    o.point_count = static_cast<int>(o.members.size());
    if (o.point_count < options.min_points) continue;
    o.member_points.reserve(o.members.size());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    o.min_camera = o.min_plane = Eigen::Vector3d::Constant(inf);
    o.max_camera = o.max_plane = Eigen::Vector3d::Constant(-inf);
    double nearest2 = inf;
    for (int idx : o.members) {
      const Point3f& pf = points[static_cast<std::size_t>(idx)];
      o.member_points.push_back(pf);
      const Eigen::Vector3d p = pf.cast<double>();
      const Eigen::Vector3d q = frame.to_plane(p);
      sum += p;
      o.min_camera = o.min_camera.cwiseMin(p);
      o.max_camera = o.max_camera.cwiseMax(p);
      o.min_plane = o.min_plane.cwiseMin(q);
      o.max_plane = o.max_plane.cwiseMax(q);
      nearest2 = std::min(nearest2, p.squaredNorm());
    }
    o.centre = sum / o.point_count;
    const Eigen::Vector3d c_plane = frame.to_plane(o.centre);
    o.view_bearing_rad = std::atan2(c_plane.x(), c_plane.y());
    const Eigen::Matrix3d to_view = view_from_plane(o.view_bearing_rad);
    o.min_view = Eigen::Vector3d::Constant(inf);
    o.max_view = Eigen::Vector3d::Constant(-inf);
    for (int idx : o.members) {
      const Eigen::Vector3d v = to_view * frame.to_plane(points[static_cast<std::size_t>(idx)].cast<double>());
      o.min_view = o.min_view.cwiseMin(v);
      o.max_view = o.max_view.cwiseMax(v);
    }
    o.range_m = std::sqrt(nearest2);
    o.centre_range_m = o.centre.norm();
    result.obstacles.push_back(std::move(o));
  }
  std::stable_sort(result.obstacles.begin(), result.obstacles.end(),
                   [](const Obstacle& a, const Obstacle& b) { return a.range_m < b.range_m; });
  return result;
}

}  // namespace tidewatch::surface
