#include "tidewatch/tracking/kalman.hpp"

#include <cmath>

namespace tidewatch::tracking {

ConstantVelocityKalman::ConstantVelocityKalman(const Eigen::Vector2d& position_m, const KalmanOptions& options)
    : options_(options) {
  state_ << position_m.x(), position_m.y(), 0.0, 0.0;
  const double sp = options.measurement_noise_m * options.measurement_noise_m;
  const double sv = options.initial_velocity_std_mps * options.initial_velocity_std_mps;
  covariance_ = Eigen::Vector4d(sp, sp, sv, sv).asDiagonal();
}

void ConstantVelocityKalman::predict(double dt_s) {
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = dt_s;
  f(1, 3) = dt_s;
  // Discrete white-noise acceleration model, independent per axis.
  const double q = options_.accel_noise_mps2 * options_.accel_noise_mps2;
  const double dt2 = dt_s * dt_s;
  const double dt3 = dt2 * dt_s;
  const double dt4 = dt3 * dt_s;
  Eigen::Matrix4d qm = Eigen::Matrix4d::Zero();
  for (int a = 0; a < 2; ++a) {
    qm(a, a) = q * dt4 / 4.0;
    qm(a, a + 2) = q * dt3 / 2.0;
    qm(a + 2, a) = q * dt3 / 2.0;
    qm(a + 2, a + 2) = q * dt2;
  }
  state_ = f * state_;
  covariance_ = f * covariance_ * f.transpose() + qm;
}

void ConstantVelocityKalman::update(const Eigen::Vector2d& measured_position_m) {
  const double r = options_.measurement_noise_m * options_.measurement_noise_m;
  // H selects the position; S = H P H^T + R, K = P H^T S^-1.
  const Eigen::Matrix2d s = covariance_.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 4, 2> k = covariance_.leftCols<2>() * s.inverse();
  const Eigen::Vector2d innovation = measured_position_m - state_.head<2>();
  state_ += k * innovation;
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = 1.0;
  h(1, 1) = 1.0;
  const Eigen::Matrix4d i_kh = Eigen::Matrix4d::Identity() - k * h;
  // Joseph form keeps the covariance symmetric positive definite.
  covariance_ = i_kh * covariance_ * i_kh.transpose() + k * (r * Eigen::Matrix2d::Identity()) * k.transpose();
}

void ConstantVelocityKalman::rotate(double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  Eigen::Matrix2d r2;
  r2 << c, -s, s, c;
  Eigen::Matrix4d r = Eigen::Matrix4d::Zero();
  r.topLeftCorner<2, 2>() = r2;
  r.bottomRightCorner<2, 2>() = r2;
  state_ = r * state_;
  covariance_ = r * covariance_ * r.transpose();
}

}  // namespace tidewatch::tracking
