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
#include "tidewatch/sim/maritime_truth.hpp"

namespace tidewatch::sim {

/// Per-pixel classes of the label images (obstacles carry their id >= 1).
enum MaritimeLabel : int { kLabelWater = 0, kLabelSky = -1, kLabelShore = -2, kLabelDistractor = -3 };

/// A convex solid or a sphere in object-local coordinates (x right, y down, z forward; origin at the
/// waterline centre of the object).
struct MaritimePrimitive {
  enum class Type { kSphere, kConvex } type = Type::kSphere;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< sphere centre
  double radius_m = 0.0;                              ///< sphere radius
  std::vector<Eigen::Vector4d> planes;  ///< convex: outward half-spaces n.x + d <= 0 inside
  std::vector<Eigen::Vector3d> vertices;  ///< convex: the corners (for silhouettes and bounds)
  cv::Vec3d colour_bgr = {0.5, 0.5, 0.5};  ///< linear 0..1
};

struct MaritimeObstacle {
  int id = 0;
  std::string kind;  ///< buoy, boat, swimmer, pier, ship
  std::vector<MaritimePrimitive> parts;
  Eigen::Vector3d position0_m = Eigen::Vector3d::Zero();  ///< waterline centre at t = 0 (W frame)
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double heading_rad = 0.0;  ///< rotation about the (down) y axis
  bool bobs = true;          ///< follows the wave height at its centre
  bool moving = false;
  bool has_reflection = false;  ///< draws a false-stereo reflection below itself
  double bound_radius_m = 0.0;  ///< bounding sphere about the local origin
};

struct MaritimeGlint {
  int first_frame = 0;
  int last_frame = 0;
  double x_m = 0.0, z_m = 0.0;  ///< position on the sea (W frame)
  double size_m = 0.5;
  unsigned texture_seed = 0;
};

struct MaritimeWave {
  double amplitude_m, kx, kz, omega, phase;
};

/// The scene of one sequence, drawn from the seed.
struct MaritimeScene {
  std::vector<MaritimeObstacle> obstacles;
  std::vector<MaritimeGlint> glints;  ///< generated for frames [0, glint_horizon_frames)
  std::vector<MaritimeWave> waves;
  double roll_phase = 0, roll_phase2 = 0, pitch_phase = 0, pitch_phase2 = 0, yaw_phase = 0;
  int glint_horizon_frames = 0;
};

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
  /// Water surface displacement above the mean level (metres, up positive) at (x, z), time t.
  double wave_height(double x_m, double z_m, double t_s) const;

 private:
  MaritimeSimConfig config_;
  MaritimeScene scene_;
  double focal_px_ = 0, cx_ = 0, cy_ = 0;
};

/// Draws the scene of a config (what the first constructor does).
MaritimeScene make_maritime_scene(const MaritimeSimConfig& config, int glint_horizon_frames);

}  // namespace tidewatch::sim
