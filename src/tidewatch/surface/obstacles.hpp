#pragma once
// Objects from the thresholded density grid (Algorithm 1 steps 10-11: FloodFill, MeanMinMax).
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/surface/point_cloud.hpp"

namespace tidewatch::surface {

/// Labels of the 3D flood fill: labels[i] = 0 for unmarked cells, 1..count for the connected components
/// of mask, numbered in the order of their first cell in memory order (x fastest, then y, then z).
struct FloodFillResult {
  std::vector<std::uint32_t> labels;
  int count = 0;
};

/// Connected components of `mask` (1 = marked) with 6 (faces) or 26 (faces, edges, corners) connectivity.
/// Throws std::invalid_argument for another connectivity or a size mismatch.
FloodFillResult flood_fill(const std::vector<std::uint8_t>& mask, const std::array<int, 3>& dims, int connectivity);

struct ObstacleOptions {
  int connectivity = 26;  ///< flood-fill neighbourhood: 6 or 26
  int min_points = 10;    ///< objects with fewer member points are dropped, [1, 10^7]
};

/// The 8 corners of the plane-frame box [lo, hi] in the camera frame; corner i takes hi on axis a when
/// bit a of i is set.
std::array<Eigen::Vector3d, 8> cuboid_corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                              const PlaneFrame& frame);

/// One obstacle (the paper's MeanMinMax output).
struct Obstacle {
  std::vector<int> members;               ///< indices into the above-water cloud given to extract_obstacles
  std::vector<Point3f> member_points;     ///< their camera-frame coordinates (for the depth fingerprint)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();       ///< mean of the members, camera frame, m
  Eigen::Vector3d min_camera = Eigen::Vector3d::Zero();   ///< per-axis min/max, camera frame, m
  Eigen::Vector3d max_camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_plane = Eigen::Vector3d::Zero();    ///< per-axis min/max in the plane frame
  Eigen::Vector3d max_plane = Eigen::Vector3d::Zero();    ///<   (lateral, forward, height), m
  /// The cuboid used for the image box: extents in the plane frame turned about the up axis by
  /// view_bearing_rad (the bearing of the centre, atan2(lateral, forward)), so that its forward axis is
  /// the viewing direction. Stereo depth noise stretches an obstacle along the viewing ray; in this frame
  /// the stretch stays in the forward extent instead of widening the lateral one.
  double view_bearing_rad = 0.0;
  Eigen::Vector3d min_view = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_view = Eigen::Vector3d::Zero();
  int point_count = 0;
  double range_m = 0.0;         ///< distance from the camera to the nearest member point
  double centre_range_m = 0.0;  ///< distance from the camera to the centre
  int voxels = 0;               ///< marked cells of the object

  /// The 8 corners of the view-frame cuboid [lo, hi] (see min_view), in the camera frame.
  std::array<Eigen::Vector3d, 8> view_cuboid_corners(const PlaneFrame& frame, const Eigen::Vector3d& lo,
                                                     const Eigen::Vector3d& hi) const;
  std::array<Eigen::Vector3d, 8> view_cuboid_corners(const PlaneFrame& frame) const {
    return view_cuboid_corners(frame, min_view, max_view);
  }
};

struct ObstacleResult {
  std::vector<Obstacle> obstacles;  ///< sorted by range_m ascending
  int components = 0;               ///< flood-fill components before min_points
};

/// Groups the above-water points by the flood-fill label of their cell and computes per-object statistics.
/// `points` and `grid.point_cell` must correspond (the points voxelised into `grid`).
ObstacleResult extract_obstacles(const std::vector<Point3f>& points, const VoxelGrid& grid,
                                 const DensityResult& density, const PlaneFrame& frame,
                                 const ObstacleOptions& options);

}  // namespace tidewatch::surface
