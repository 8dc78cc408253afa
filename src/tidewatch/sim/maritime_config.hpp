#pragma once
// Parameters of the synthetic maritime stereo stream: camera rig, sea, boat motion, IMU
// noise, obstacles, distractors (reflections, glints) and output format. One place for every default;
// `tidewatch config --dump sim_maritime` prints them.
#include <string>
#include <vector>

#include "tidewatch/core/params.hpp"

namespace tidewatch::sim {

/// Width at which the lens / pixel-pitch focal length is specified (MODD2 images are 1278x958).
inline constexpr int kMaritimeReferenceWidthPx = 1278;

struct MaritimeCameraOptions {
  int width_px = 1278;    ///< image width (MODD2: 1278)
  int height_px = 958;    ///< image height (MODD2: 958)
  /// Lens focal length (paper 002, 3.1: 3.5 mm lenses on VRmagic VRmS-14).
  double lens_focal_mm = 3.5;
  /// Sensor pixel pitch at kMaritimeReferenceWidthPx (assumed 3.75 um, a 1/3" 1280x960 sensor):
  /// f_px = lens_focal_mm / pixel_pitch * width_px / 1278 -> 933 px at 1278 px, 68.8 deg horizontal FOV.
  double pixel_pitch_um = 3.75;
  double baseline_m = 0.20;  ///< B, distance between the camera centres (paper: 20 cm)
  double height_m = 0.70;    ///< camera centre above the mean water level (paper: about 70 cm)
  double frame_rate_hz = 10.0;  ///< frame interval of the sequence (paper: 10 images per second)
  double sensor_noise = 1.5;    ///< sigma of the per-pixel image noise, grey levels (independent per view)
};

struct MaritimeSeaOptions {
  double wave_amplitude_m = 0.05;  ///< amplitude of the dominant swell component
  double wave_length_m = 4.0;      ///< wavelength of the dominant component; 3 shorter ones follow
  double texture_contrast = 0.6;   ///< relative amplitude of the multi-octave surface texture
  double texture_scale_m = 3.0;    ///< wavelength of the coarsest texture octave
  double glitter = 0.25;           ///< share of bright sun-glitter specks in the surface texture (view-consistent)
  double fog_distance_m = 400.0;   ///< distance at which the haze reaches 63%
  bool shore = true;               ///< distant coast line (no ground truth; near zero disparity)
  double shore_distance_m = 350.0; ///< distance of the coast line
};

struct MaritimeMotionOptions {
  double roll_amplitude_deg = 3.0;   ///< amplitude of the smooth boat roll
  double pitch_amplitude_deg = 2.0;  ///< amplitude of the smooth boat pitch
  double yaw_amplitude_deg = 1.0;    ///< amplitude of the slow heading oscillation
  double roll_period_s = 4.0;        ///< period of the roll oscillation
  double pitch_period_s = 3.0;       ///< period of the pitch oscillation
  double imu_noise_deg = 0.2;        ///< sigma of the Gaussian IMU error added per frame to roll, pitch, yaw
};

struct MaritimeObstacleOptions {
  int buoys = 3;       ///< spherical and spar buoys, red / yellow
  int boats = 2;       ///< small boats: tapered hull box with a cabin
  int swimmers = 1;    ///< heads (about 24 cm) at the surface
  double moving_share = 0.4;     ///< share of boats and swimmers given a constant velocity
  double max_speed_mps = 1.5;    ///< speed of moving obstacles is uniform in [0.3, max]
  double min_distance_m = 4.0;   ///< obstacles are placed at a range in [min, max]
  double max_distance_m = 22.0;
  bool pier = false;   ///< a long pier along the right side (larger than the field of view)
  bool ship = false;   ///< a large ship across the view at about 18 m
};

struct MaritimeDistractorOptions {
  bool reflections = true;          ///< false-stereo mirrored reflections below obstacles
  double reflection_share = 0.5;    ///< share of obstacles that get a false reflection
  double glint_rate = 0.3;          ///< new glint clusters per frame (Poisson mean)
  int glint_lifetime_frames = 3;    ///< frames a glint cluster lives
  /// Disparity of reflections and glints at their TOP edge as a multiple of the water's disparity there
  /// (k > 1.4 puts the matched points above epsilon = 0.2 m for a 0.7 m camera height: h (1 - 1/k)).
  double disparity_factor = 2.5;
  /// The same multiple at their BOTTOM edge (linear in between): near 1 the false points rise from
  /// close to the water, so they cannot be told apart by a floating test alone.
  double base_disparity_factor = 1.2;
  /// Relative uniform jitter of both factors per reflection / glint (+-).
  double factor_jitter = 0.2;
};

struct MaritimeOutputOptions {
  std::string image_format = "jpg";  ///< "jpg" (MODD2's format) or "png" (lossless, about 5x larger)
  int jpeg_quality = 95;             ///< JPEG quality when image_format is jpg
  std::string imu_units = "deg";     ///< units written to imu/%08d.txt (columns: roll pitch yaw)
  /// Also write frames/%08dL/R: distorted, slightly rotated raw views whose stored rectification
  /// (calibration.yaml R1 R2 P1 P2) maps them back onto framesRectified/ (exercises the remap path).
  bool write_raw = false;
  double raw_distortion_k1 = -0.10;  ///< radial distortion k1 of the raw cameras (k2 = -0.3 k1)
  double raw_rotation_deg = 0.8;     ///< rotation between each raw camera and its rectified view
};

struct MaritimeSimConfig {
  int seed = 1;  ///< every random choice (placement, motion phases, glints, IMU and image noise)
  MaritimeCameraOptions camera;
  MaritimeSeaOptions sea;
  MaritimeMotionOptions motion;
  MaritimeObstacleOptions obstacles;
  MaritimeDistractorOptions distractors;
  MaritimeOutputOptions output;

  void describe(ParamList& list);
  /// Cross-field checks; throws ConfigError naming the fields.
  void validate() const;

  double focal_px() const;
  double horizontal_fov_deg() const;

  /// Presets: "open" (buoys, boats, swimmers), "empty" (waves and glints only), "reflections"
  /// (strong reflections and glints), "pier", "ship". Throws ConfigError for an unknown name.
  static MaritimeSimConfig scenario(const std::string& name);
  static std::vector<std::string> scenario_names();
};

}  // namespace tidewatch::sim
