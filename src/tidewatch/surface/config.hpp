#pragma once
// Parameters of the surface-vessel obstacle detector (paper 002, section 3.2, Algorithm 1).
// Every stage's options live in the stage's header; this struct aggregates them and lists each field once
// for YAML / --set / `tidewatch config --dump surface` (config/surface.yaml holds the defaults).
#include "tidewatch/core/params.hpp"
#include "tidewatch/surface/box_bridge.hpp"
#include "tidewatch/surface/colour_growth.hpp"
#include "tidewatch/surface/skirt_test.hpp"
#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/enclosed_test.hpp"
#include "tidewatch/surface/flank_growth.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/reflection_test.hpp"
#include "tidewatch/surface/stereo_cloud.hpp"
#include "tidewatch/surface/upright_points.hpp"
#include "tidewatch/surface/water_level.hpp"
#include "tidewatch/surface/water_plane.hpp"

namespace tidewatch::surface {

/// Range limits applied to every cloud, stereo or file (paper: no closer than 1 m, cloud good to ~20 m).
struct RangeOptions {
  double min_range_m = 1.0;
  double max_range_m = 20.0;
};

struct ImuOptions {
  bool use_imu = true;   ///< constrain RANSAC with the IMU normal and fall back to the IMU plane
  CameraMount mount;     ///< camera-to-IMU rotation (roll/pitch/yaw offsets, deg)
};

/// Algorithm 1 step 7: points with height > epsilon above the plane are kept. Not in the paper: epsilon may
/// fall towards the camera, epsilon(f) = clamp(epsilon_m f / epsilon_range_m, near_epsilon_m, epsilon_m)
/// at forward distance f, for low obstacles near the boat (docs/surface.md, "A lower epsilon near the boat").
struct AboveSurfaceOptions {
  double epsilon_m = 0.2;       ///< epsilon (paper: 20 cm, bounded by the waves tolerated and the smallest obstacle)
  double near_epsilon_m = 0.12;  ///< the least epsilon, near the camera; = epsilon_m: one epsilon everywhere
  double epsilon_range_m = 15;   ///< epsilon(f) reaches epsilon_m at this forward distance
  /// Stereo: epsilon_range_m is for a pair with this f b (px m: 933.3 px x 0.2 m, the synthetic
  /// 1278 px pair). A water point's height error grows as Z h sigma_d / (f b), so with a calibration the
  /// range is scaled by f b / this (a 640 px image of the same pair: 7.5 m); 0 = no scaling.
  double epsilon_range_focal_baseline_px_m = 933.333333333 * 0.2;
  /// Not in the paper: points above the surface are thinned where a minimum-size obstacle (s x s)
  /// would bring more than this many points, (f s / Z)^2 > this, to that many (kept with share
  /// this / (f s / Z)^2: nearer than Z0 = f s / sqrt(this), density_grid.hpp), and the density
  /// threshold is scaled the same way; 0 = off. Points.
  double thin_face_points = 500;

  /// epsilon at forward distance f, m.
  double epsilon_at(double forward_m) const;
};

struct SurfaceConfig {
  StereoOptions stereo;       // range fields are overwritten from `range`
  RangeOptions range;
  ImuOptions imu;
  WaterPlaneOptions plane;
  AboveSurfaceOptions above;
  UprightOptions upright;     // stereo input only
  WaterLevelOptions level;    // added to above.epsilon_m per forward distance
  DensityOptions density;     // max_range_m is overwritten from `range`; the detector sets thin_within_m
  /// For stereo input take density.focal_px and density.baseline_m from the calibration.
  bool density_from_calibration = true;
  ObstacleOptions objects;
  BoxOptions boxes;
  ReflectionOptions reflections;  // stereo input with a colour left image only
  SkirtOptions skirts;            // stereo input with a colour left image only
  EnclosedOptions enclosed;       // stereo input only
  BridgeOptions bridge;           // stereo input only
  ColourGrowthOptions colour_growth;  // stereo input with a colour left image only
  FlankOptions flanks;            // stereo input only

  void describe(ParamList& list);
  /// Cross-field checks; throws ConfigError naming the keys.
  void validate() const;
  /// The stage options with the shared fields (range) filled in.
  StereoOptions stereo_options() const;
  DensityOptions density_options() const;
};

}  // namespace tidewatch::surface
