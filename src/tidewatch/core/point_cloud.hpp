#pragma once
// The point cloud type shared by the readers and the surface stages: camera-frame points in metres.
//
// Camera frame (OpenCV convention): x right, y down, z forward along the optical axis.
// Any source is accepted (stereo, LIDAR files); stages never assume where the points came from.
#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace tidewatch {

using Point3f = Eigen::Vector3f;

struct PointCloud {
  std::vector<Point3f> points;   ///< camera frame, metres; finite (readers drop NaN/inf)
  std::vector<float> intensity;  ///< optional, empty or one value per point (KITTI, PCD/PLY "intensity")

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_intensity() const { return !intensity.empty() && intensity.size() == points.size(); }
};

}  // namespace tidewatch
