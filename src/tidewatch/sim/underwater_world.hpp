#pragma once
// A synthetic underwater scene made of analytic primitives (primitive.hpp), with exact ray casting and exact
// clearance (signed distance), used by the synthetic underwater stream, the simulated vehicle and the course
// benchmark.
//
// World frame (right-handed, metres): x forward (north, the direction courses and corridors run), y left,
// z up. The water surface is the plane z = surface_z_m (0 by default); the seabed is the plane z = seabed.z_m
// below it; everything below the seabed is solid. The seeded scene generators are in underwater_scenes.hpp.
#include <Eigen/Dense>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <vector>

#include "tidewatch/sim/primitive.hpp"
#include "tidewatch/sim/underwater_scenes.hpp"

namespace tidewatch::sim {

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
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal at the hit (+z when nothing was hit)
  int primitive = -1;   ///< index into primitives(), -1 = seabed (or nothing)
  bool seabed = false;  ///< the seabed plane was hit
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

  // The seeded scene generators (underwater_scenes.cpp).
  /// The default stream's field: a meandering corridor along +x (see RandomFieldOptions).
  static UnderwaterWorld random_field(std::uint64_t seed, const RandomFieldOptions& options);
  /// A seeded obstacle course from (0, 0, cruise_z) to (length, 0, cruise_z), guaranteed passable.
  static UnderwaterWorld course(std::uint64_t seed, const CourseOptions& options);
  /// The paper's pool: white floor and wall, orange traffic cones.
  static UnderwaterWorld pool(const PoolOptions& options = {});

  /// Uniform grid over the primitives' xy bounds: cell -> primitive indices.
  struct Grid {
    double cell_m = 2.0;
    double x0_m = 0.0, y0_m = 0.0;
    int nx = 0, ny = 0;            ///< 0 = no grid (no primitives)
    std::vector<int> cell_start;   ///< size nx*ny+1, offsets into cell_items
    std::vector<int> cell_items;
  };

 private:
  struct NearestHit;
  void build_grid();
  void test_primitive(int index, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, NearestHit& nearest) const;

  std::vector<Primitive> primitives_;
  Seabed seabed_;
  double surface_z_m_ = 0.0;
  Grid grid_;
  std::vector<double> yaw_cos_, yaw_sin_;  ///< per primitive, for boxes
};

/// The world as JSON (seabed, surface, start/goal, every primitive with kind, geometry, albedo, label),
/// as written to world.json by `tidewatch sim underwater` (for plotting an obstacle map).
nlohmann::json to_json(const UnderwaterWorld& world);

}  // namespace tidewatch::sim
