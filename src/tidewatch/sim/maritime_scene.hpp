#pragma once
// The scene of a synthetic maritime sequence: obstacles built from convex solids and spheres, glints, the
// wave components and the boat's motion phases, all drawn from the config's seed (make_maritime_scene).
// Coordinates are the renderer's world frame W (maritime_renderer.hpp): x right, y down, z forward.
#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "tidewatch/sim/maritime_config.hpp"

namespace tidewatch::sim {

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

/// Draws the scene of a config (what MaritimeRenderer's first constructor does). `glint_horizon_frames`
/// bounds the frames for which glints are generated.
MaritimeScene make_maritime_scene(const MaritimeSimConfig& config, int glint_horizon_frames);

/// The corners of the convex polytope {x : n.x + d <= 0 for every plane}.
std::vector<Eigen::Vector3d> convex_vertices(const std::vector<Eigen::Vector4d>& planes);
/// Axis-aligned box [lo, hi] in local coordinates as a convex primitive.
MaritimePrimitive box_primitive(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const cv::Vec3d& colour);
/// Vertical prism with `sides` faces approximating a cylinder of `radius` from y_top (negative = up) to y_bottom.
MaritimePrimitive cylinder_primitive(double radius, double y_top, double y_bottom, const cv::Vec3d& colour, int sides = 16);
MaritimePrimitive sphere_primitive(const Eigen::Vector3d& centre, double radius, const cv::Vec3d& colour);
/// Radius of the sphere about the local origin that holds every part.
double bound_radius(const std::vector<MaritimePrimitive>& parts);
/// Rotation about W's (down) y axis.
Eigen::Matrix3d rotation_about_y(double angle_rad);

}  // namespace tidewatch::sim
