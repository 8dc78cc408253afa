#pragma once
// A synthetic underwater scene made of simple analytic primitives, with exact ray casting and exact
// clearance (signed distance), used by the synthetic underwater stream (issue 2) and the simulated
// vehicle and course benchmark (issue 6).
//
// World frame (right-handed, metres): x forward (north, the direction courses and corridors run),
// y left, z up. The water surface is the plane z = surface_z_m (0 by default); the seabed is the plane
// z = seabed.z_m below it; everything below the seabed is solid. Primitives:
//   Sphere   (rocks; a rock is usually a cluster of 1-3 partly buried spheres)
//   Cylinder (vertical pillars: axis through centre_m.xy, from z = centre_m.z up by height_m)
//   Box      (walls: centre, half extents in the box frame, rotated by yaw_rad about +z)
//   Cone     (vertical traffic cones: base centre centre_m, base radius radius_m, apex height_m above)
//   Tube     (the pool wall: a vertical ring radius_m <= r <= outer_radius_m, z from centre_m.z up by height_m)
#include <Eigen/Dense>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "tidewatch/core/params.hpp"

namespace tidewatch::sim {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

enum class PrimitiveKind { Sphere, Cylinder, Box, Cone, Tube };
const char* to_string(PrimitiveKind kind);

/// One obstacle. Fields not used by a kind are ignored (see the file comment for their meaning).
struct Primitive {
  PrimitiveKind kind = PrimitiveKind::Sphere;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double radius_m = 0.5;        ///< Sphere/Cylinder radius, Cone base radius, Tube inner radius
  double outer_radius_m = 0.0;  ///< Tube outer radius (> radius_m)
  double height_m = 1.0;        ///< Cylinder/Cone/Tube vertical extent from centre_m.z upwards
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Constant(0.5);  ///< Box, in its own (yawed) frame
  double yaw_rad = 0.0;         ///< Box rotation about +z
  Eigen::Vector3d albedo_bgr = Eigen::Vector3d::Constant(0.1);  ///< diffuse reflectance per channel, [0, 1]
  double texture_amplitude = 0.3;  ///< relative albedo variation of the procedural surface texture, [0, 1)
  std::string label;            ///< "rock", "pillar", "wall", "cone", "pool_wall", ...

  static Primitive sphere(const Eigen::Vector3d& centre_m, double radius_m, const Eigen::Vector3d& albedo_bgr,
                          std::string label = "rock");
  static Primitive cylinder(const Eigen::Vector2d& axis_xy_m, double z0_m, double height_m, double radius_m,
                            const Eigen::Vector3d& albedo_bgr, std::string label = "pillar");
  static Primitive box(const Eigen::Vector3d& centre_m, const Eigen::Vector3d& half_extents_m, double yaw_rad,
                       const Eigen::Vector3d& albedo_bgr, std::string label = "wall");
  static Primitive cone(const Eigen::Vector3d& base_centre_m, double base_radius_m, double height_m,
                        const Eigen::Vector3d& albedo_bgr, std::string label = "cone");
  static Primitive tube(const Eigen::Vector2d& axis_xy_m, double z0_m, double height_m, double inner_radius_m,
                        double outer_radius_m, const Eigen::Vector3d& albedo_bgr, std::string label = "pool_wall");

  /// Axis-aligned bounding box (exact for spheres, cylinders, cones, tubes; tight for yawed boxes).
  void bounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const;
};

/// First intersection of the ray origin + s * dir (dir unit length) with one primitive for s in (0, max_s],
/// or +inf. A ray starting inside the solid returns 0. `normal` (optional) receives the outward unit normal.
double intersect(const Primitive& p, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_s,
                 Eigen::Vector3d* normal = nullptr);
/// Exact signed Euclidean distance from `q` to the primitive's surface: > 0 outside, < 0 inside.
double signed_distance(const Primitive& p, const Eigen::Vector3d& q);

struct Seabed {
  enum class Style { Sediment, White };
  bool enabled = true;
  double z_m = -6.0;  ///< plane height (world z)
  /// Sediment: dark mud with darker and lighter stones (G and B low: the UDCP prior holds).
  /// White: a uniform white floor (the paper's pool, where the prior fails).
  Style style = Style::Sediment;
  Eigen::Vector3d albedo_bgr{0.05, 0.09, 0.14};  ///< mean sediment (or floor) reflectance
};

/// Result of World::cast.
struct Hit {
  double distance_m = kInfinity;  ///< along the unit ray; +inf when nothing was hit
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal at the hit
  int primitive = -1;   ///< index into primitives(), -1 = seabed (or nothing)
  bool seabed = false;  ///< the seabed plane was hit
};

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

/// Options of UnderwaterWorld::course (issue 6's obstacle courses).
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

class UnderwaterWorld {
 public:
  UnderwaterWorld() = default;
  UnderwaterWorld(std::vector<Primitive> primitives, Seabed seabed, double surface_z_m = 0.0);

  /// Distance along the unit ray to the first surface within max_distance_m, +inf if none.
  /// Uses a uniform xy grid so each ray only tests primitives in the cells it crosses.
  double cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit* hit = nullptr,
              double max_distance_m = kInfinity) const;
  /// Same, testing only the listed primitives (and the seabed): used by the renderer's screen tiles.
  /// With `lower_bounds_m` (one per candidate, a lower bound of the distance from `origin` to it, sorted
  /// ascending) the loop stops at the first candidate that cannot be nearer than the best hit so far.
  double cast_candidates(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const int* candidates,
                         int count, Hit* hit, double max_distance_m, const float* lower_bounds_m = nullptr) const;
  /// Signed distance from p to the nearest obstacle surface (seabed included; < 0 inside an obstacle).
  double clearance_m(const Eigen::Vector3d& p) const;
  /// True when a sphere of radius_m at centre touches or penetrates any obstacle (or the seabed).
  bool collides(const Eigen::Vector3d& centre, double radius_m) const;
  /// Index of the nearest primitive to p (-1 = the seabed, or an empty world).
  int nearest(const Eigen::Vector3d& p, double* distance_m = nullptr) const;

  /// Textured diffuse reflectance at a hit (procedural, deterministic in the hit position).
  /// textured = false gives the untextured mean (the renderer uses it where the texture is invisible).
  Eigen::Vector3d albedo_at(const Hit& hit, bool textured = true) const;

  const std::vector<Primitive>& primitives() const { return primitives_; }
  const Seabed& seabed() const { return seabed_; }
  double surface_z_m() const { return surface_z_m_; }

  /// Start and goal of a course (random_field: the path at its x ends; pool: centre and far side).
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  /// Forward extent where obstacles were placed (for plotting).
  double x_min_m = 0.0, x_max_m = 0.0, y_min_m = 0.0, y_max_m = 0.0;

  /// The default stream's field: a meandering corridor along +x (see RandomFieldOptions).
  static UnderwaterWorld random_field(std::uint64_t seed, const RandomFieldOptions& options);
  /// A seeded obstacle course from (0, 0, cruise_z) to (length, 0, cruise_z), guaranteed passable.
  static UnderwaterWorld course(std::uint64_t seed, const CourseOptions& options);
  /// The paper's pool: white floor and wall, orange traffic cones.
  static UnderwaterWorld pool(const PoolOptions& options = {});

 private:
  void build_grid();
  std::vector<Primitive> primitives_;
  Seabed seabed_;
  double surface_z_m_ = 0.0;
  // Uniform grid over the primitives' xy bounds: cell -> primitive indices.
  double cell_m_ = 2.0;
  double grid_x0_ = 0.0, grid_y0_ = 0.0;
  int grid_nx_ = 0, grid_ny_ = 0;
  std::vector<int> cell_start_;  ///< size nx*ny+1, offsets into cell_items_
  std::vector<int> cell_items_;
  std::vector<double> yaw_cos_, yaw_sin_;  ///< per primitive, for boxes
};

/// The world as JSON (seabed, surface, start/goal, every primitive with kind, geometry, albedo, label),
/// as written to world.json by `tidewatch sim underwater` (for plotting an obstacle map).
nlohmann::json to_json(const UnderwaterWorld& world);

}  // namespace tidewatch::sim
