#include "tidewatch/surface/water_plane.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "tidewatch/core/cpu_dispatch.hpp"

namespace tidewatch::surface {
namespace {

constexpr double kPi = 3.14159265358979323846;
double deg2rad(double d) { return d * kPi / 180.0; }
double rad2deg(double r) { return r * 180.0 / kPi; }

Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_y(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return rad2deg(std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
}

struct Candidate {
  Eigen::Vector3d n;
  double d = 0.0;
};

// The RANSAC scoring loop (most of the plane fit's time): branch-free over the packed coordinates so that
// it vectorises, built for SSE2 and AVX2 (same results).
TIDEWATCH_CLONE_AVX2
int count_inliers_packed(const double* xyz, std::size_t n, double nx, double ny, double nz, double d, double thr) {
  int count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dist = nx * xyz[3 * i] + ny * xyz[3 * i + 1] + nz * xyz[3 * i + 2] + d;
    count += static_cast<int>(std::abs(dist) < thr);
  }
  return count;
}

int count_inliers(const std::vector<Eigen::Vector3d>& pts, const Candidate& c, double thr) {
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "Vector3d must be three packed doubles");
  if (pts.empty()) return 0;
  return count_inliers_packed(pts[0].data(), pts.size(), c.n.x(), c.n.y(), c.n.z(), c.d, thr);
}

// Least-squares plane (total least squares: smallest principal axis) through the inliers of `c`.
bool refine(const std::vector<Eigen::Vector3d>& pts, const Candidate& c, double thr, Candidate& out) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& p : pts) {
    if (std::abs(c.n.dot(p) + c.d) < thr) {
      mean += p;
      ++n;
    }
  }
  if (n < 3) return false;
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    if (std::abs(c.n.dot(p) + c.d) < thr) {
      const Eigen::Vector3d q = p - mean;
      cov += q * q.transpose();
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return false;
  Eigen::Vector3d normal = eig.eigenvectors().col(0);  // eigenvalues ascending
  if (!normal.allFinite() || normal.norm() < 0.5) return false;
  normal.normalize();
  if (normal.dot(c.n) < 0) normal = -normal;  // keep the candidate's "up"
  out.n = normal;
  out.d = -normal.dot(mean);
  return std::isfinite(out.d);
}

}  // namespace

Eigen::Vector3d imu_water_normal(const ImuAttitude& attitude, const CameraMount& mount) {
  // Up in the IMU body frame (forward, right, down) for roll phi and pitch theta (ZYX Euler angles).
  const double phi = attitude.roll_rad;
  const double theta = attitude.pitch_rad;
  const Eigen::Vector3d up_body(std::sin(theta), -std::sin(phi) * std::cos(theta), -std::cos(phi) * std::cos(theta));
  // Camera body axes (forward, right, down) relative to the IMU body: R = Rz(yaw) Ry(pitch) Rx(roll).
  const Eigen::Matrix3d r_imu_cam = rot_z(deg2rad(mount.yaw_offset_deg)) * rot_y(deg2rad(mount.pitch_offset_deg)) *
                                    rot_x(deg2rad(mount.roll_offset_deg));
  const Eigen::Vector3d up_cam_body = r_imu_cam.transpose() * up_body;
  // Camera body (forward, right, down) -> optical frame (x right, y down, z forward).
  return Eigen::Vector3d(up_cam_body.y(), up_cam_body.z(), up_cam_body.x()).normalized();
}

void validate(const WaterPlaneOptions& o) {
  auto bad = [](const std::string& field, double v, const std::string& expected) {
    throw std::invalid_argument("water plane options: " + field + " = " + std::to_string(v) + ": expected " +
                                expected);
  };
  if (o.max_iterations < 1 || o.max_iterations > 100000) bad("max_iterations", o.max_iterations, "[1, 100000]");
  if (o.min_iterations < 1 || o.min_iterations > o.max_iterations)
    bad("min_iterations", o.min_iterations, "[1, max_iterations]");
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) bad("confidence", o.confidence, "(0, 1)");
  if (o.sample_points < 100 || o.sample_points > 10000000) bad("sample_points", o.sample_points, "[100, 1e7]");
  if (!(o.inlier_threshold_m >= 0.005 && o.inlier_threshold_m <= 2.0))
    bad("inlier_threshold_m", o.inlier_threshold_m, "[0.005, 2]");
  if (!(o.max_normal_angle_deg >= 0.1 && o.max_normal_angle_deg <= 90.0))
    bad("max_normal_angle_deg", o.max_normal_angle_deg, "[0.1, 90]");
  if (!(o.min_inlier_ratio >= 0.0 && o.min_inlier_ratio <= 1.0)) bad("min_inlier_ratio", o.min_inlier_ratio, "[0, 1]");
  if (!(o.camera_height_m > 0.0 && o.camera_height_m <= 100.0)) bad("camera_height_m", o.camera_height_m, "(0, 100]");
  if (!(o.height_prior_tolerance_m >= 0.0 && o.height_prior_tolerance_m <= 100.0))
    bad("height_prior_tolerance_m", o.height_prior_tolerance_m, "[0, 100]");
  if (o.seed < 0) bad("seed", o.seed, ">= 0");
  if (o.refine_iterations < 0 || o.refine_iterations > 10) bad("refine_iterations", o.refine_iterations, "[0, 10]");
}

WaterPlaneResult fit_water_plane(const std::vector<Point3f>& points, const std::optional<Eigen::Vector3d>& imu_normal,
                                 const WaterPlaneOptions& options, const Eigen::Vector3d& level_normal) {
  validate(options);
  if (imu_normal && std::abs(imu_normal->norm() - 1.0) > 1e-6) {
    throw std::invalid_argument("fit_water_plane: the IMU normal must be a unit vector");
  }
  if (std::abs(level_normal.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument("fit_water_plane: the level normal must be a unit vector");
  }
  WaterPlaneResult result;
  result.used_imu_constraint = imu_normal.has_value();
  const double cos_max = std::cos(deg2rad(options.max_normal_angle_deg));
  const double thr = options.inlier_threshold_m;

  auto finish_fallback = [&](const std::string& why) {
    if (imu_normal) {
      result.plane << *imu_normal, options.camera_height_m;
      result.used_imu_fallback = true;
      result.reason = why + "; using the IMU plane (IMU normal, camera height)";
    } else {
      result.plane << level_normal, options.camera_height_m;
      result.used_level_fallback = true;
      result.reason = why + " and no IMU; using the level plane from the camera mount and camera height";
    }
    result.angle_to_imu_deg = imu_normal ? angle_deg(result.normal(), *imu_normal) : 0.0;
    return result;
  };

  // The scored subset: all points, or sample_points drawn uniformly (with replacement) with the seed.
  std::mt19937 rng(static_cast<std::uint32_t>(options.seed));
  std::vector<Eigen::Vector3d> pts;
  const std::size_t n_all = points.size();
  if (n_all <= static_cast<std::size_t>(options.sample_points)) {
    pts.reserve(n_all);
    for (const auto& p : points) pts.push_back(p.cast<double>());
  } else {
    std::uniform_int_distribution<std::size_t> pick(0, n_all - 1);
    pts.reserve(static_cast<std::size_t>(options.sample_points));
    for (int i = 0; i < options.sample_points; ++i) pts.push_back(points[pick(rng)].cast<double>());
  }
  result.scored_points = static_cast<int>(pts.size());
  if (pts.size() < 3) return finish_fallback("fewer than 3 points");

  // Orientation and plausibility of a candidate; false = discarded before scoring.
  auto accept = [&](Candidate& c) {
    if (imu_normal) {
      if (c.n.dot(*imu_normal) < 0) {
        c.n = -c.n;
        c.d = -c.d;
      }
      if (c.n.dot(*imu_normal) < cos_max) {
        ++result.rejected_by_imu;
        return false;
      }
      if (c.d <= 0.0) {  // water above the camera
        ++result.rejected_by_height;
        return false;
      }
    } else {
      if (c.d < 0) {
        c.n = -c.n;
        c.d = -c.d;
      }
      if (options.height_prior_tolerance_m > 0.0 &&
          std::abs(c.d - options.camera_height_m) > options.height_prior_tolerance_m) {
        ++result.rejected_by_height;
        return false;
      }
    }
    return true;
  };

  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  Candidate best;
  int best_count = -1;
  const double log_fail = std::log(1.0 - options.confidence);
  int it = 0;
  while (it < options.max_iterations) {
    ++it;
    const std::size_t i0 = pick(rng);
    std::size_t i1 = pick(rng);
    std::size_t i2 = pick(rng);
    if (i0 == i1 || i0 == i2 || i1 == i2) continue;
    Eigen::Vector3d n = (pts[i1] - pts[i0]).cross(pts[i2] - pts[i0]);
    const double len = n.norm();
    if (!(len > 1e-9)) continue;
    Candidate c{n / len, 0.0};
    c.d = -c.n.dot(pts[i0]);
    if (!accept(c)) continue;
    const int count = count_inliers(pts, c, thr);
    if (count > best_count) {
      best_count = count;
      best = c;
    }
    if (it >= options.min_iterations && best_count > 0) {
      const double w = static_cast<double>(best_count) / static_cast<double>(pts.size());
      const double w3 = w * w * w;
      if (w3 >= 1.0) break;
      const double needed = log_fail / std::log(1.0 - w3);
      if (static_cast<double>(it) >= needed) break;
    }
  }
  result.iterations = it;
  if (best_count < 0) return finish_fallback("no candidate plane passed the " +
                                             std::string(imu_normal ? "IMU angle" : "camera-height") + " check");

  // Least-squares refinement. The LS plane minimises squared distances, not the inlier count, so it may
  // count slightly fewer inliers than the 3-point candidate; it is rejected only when it leaves the IMU cone
  // or loses more than 5 % of the inliers (a sign it was pulled towards a second structure).
  for (int r = 0; r < options.refine_iterations; ++r) {
    Candidate refined;
    if (!refine(pts, best, thr, refined)) break;
    if (imu_normal && refined.n.dot(*imu_normal) < cos_max) break;
    const int count = count_inliers(pts, refined, thr);
    if (count < 0.95 * best_count) break;
    best = refined;
    best_count = count;
  }
  result.plane << best.n, best.d;
  result.inliers = best_count;
  result.inlier_ratio = static_cast<double>(best_count) / static_cast<double>(pts.size());
  result.angle_to_imu_deg = imu_normal ? angle_deg(best.n, *imu_normal) : 0.0;
  if (result.inlier_ratio < options.min_inlier_ratio) {
    const int inl = result.inliers;
    const double ratio = result.inlier_ratio;
    finish_fallback("best plane has inlier ratio " + std::to_string(ratio) + " < min_inlier_ratio " +
                    std::to_string(options.min_inlier_ratio));
    result.inliers = inl;  // diagnostics of the rejected best plane
    result.inlier_ratio = ratio;
    return result;
  }
  return result;
}

}  // namespace tidewatch::surface
