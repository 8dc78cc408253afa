#pragma once
// Constant-velocity Kalman filter on the ground plane (X, Z) of the camera frame, an addition to paper
// 002 so that moving boats stay inside the 1 m association gate.
#include <Eigen/Dense>

namespace tidewatch::tracking {

struct KalmanOptions {
  bool enabled = false;                 ///< predict each track with the filter before association
  double frame_dt_s = 0.1;              ///< s, > 0: frame period used when frames carry no timestamp
  double accel_noise_mps2 = 0.5;        ///< m/s^2, > 0: std of the white acceleration (process noise)
  double measurement_noise_m = 0.3;     ///< m, > 0: std of a detection centre in X and Z
  double initial_velocity_std_mps = 2.0;  ///< m/s, > 0: prior std of a new track's velocity (prior mean 0)
};

/// State [x, z, vx, vz] (m, m/s).
class ConstantVelocityKalman {
 public:
  ConstantVelocityKalman(const Eigen::Vector2d& position_m, const KalmanOptions& options);

  void predict(double dt_s);
  void update(const Eigen::Vector2d& measured_position_m);
  /// Rotates position, velocity and covariance about the vertical axis through the camera:
  /// x' = x cos a - z sin a, z' = x sin a + z cos a.
  void rotate(double angle_rad);

  Eigen::Vector2d position_m() const { return state_.head<2>(); }
  Eigen::Vector2d velocity_mps() const { return state_.tail<2>(); }
  const Eigen::Matrix4d& covariance() const { return covariance_; }

 private:
  KalmanOptions options_;
  Eigen::Vector4d state_;
  Eigen::Matrix4d covariance_;
};

}  // namespace tidewatch::tracking
