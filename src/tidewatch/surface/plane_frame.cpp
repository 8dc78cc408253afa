#include "tidewatch/surface/plane_frame.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace tidewatch::surface {

PlaneFrame make_plane_frame(const Eigen::Vector4d& plane) {
  const Eigen::Vector3d n = plane.head<3>();
  if (!plane.allFinite() || std::abs(n.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument("make_plane_frame: plane normal must be a finite unit vector");
  }
  // Forward: the optical axis projected onto the plane; if the camera looks straight down, use -y.
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ() - n * n.z();
  if (forward.norm() < 1e-3) forward = -Eigen::Vector3d::UnitY() - n * (-n.y());
  if (forward.norm() < 1e-3) throw std::invalid_argument("make_plane_frame: degenerate plane normal");
  forward.normalize();
  // Right-handed (lateral, forward, up): lateral = forward x up.
  const Eigen::Vector3d lateral = forward.cross(n).normalized();
  PlaneFrame frame;
  frame.rotation.row(0) = lateral.transpose();
  frame.rotation.row(1) = forward.transpose();
  frame.rotation.row(2) = n.transpose();
  frame.origin = -plane[3] * n;
  return frame;
}

}  // namespace tidewatch::surface
