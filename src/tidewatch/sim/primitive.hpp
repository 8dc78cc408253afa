#pragma once
// The analytic obstacles of the synthetic underwater world, with exact ray intersection and exact
// signed distance. World frame (right-handed, metres): x forward, y left, z up.
//   Sphere   rocks (a rock is usually a cluster of 1-3 partly buried spheres)
//   Cylinder vertical pillars: axis through centre_m.xy, from z = centre_m.z up by height_m
//   Box      walls: centre, half extents in the box frame, rotated by yaw_rad about +z
//   Cone     vertical traffic cones: base centre centre_m, base radius radius_m, apex height_m above
//   Tube     the pool wall: a vertical ring radius_m <= r <= outer_radius_m, z from centre_m.z up by height_m
#include <Eigen/Dense>
#include <nlohmann/json_fwd.hpp>

#include <limits>
#include <string>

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
/// The same with cos(p.yaw_rad) and sin(p.yaw_rad) given (a world casting many rays keeps them per primitive).
double intersect(const Primitive& p, double yaw_cos, double yaw_sin, const Eigen::Vector3d& origin,
                 const Eigen::Vector3d& dir, double max_s, Eigen::Vector3d* normal);
/// Exact signed Euclidean distance from `q` to the primitive's surface: > 0 outside, < 0 inside.
double signed_distance(const Primitive& p, const Eigen::Vector3d& q);

/// Kind, label, albedo and the geometry fields the kind uses, as in the world.json of `tidewatch sim underwater`.
nlohmann::json to_json(const Primitive& p);

}  // namespace tidewatch::sim
