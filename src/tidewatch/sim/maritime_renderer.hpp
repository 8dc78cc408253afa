#pragma once
// Ray-cast synthetic maritime stereo pairs with ground truth.
//
// World frame W: x right, y DOWN, z forward (the left camera's axes at zero attitude), origin at the
// left camera centre; the mean water level is the plane y = camera.height_m. The rig rotates about the
// left camera centre with the boat attitude (io/imu.hpp convention): R_W_from_camera =
// P * R_world_from_body(roll, pitch, yaw) * P^T with P = io::default_camera_from_body().
// The two cameras are ideal rectified pinholes with identical intrinsics and a pure x baseline, so
// calibration() has D = 0, R = I, T = [-B, 0, 0] and no remapping is needed.
//
// Everything is a deterministic function of (config, frame index). Surface textures are functions of
// the 3D point (water: of (x, z) on the sea; objects: of object-local coordinates), so both views agree
// and stereo matching works; reflections and glints are screen-space decals drawn in the right view
// with a disparity `disparity_factor` times the water's, so matching puts points above the water.
#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "tidewatch/io/imu.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_scene.hpp"
#include "tidewatch/sim/maritime_truth.hpp"

namespace tidewatch::sim {

/// Per-pixel classes of the label images (obstacles carry their id >= 1).
enum MaritimeLabel : int { kLabelWater = 0, kLabelSky = -1, kLabelShore = -2, kLabelDistractor = -3 };

/// One rendered frame.
struct MaritimeStereoFrame {
  cv::Mat left, right;               ///< CV_8UC3 BGR, rectified
  cv::Mat left_labels, right_labels;  ///< CV_32S: MaritimeLabel or obstacle id
  cv::Mat left_depth_m;              ///< CV_32F camera-frame z of the surface seen (inf for sky), no decals
  MaritimeFrameTruth truth;
  io::ImuSample imu;                 ///< truth + noise
};

class MaritimeRenderer {
 public:
  /// Validates the config (ConfigError) and draws the scene from its seed. `glint_horizon_frames`
  /// bounds the frames for which glints are generated.
  explicit MaritimeRenderer(const MaritimeSimConfig& config, int glint_horizon_frames = 100000);
  /// A renderer for a hand-made scene (tests).
  MaritimeRenderer(const MaritimeSimConfig& config, MaritimeScene scene);

  /// Renders frame `index` (>= 0); uses cv::parallel_for_ over rows.
  MaritimeStereoFrame render(int index) const;
  /// Ground truth and IMU of a frame without rendering images (the truth of render(index)).
  MaritimeFrameTruth truth(int index) const;
  io::ImuSample imu(int index) const;

  /// The ideal calibration: M1 = M2 = [f 0 cx; 0 f cy; 0 0 1], D = 0, R = I, T = [-B, 0, 0].
  io::StereoCalibration calibration() const;
  const MaritimeScene& scene() const { return scene_; }
  const MaritimeSimConfig& config() const { return config_; }
  double focal_px() const { return focal_px_; }
  cv::Point2d principal_point() const { return {cx_, cy_}; }

  /// True attitude at a frame (radians).
  Eigen::Vector3d attitude(int index) const;
  /// R_W_from_camera at a frame.
  Eigen::Matrix3d world_from_camera(int index) const;
  /// Object-to-world pose of an obstacle at a frame: x_W = R * x_local + t.
  void obstacle_pose(const MaritimeObstacle& obstacle, int index, Eigen::Matrix3d& R, Eigen::Vector3d& t) const;
  /// Water surface displacement above the mean level (metres, up positive) at (x, z), time t; the waves
  /// fade with range r as 1 / (1 + (r / 80 m)^2) so the far sea is flat.
  double wave_height(double x_m, double z_m, double t_s) const;

 private:
  MaritimeSimConfig config_;
  MaritimeScene scene_;
  double focal_px_ = 0, cx_ = 0, cy_ = 0;
};

/// Raw (unrectified) cameras for the renderer's ideal pair: radial distortion, a focal length 8% longer,
/// an offset principal point and a rotation G (output.raw_rotation_deg about a fixed tilted axis) with
/// X_raw1 = G^T X_rect1 and X_raw2 = G X_rect2. Then R = G^2, T = -G [B 0 0]^T, and cv::stereoRectify
/// would give R1 = G, R2 = G^T; calibration() stores R1 R2 P1 P2 with P1 = [M | 0] of the ideal pair, so
/// rectifying the raw images gives back the rendered rectified views and the ground truth frame.
class MaritimeRawCameras {
 public:
  explicit MaritimeRawCameras(const MaritimeRenderer& renderer);
  /// Raw M1 D1 M2 D2 R T imageSize plus the stored rectification.
  io::StereoCalibration calibration() const { return calibration_; }
  /// Raw views from rectified ones (bilinear; pixels seeing outside the rectified view are black).
  void distort(const cv::Mat& left_rectified, const cv::Mat& right_rectified, cv::Mat& left_raw,
               cv::Mat& right_raw) const;

 private:
  io::StereoCalibration calibration_;
  cv::Mat map1x_, map1y_, map2x_, map2y_;
};

}  // namespace tidewatch::sim
