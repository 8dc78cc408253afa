#pragma once
// A right-handed frame aligned with the water plane, used to voxelise the cloud (Algorithm 1 step 8).
//
// Axes: lateral (camera x projected onto the plane), forward (camera z projected onto the plane),
// up (the plane normal). Origin: the camera's foot point on the water, -d n. In this frame a
// point's third coordinate is its height above the water.
#include <Eigen/Core>

namespace tidewatch::surface {

struct PlaneFrame {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< rows: lateral, forward, up (camera -> plane)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();         ///< camera-frame foot point of the camera

  /// Camera frame -> plane frame (lateral, forward, height).
  Eigen::Vector3d to_plane(const Eigen::Vector3d& x) const { return rotation * (x - origin); }
  /// Plane frame -> camera frame.
  Eigen::Vector3d to_camera(const Eigen::Vector3d& q) const { return rotation.transpose() * q + origin; }
};

/// Builds the frame of a plane (n, d) with n unit and pointing up (see water_plane.hpp).
/// Throws std::invalid_argument when n is not unit or is parallel to the optical axis.
PlaneFrame make_plane_frame(const Eigen::Vector4d& plane);

}  // namespace tidewatch::surface
