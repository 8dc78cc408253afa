#pragma once
// Water plane estimation (paper 002, Algorithm 1 steps 3-6: PlaneFit with RANSAC, IMUFit fallback).
//
// Plane convention everywhere in tidewatch::surface: plane = (n, d) with n . x + d = 0, |n| = 1 and n
// pointing up, out of the water, towards the camera. The height of a camera-frame point x above the
// water is then h(x) = n . x + d, and the camera (x = 0) sits at height d (> 0 for a valid plane).
#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tidewatch/core/point_cloud.hpp"

namespace tidewatch::surface {

/// Boat attitude from the IMU (radians). Roll: positive = starboard (right) side down. Pitch: positive =
/// bow up. Yaw is not needed for the water plane and is only carried through.
struct ImuAttitude {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

/// How the camera is mounted relative to the IMU: the camera-to-IMU rotation as roll/pitch/yaw offsets.
/// A camera pitched down by 5 degrees relative to the IMU body has pitch_offset_deg = -5.
struct CameraMount {
  double roll_offset_deg = 0.0;   ///< [-180, 180] deg
  double pitch_offset_deg = 0.0;  ///< [-90, 90] deg
  double yaw_offset_deg = 0.0;    ///< [-180, 180] deg (does not change the plane normal unless roll/pitch != 0)
};

/// The "up" unit vector (away from the water) in the camera frame predicted from the IMU attitude and the
/// mount, i.e. the IMU-predicted water-plane normal. Camera axes x right, y down, z forward; the IMU body
/// is forward-right-down. With zero attitude and mount, the result is (0, -1, 0). See docs/surface.md.
Eigen::Vector3d imu_water_normal(const ImuAttitude& attitude, const CameraMount& mount);

struct WaterPlaneOptions {
  /// RANSAC iteration budget (upper bound of the adaptive stopping rule). Range [1, 100000].
  int max_iterations = 200;
  /// Minimum iterations before the adaptive rule may stop. Range [1, max_iterations]. The rule assumes
  /// one all-inlier sample gives the best plane; on a wavy sea many all-inlier samples give planes tilted
  /// by the local wave slope (measured on the synthetic stream: stopping at 20 kept a plane 1.7 deg and
  /// 7 cm off with 79% inliers where 90% were available), so at least 100 candidates are scored (~0.5 ms).
  int min_iterations = 100;
  /// Confidence p of the adaptive stopping rule N = log(1 - p) / log(1 - w^3), w = best inlier ratio.
  double confidence = 0.999;
  /// RANSAC scores candidates on a random subset of at most this many points (the full cloud is only
  /// used by the least-squares refinement). Range [100, 10^7].
  int sample_points = 4000;
  /// Point-to-plane distance for an inlier, metres (bounded by the wave height tolerated). [0.005, 2].
  double inlier_threshold_m = 0.08;
  /// Candidate planes whose normal deviates from the IMU-predicted normal by more than this are discarded
  /// before scoring (the paper's roll/pitch check). Degrees, [0.1, 90].
  double max_normal_angle_deg = 8.0;
  /// A plane is "OK" (Algorithm 1 step 4) when its inliers are at least this share of the scored points.
  double min_inlier_ratio = 0.25;
  /// Seed of the RANSAC sampler (std::mt19937); equal seeds give equal results. [0, 2^31 - 1].
  int seed = 1;
  /// Camera height above the water, metres (paper: ~0.7 m mast). Offset d of the IMU fallback plane and
  /// centre of the height prior.
  double camera_height_m = 0.7;
  /// Camera-height prior: candidates with |d - camera_height_m| above this are discarded. Applied only
  /// when no IMU normal is available (unconstrained RANSAC); 0 disables it. Metres, [0, 100].
  double height_prior_tolerance_m = 0.5;
  /// Least-squares refinement rounds on the inliers (each: fit, then re-collect inliers). [0, 10].
  int refine_iterations = 2;
};

struct WaterPlaneResult {
  Eigen::Vector4d plane{0.0, -1.0, 0.0, 0.7};  ///< (n.x, n.y, n.z, d), n unit and pointing up
  int inliers = 0;              ///< inliers among the scored points (after refinement)
  int scored_points = 0;        ///< points RANSAC scored (the subset)
  double inlier_ratio = 0.0;    ///< inliers / scored_points
  double angle_to_imu_deg = 0.0;  ///< angle between n and the IMU normal (0 without IMU)
  int iterations = 0;           ///< RANSAC iterations run
  int rejected_by_imu = 0;      ///< candidates discarded by the IMU angle check
  int rejected_by_height = 0;   ///< candidates discarded by the camera-height prior
  bool used_imu_constraint = false;  ///< an IMU normal was given and constrained the candidates
  bool used_imu_fallback = false;    ///< no acceptable plane: plane = IMU normal + camera height
  bool used_level_fallback = false;  ///< no plane and no IMU: plane = mount-only normal + camera height
  std::string reason;           ///< why a fallback was taken (empty when the fit succeeded)

  Eigen::Vector3d normal() const { return plane.head<3>(); }
  double offset() const { return plane[3]; }
  /// Signed height of a camera-frame point above the plane, metres.
  double height(const Eigen::Vector3d& x) const { return plane.head<3>().dot(x) + plane[3]; }
};

/// Fits the water plane to `points` (camera frame). With `imu_normal`, only candidates within
/// max_normal_angle_deg of it are scored, and the IMU plane (imu_normal, camera_height_m) is returned when
/// no candidate reaches min_inlier_ratio within the budget. Without it, RANSAC is unconstrained except for
/// the camera-height prior; `level_normal` (the mount-only normal) is the fallback then.
///
/// Stopping rule: after at least min_iterations, stop once the number of iterations reaches
/// log(1 - confidence) / log(1 - w^3) for the best inlier ratio w found so far (w counts only accepted
/// candidates), or at max_iterations. Rejected candidates count as iterations (they use budget).
/// Throws std::invalid_argument for invalid options or a non-unit normal.
WaterPlaneResult fit_water_plane(const std::vector<Point3f>& points, const std::optional<Eigen::Vector3d>& imu_normal,
                                 const WaterPlaneOptions& options,
                                 const Eigen::Vector3d& level_normal = Eigen::Vector3d(0.0, -1.0, 0.0));

/// Checks ranges of the options; throws std::invalid_argument naming the field and value.
void validate(const WaterPlaneOptions& options);

}  // namespace tidewatch::surface
