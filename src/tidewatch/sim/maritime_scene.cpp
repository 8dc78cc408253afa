#include "tidewatch/sim/maritime_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "tidewatch/sim/maritime_noise.hpp"

namespace tidewatch::sim {

using maritime::kGravity;
using maritime::kPi;

Eigen::Matrix3d rotation_about_y(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

std::vector<Eigen::Vector3d> convex_vertices(const std::vector<Eigen::Vector4d>& planes) {
  std::vector<Eigen::Vector3d> out;
  const std::size_t n = planes.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        Eigen::Matrix3d A;
        A.row(0) = planes[i].head<3>();
        A.row(1) = planes[j].head<3>();
        A.row(2) = planes[k].head<3>();
        if (std::abs(A.determinant()) < 1e-9) continue;
        const Eigen::Vector3d p = A.colPivHouseholderQr().solve(-Eigen::Vector3d(planes[i][3], planes[j][3], planes[k][3]));
        bool inside = true;
        for (const auto& pl : planes) inside = inside && pl.head<3>().dot(p) + pl[3] <= 1e-7;
        if (!inside) continue;
        bool dup = false;
        for (const auto& q : out) dup = dup || (q - p).norm() < 1e-7;
        if (!dup) out.push_back(p);
      }
    }
  }
  return out;
}

MaritimePrimitive box_primitive(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const cv::Vec3d& colour) {
  MaritimePrimitive p;
  p.type = MaritimePrimitive::Type::kConvex;
  p.planes = {{1, 0, 0, -hi.x()}, {-1, 0, 0, lo.x()}, {0, 1, 0, -hi.y()},
              {0, -1, 0, lo.y()}, {0, 0, 1, -hi.z()}, {0, 0, -1, lo.z()}};
  p.vertices = convex_vertices(p.planes);
  p.colour_bgr = colour;
  return p;
}

MaritimePrimitive cylinder_primitive(double radius, double y_top, double y_bottom, const cv::Vec3d& colour, int sides) {
  MaritimePrimitive p;
  p.type = MaritimePrimitive::Type::kConvex;
  for (int i = 0; i < sides; ++i) {
    const double a = 2.0 * kPi * i / sides;
    p.planes.emplace_back(std::cos(a), 0.0, std::sin(a), -radius);
  }
  p.planes.emplace_back(0, 1, 0, -y_bottom);
  p.planes.emplace_back(0, -1, 0, y_top);
  p.vertices = convex_vertices(p.planes);
  p.colour_bgr = colour;
  return p;
}

MaritimePrimitive sphere_primitive(const Eigen::Vector3d& centre, double radius, const cv::Vec3d& colour) {
  MaritimePrimitive p;
  p.type = MaritimePrimitive::Type::kSphere;
  p.centre = centre;
  p.radius_m = radius;
  p.colour_bgr = colour;
  return p;
}

double bound_radius(const std::vector<MaritimePrimitive>& parts) {
  double r = 0.0;
  for (const auto& p : parts) {
    if (p.type == MaritimePrimitive::Type::kSphere) {
      r = std::max(r, p.centre.norm() + p.radius_m);
    } else {
      for (const auto& v : p.vertices) r = std::max(r, v.norm());
    }
  }
  return r;
}

namespace {

/// The scene's random draws, in the order the scene is built (one engine for the whole scene).
struct SceneDraws {
  explicit SceneDraws(int seed) : rng(static_cast<std::uint32_t>(seed) * 2654435761U + 12345U) {}
  double u01() { return U(rng); }
  double uni(double a, double b) { return a + (b - a) * U(rng); }
  std::mt19937 rng;
  std::uniform_real_distribution<double> U{0.0, 1.0};
};

/// The dominant swell and three shorter components; deep-water dispersion omega = sqrt(g k).
void draw_waves(const MaritimeSimConfig& config, SceneDraws& draw, MaritimeScene& scene) {
  const double main_dir = draw.uni(-0.6, 0.6);
  for (int i = 0; i < 4; ++i) {
    const double wavelength = config.sea.wave_length_m * std::pow(0.55, i);
    const double k = 2.0 * kPi / wavelength;
    const double dir = main_dir + (i == 0 ? 0.0 : draw.uni(-1.2, 1.2));
    MaritimeWave w{config.sea.wave_amplitude_m * std::pow(0.5, i), k * std::sin(dir), k * std::cos(dir),
                   std::sqrt(kGravity * k), draw.uni(0, 2 * kPi)};
    scene.waves.push_back(w);
  }
}

void draw_motion_phases(SceneDraws& draw, MaritimeScene& scene) {
  scene.roll_phase = draw.uni(0, 2 * kPi);
  scene.roll_phase2 = draw.uni(0, 2 * kPi);
  scene.pitch_phase = draw.uni(0, 2 * kPi);
  scene.pitch_phase2 = draw.uni(0, 2 * kPi);
  scene.yaw_phase = draw.uni(0, 2 * kPi);
}

/// A free position for `o` at a drawn range and bearing, clear of the obstacles placed so far (the
/// last attempt is taken when none is free).
void place(MaritimeObstacle& o, const MaritimeScene& scene, const MaritimeSimConfig& config, SceneDraws& draw) {
  const double half_fov = 0.5 * config.horizontal_fov_deg() * kPi / 180.0;
  for (int attempt = 0; attempt < 200; ++attempt) {
    const double range = draw.uni(config.obstacles.min_distance_m, config.obstacles.max_distance_m);
    const double az = draw.uni(-0.8, 0.8) * half_fov;
    const Eigen::Vector3d p(range * std::sin(az), config.camera.height_m, range * std::cos(az));
    bool free = true;
    for (const auto& other : scene.obstacles) {
      if (other.kind == "pier" || other.kind == "ship") {
        // keep clear of the big structures' footprint (approximately: their bounding sphere is huge)
        Eigen::Matrix3d R = rotation_about_y(other.heading_rad);
        const Eigen::Vector3d local = R.transpose() * (p - other.position0_m);
        for (const auto& part : other.parts) {
          bool inside = true;
          for (const auto& pl : part.planes) inside = inside && pl.head<3>().dot(local) + pl[3] <= o.bound_radius_m + 1.0;
          free = free && !inside;
        }
      } else {
        free = free && (other.position0_m - p).norm() > other.bound_radius_m + o.bound_radius_m + 1.0;
      }
    }
    if (free || attempt == 199) {
      o.position0_m = p;
      return;
    }
  }
}

void draw_moving(MaritimeObstacle& o, double max_speed, const MaritimeSimConfig& config, SceneDraws& draw) {
  if (draw.u01() < config.obstacles.moving_share) {
    o.moving = true;
    const double speed = draw.uni(0.3, std::max(0.3, max_speed));
    o.velocity_mps = speed * Eigen::Vector3d(std::sin(o.heading_rad), 0.0, std::cos(o.heading_rad));
  }
}

void draw_reflection(MaritimeObstacle& o, const MaritimeSimConfig& config, SceneDraws& draw) {
  o.has_reflection = config.distractors.reflections && draw.u01() < config.distractors.reflection_share;
}

MaritimeObstacle make_pier(const MaritimeSimConfig& config, SceneDraws& draw) {
  MaritimeObstacle o;
  o.kind = "pier";
  o.bobs = false;
  const cv::Vec3d concrete(0.55, 0.57, 0.58);
  o.parts.push_back(box_primitive({0.0, -1.1, 0.0}, {4.0, 0.6, 80.0}, concrete));
  for (int i = 0; i < 8; ++i) {  // a dark band of piles under the deck edge
    o.parts.push_back(box_primitive({-0.25, -0.3, 2.0 + 9.0 * i}, {0.05, 0.6, 2.5 + 9.0 * i}, cv::Vec3d(0.2, 0.22, 0.25)));
  }
  o.position0_m = Eigen::Vector3d(draw.uni(2.5, 4.0), config.camera.height_m, 3.0);
  o.bound_radius_m = bound_radius(o.parts);
  return o;
}

MaritimeObstacle make_ship(const MaritimeSimConfig& config, SceneDraws& draw) {
  MaritimeObstacle o;
  o.kind = "ship";
  o.bobs = false;
  const double length = 70.0, beam = 12.0, freeboard = 8.0;
  o.parts.push_back(box_primitive({-length / 2, -freeboard, -beam / 2}, {length / 2, 1.0, beam / 2}, cv::Vec3d(0.32, 0.26, 0.24)));
  o.parts.push_back(box_primitive({-12.0, -freeboard - 7.0, -4.0}, {6.0, -freeboard + 0.01, 4.0}, cv::Vec3d(0.85, 0.85, 0.83)));
  o.position0_m = Eigen::Vector3d(draw.uni(-8.0, 8.0), config.camera.height_m, 18.0 + beam / 2);
  o.heading_rad = draw.uni(-0.15, 0.15);
  o.bound_radius_m = bound_radius(o.parts);
  return o;
}

/// A spherical or a spar buoy, red or yellow (placed by the caller).
MaritimeObstacle make_buoy(const MaritimeSimConfig& config, SceneDraws& draw) {
  MaritimeObstacle o;
  o.kind = "buoy";
  const bool red = draw.u01() < 0.5;
  const cv::Vec3d colour = red ? cv::Vec3d(0.12, 0.12, 0.78) : cv::Vec3d(0.10, 0.75, 0.90);
  if (draw.u01() < 0.5) {
    const double r = draw.uni(0.25, 0.45);
    o.parts.push_back(sphere_primitive({0.0, -0.45 * r, 0.0}, r, colour));
  } else {
    const double r = draw.uni(0.18, 0.28), height = draw.uni(0.8, 1.3);
    o.parts.push_back(cylinder_primitive(r, -height, 0.3, colour));
    o.parts.push_back(sphere_primitive({0.0, -height - 0.12, 0.0}, 0.14, cv::Vec3d(0.1, 0.1, 0.1)));
  }
  o.heading_rad = draw.uni(0, 2 * kPi);
  o.bound_radius_m = bound_radius(o.parts);
  draw_reflection(o, config, draw);
  return o;
}

/// A small boat: a hull box with a tapered bow and a cabin.
MaritimeObstacle make_boat(const MaritimeSimConfig& config, SceneDraws& draw) {
  MaritimeObstacle o;
  o.kind = "boat";
  const double L = draw.uni(3.0, 6.0), W = std::clamp(0.4 * L, 1.4, 2.4), freeboard = draw.uni(0.5, 0.9), draft = 0.3;
  const cv::Vec3d hulls[3] = {{0.9, 0.9, 0.9}, {0.35, 0.35, 0.38}, {0.15, 0.45, 0.9}};
  const cv::Vec3d hull_colour = hulls[static_cast<int>(draw.u01() * 2.999)];
  MaritimePrimitive hull;
  hull.type = MaritimePrimitive::Type::kConvex;
  hull.planes = {{1, 0, 0, -W / 2}, {-1, 0, 0, -W / 2}, {0, 1, 0, -draft}, {0, -1, 0, -freeboard},
                 {0, 0, 1, -L / 2}, {0, 0, -1, -L / 2}};
  for (const double side : {1.0, -1.0}) {  // tapered bow: cut the front corners
    Eigen::Vector3d n(side * 0.8 * W, 0.0, W / 2);
    n.normalize();
    hull.planes.emplace_back(n.x(), n.y(), n.z(), -n.dot(Eigen::Vector3d(0, 0, L / 2)));
  }
  hull.vertices = convex_vertices(hull.planes);
  hull.colour_bgr = hull_colour;
  o.parts.push_back(hull);
  const double cabin_h = draw.uni(0.5, 0.9);
  o.parts.push_back(box_primitive({-0.35 * W, -freeboard - cabin_h, -0.3 * L}, {0.35 * W, -freeboard + 0.01, 0.05 * L},
                                  cv::Vec3d(0.8, 0.75, 0.7)));
  o.heading_rad = draw.uni(0, 2 * kPi);
  o.bound_radius_m = bound_radius(o.parts);
  draw_moving(o, config.obstacles.max_speed_mps, config, draw);
  draw_reflection(o, config, draw);
  return o;
}

/// A swimmer's head (about 24 cm) with a dark cap.
MaritimeObstacle make_swimmer(const MaritimeSimConfig& config, SceneDraws& draw) {
  MaritimeObstacle o;
  o.kind = "swimmer";
  const double r = draw.uni(0.11, 0.13);
  o.parts.push_back(sphere_primitive({0.0, -0.6 * r, 0.0}, r, cv::Vec3d(0.45, 0.6, 0.85)));
  o.parts.push_back(sphere_primitive({0.0, -0.75 * r, 0.02}, 0.8 * r, cv::Vec3d(0.1, 0.1, 0.12)));  // cap / hair
  o.heading_rad = draw.uni(0, 2 * kPi);
  o.bound_radius_m = bound_radius(o.parts);
  draw_moving(o, std::min(0.8, config.obstacles.max_speed_mps), config, draw);
  draw_reflection(o, config, draw);
  return o;
}

/// Glint clusters: Poisson arrivals per frame, each fixed on the sea for its lifetime.
void draw_glints(const MaritimeSimConfig& config, SceneDraws& draw, MaritimeScene& scene) {
  if (config.distractors.glint_rate <= 0) return;
  const double half_fov = 0.5 * config.horizontal_fov_deg() * kPi / 180.0;
  std::poisson_distribution<int> arrivals(config.distractors.glint_rate);
  for (int f = 0; f < scene.glint_horizon_frames; ++f) {
    const int n = arrivals(draw.rng);
    for (int k = 0; k < n; ++k) {
      MaritimeGlint g;
      g.first_frame = f;
      g.last_frame = f + config.distractors.glint_lifetime_frames - 1;
      const double range = draw.uni(3.0, 20.0), az = draw.uni(-0.9, 0.9) * half_fov;
      g.x_m = range * std::sin(az);
      g.z_m = range * std::cos(az);
      g.size_m = draw.uni(0.3, 0.8);
      g.texture_seed = static_cast<std::uint32_t>(draw.rng());
      scene.glints.push_back(g);
    }
  }
}

}  // namespace

MaritimeScene make_maritime_scene(const MaritimeSimConfig& config, int glint_horizon_frames) {
  config.validate();
  MaritimeScene scene;
  SceneDraws draw(config.seed);
  draw_waves(config, draw, scene);
  draw_motion_phases(draw, scene);
  int next_id = 1;
  const auto add = [&](MaritimeObstacle o, bool placed) {
    o.id = next_id++;
    if (placed) place(o, scene, config, draw);
    scene.obstacles.push_back(std::move(o));
  };
  // Large structures first so small obstacles are placed clear of them.
  if (config.obstacles.pier) add(make_pier(config, draw), false);
  if (config.obstacles.ship) add(make_ship(config, draw), false);
  for (int i = 0; i < config.obstacles.buoys; ++i) add(make_buoy(config, draw), true);
  for (int i = 0; i < config.obstacles.boats; ++i) add(make_boat(config, draw), true);
  for (int i = 0; i < config.obstacles.swimmers; ++i) add(make_swimmer(config, draw), true);
  scene.glint_horizon_frames = std::max(0, glint_horizon_frames);
  draw_glints(config, draw, scene);
  return scene;
}

}  // namespace tidewatch::sim
