#pragma once
// The tracker's input: one obstacle detected in one stereo frame (paper 002, section 3.2 output).
//
// Coordinates are the left camera's (OpenCV convention): X right, Y down, Z forward along the optical
// axis, metres. The ground plane of the tracker is (X, Z). An adapter from the stereo detector's
// obstacle type fills these fields one to one; `point_depths_m` are the Z values of its member points.
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

namespace tidewatch::tracking {

struct Detection {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  ///< obstacle centre (a_c of Eq. 1)
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();     ///< axis-aligned cuboid, lower corner
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();     ///< axis-aligned cuboid, upper corner
  double range_m = 0.0;                                ///< distance from the vessel (detector's definition)
  cv::Rect2d box_px;                                   ///< cuboid projected into the left image
  std::vector<float> point_depths_m;                   ///< Z of the member points, as seen from the vessel
};

}  // namespace tidewatch::tracking
