#pragma once
// Physically based synthetic underwater camera (paper 000, section II-A, Eq. 2-4).
//
// Per pixel a ray is cast into an UnderwaterWorld; with d the metric distance to the first surface and
// per channel c in {B, G, R}:
//   t_c = exp(-eta_c d)                                   medium transmission t_r (Eq. 2)
//   J_c = albedo_c * E_c(z) * shade * caustics(x, time)  scene radiance
//   E_c(z) = illumination * exp(-eta_c (surface_z - z))   sunlight reaching depth z from above
//   shade = ambient_fraction + (1 - ambient_fraction) * max(0, n . up)    Lambert, light from above
//   I_c = flicker(time) * (J_c t_c + A_c (1 - t_c))       image formation (Eq. 4); open water: I_c = A_c
// flicker(time) scales the sunlight, hence both the object radiance and the veiling light A.
// Then marine snow (small bright blobs near the camera, drifting and sinking, attenuated by Eq. 4 at
// their own distance) and additive sensor noise are applied, and the result is quantised to 8 bits.
// The ground truth (range_m, free_mask) is geometric and ignores particles and noise.
#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <vector>

#include "tidewatch/core/params.hpp"
#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::sim {

/// Everything the synthetic underwater stream and renderer need; `tidewatch config --dump sim_underwater`.
struct UnderwaterSimConfig {
  int seed = 1;                  ///< scene, path, particles and noise
  int frames = 0;                ///< frames the stream yields; 0 = endless
  // camera
  int width_px = 640;            ///< image width (paper: 640x360)
  int height_px = 360;
  double hfov_deg = 80.0;        ///< horizontal field of view of the pinhole camera
  double speed_mps = 0.5;        ///< camera speed along the corridor path
  double frame_rate_hz = 30.0;   ///< stream time step = 1 / frame_rate_hz
  double look_around_deg = 60.0; ///< amplitude of the camera's slow yaw sweep about the path heading
  double look_around_period_s = 20.0;
  // water (Eq. 2-4)
  std::vector<double> eta_bgr_per_m = {0.24, 0.20, 0.65};  ///< attenuation coefficient eta per channel B, G, R
  std::vector<double> global_light_bgr = {0.62, 0.58, 0.14};  ///< veiling light A per channel, [0, 1] of full scale
  double illumination = 1.6;     ///< sunlight just below the surface (relative; J = albedo * illumination ...)
  double ambient_fraction = 0.45;  ///< share of the illumination that is diffuse (reaches surfaces facing down)
  double flicker_amplitude = 0.08;  ///< relative amplitude of the global illumination flicker
  double flicker_period_s = 2.7;
  double caustics_amplitude = 0.25;  ///< relative amplitude of the caustic pattern on surfaces facing up
  double caustics_scale_m = 0.8;     ///< spatial period of the caustic pattern
  double caustics_period_s = 1.9;
  double caustics_depth_m = 6.0;     ///< caustics fade as exp(-depth below surface / this)
  // particles (marine snow)
  bool particles = true;
  double particle_density_per_m3 = 4.0;
  double particle_max_range_m = 4.0;  ///< particles farther than this are not drawn
  double particle_radius_m = 0.006;   ///< blob radius
  double particle_albedo = 0.9;
  double particle_sink_mps = 0.03;    ///< particles sink and drift slowly
  // sensor
  double noise_sigma_dn = 2.0;   ///< std-dev of additive sensor noise, 8-bit digital numbers
  // ground truth
  double free_distance_m = 8.0;  ///< pixel is free when its ray hits nothing within this distance
  double max_range_m = 25.0;     ///< rays are cast this far; beyond, range_m is +inf (default: t_G < 0.007, < 1 DN of contrast)
  // scene (UnderwaterWorld::random_field)
  double altitude_m = 3.0;       ///< mean camera height above the seabed
  double water_depth_m = 6.0;    ///< seabed depth below the surface
  bool seabed = true;
  double pillar_density_per_100m2 = 1.2;
  double rock_density_per_100m2 = 2.5;
  double wall_spacing_m = 18.0;  ///< mean distance between cross walls (with a gap on the path)
  double gap_width_m = 3.0;
  double side_wall_offset_m = 4.5;  ///< canyon walls either side of the path (0 = none)
  double path_clearance_m = 1.3;
  double bright_fraction = 0.0;  ///< share of obstacles bright in every channel (they break the UDCP prior)
  double chunk_length_m = 60.0;  ///< the endless stream regenerates the field in chunks of this length

  void describe(ParamList& list);
  /// Cross-field checks; throws ConfigError naming the fields.
  void validate() const;
  /// random_field options for the chunk [x_begin, x_end) with this config's scene parameters.
  RandomFieldOptions field_options(double x_begin_m, double x_end_m) const;
};

/// Camera pose in the world frame (x forward, y left, z up; see underwater_world.hpp). The camera looks
/// along its body x axis; body y is image left, body z is image up. Orientation = Rz(yaw) Ry(-pitch) Rx(roll):
/// yaw > 0 turns left (towards +y), pitch > 0 raises the nose, roll > 0 lowers the right side.
struct CameraPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;

  /// Body-to-world rotation.
  Eigen::Matrix3d rotation() const;
};

struct UnderwaterFrame {
  int index = 0;
  double time_s = 0.0;
  cv::Mat bgr;        ///< CV_8UC3 rendered image
  cv::Mat range_m;    ///< CV_32F metric distance along each pixel ray to the first surface, +inf = open water
  cv::Mat free_mask;  ///< CV_8U, 255 = free (range > free_distance_m or +inf), 0 = obstacle
  CameraPose pose;
};

class UnderwaterRenderer {
 public:
  explicit UnderwaterRenderer(const UnderwaterSimConfig& config);

  /// Renders the camera view. Deterministic in (config.seed, index, time_s, pose, world).
  UnderwaterFrame render(const UnderwaterWorld& world, const CameraPose& pose, int index, double time_s) const;

  /// Unit ray direction in the body frame through pixel centre (u + 0.5, v + 0.5).
  Eigen::Vector3d pixel_ray_body(double u, double v) const;
  /// Focal length in pixels.
  double focal_px() const { return focal_px_; }
  const UnderwaterSimConfig& config() const { return config_; }

 private:
  UnderwaterSimConfig config_;
  double focal_px_ = 1.0;
};

}  // namespace tidewatch::sim
