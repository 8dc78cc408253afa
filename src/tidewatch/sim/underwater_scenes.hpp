#pragma once
// Options of the seeded scene generators of the synthetic underwater world (UnderwaterWorld::random_field,
// course and pool, defined in underwater_scenes.cpp), and the corridor path the synthetic stream's camera
// follows. A generator is a sequence of named placement steps (walls, pillars, rocks, ...) drawn from one
// seeded random engine in a fixed order, so a seed always gives the same scene.
#include <Eigen/Dense>

#include <cstdint>

#include "tidewatch/core/params.hpp"

namespace tidewatch::sim {

/// A smooth path the synthetic stream's camera follows along +x: y and z are sums of two sinusoids of x.
struct CorridorPath {
  double z_m = -3.0;             ///< mean camera height (world z)
  double amplitude_m = 2.0;      ///< lateral swing, first sinusoid
  double wavelength_m = 45.0;
  double phase_rad = 0.0;
  double amplitude2_m = 0.7;     ///< lateral swing, second sinusoid
  double wavelength2_m = 17.0;
  double phase2_rad = 0.0;
  double z_amplitude_m = 0.4;    ///< vertical swing
  double z_wavelength_m = 31.0;
  double z_phase_rad = 0.0;

  /// The same path shape with phases drawn from `seed`.
  static CorridorPath from_seed(std::uint64_t seed, double z_m = -3.0);
  Eigen::Vector3d at(double x_m) const;       ///< path point at forward coordinate x
  double heading_rad(double x_m) const;       ///< atan(dy/dx)
  double climb_rad(double x_m) const;         ///< atan(dz/dx)
};

/// Options of UnderwaterWorld::random_field (the default stream's corridor).
struct RandomFieldOptions {
  double x_begin_m = -10.0;           ///< obstacles are placed for x in [x_begin_m, x_end_m)
  double x_end_m = 120.0;
  double half_width_m = 14.0;         ///< lateral extent of the field around the path
  double surface_z_m = 0.0;
  double seabed_z_m = -6.0;
  bool seabed = true;
  double path_clearance_m = 1.3;      ///< no obstacle surface closer than this to the path
  double pillar_density_per_100m2 = 1.2;  ///< vertical pillars per 100 m^2 of field
  double rock_density_per_100m2 = 2.5;    ///< rock clusters on the seabed per 100 m^2
  double wall_spacing_m = 18.0;       ///< mean distance between walls across the path (each with a gap)
  double gap_width_m = 3.0;           ///< width of the gap in a cross wall, centred on the path
  double side_wall_offset_m = 4.5;    ///< canyon walls on both sides at |y - path| ~ this (0 = none)
  double bright_fraction = 0.0;       ///< share of obstacles bright in every channel (these break the UDCP prior)
  CorridorPath path;                  ///< usually CorridorPath::from_seed(seed)
};

/// Options of UnderwaterWorld::course (the closed-loop obstacle courses).
struct CourseOptions {
  double length_m = 40.0;             ///< start at x = 0, goal at x = length_m
  double half_width_m = 6.0;          ///< side walls at y = +-half_width_m
  double surface_z_m = 0.0;
  double seabed_z_m = -5.0;
  double cruise_z_m = -2.5;           ///< start and goal height
  double pillar_density_per_100m2 = 3.0;
  double rock_density_per_100m2 = 2.0;
  int walls_with_gaps = 2;            ///< cross walls, each with one gap of gap_width_m at a random y
  double gap_width_m = 2.5;
  int dead_ends = 1;                  ///< U-shaped pockets open towards the start
  double start_clearance_m = 3.0;     ///< no obstacle within this of start and goal
  double vehicle_radius_m = 0.4;      ///< a path of this radius from start to goal is guaranteed (checked)
  double bright_fraction = 0.0;       ///< share of obstacles bright in every channel (these break the UDCP prior)

  /// The generator's keys (`tidewatch config --dump sim_vehicle`, under `course.`).
  void describe(ParamList& list);
};

/// Options of UnderwaterWorld::pool (the paper's pool experiment, section III).
struct PoolOptions {
  double radius_m = 1.5;
  double depth_m = 0.5;               ///< floor at z = -depth_m, surface at 0
  double wall_thickness_m = 0.2;
  int cones = 4;
  double cone_base_radius_m = 0.09;
  double cone_height_m = 0.28;
  std::uint64_t seed = 1;             ///< cone placement

  /// The pool's keys (under `pool.`).
  void describe(ParamList& list);
};

}  // namespace tidewatch::sim
