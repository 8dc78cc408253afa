#include "tidewatch/sim/maritime_renderer.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <random>

namespace tidewatch::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGravity = 9.81;

// ---- deterministic hashing and value noise -------------------------------------------------------
inline std::uint32_t mix32(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352dU;
  h ^= h >> 15;
  h *= 0x846ca68bU;
  h ^= h >> 16;
  return h;
}
inline std::uint32_t hash2(std::int32_t x, std::int32_t y, std::uint32_t seed) {
  return mix32((static_cast<std::uint32_t>(x) * 0x8da6b343U) ^ (static_cast<std::uint32_t>(y) * 0xd8163841U) ^ seed);
}
inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t seed) {
  return hash2(x, y, mix32(static_cast<std::uint32_t>(z) * 0xc2b2ae3dU ^ seed));
}
inline double unit(std::uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }
inline double fade(double t) { return t * t * (3.0 - 2.0 * t); }

/// Value noise in [0, 1) on the unit lattice.
double value_noise2(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  const double tx = fade(x - fx), ty = fade(y - fy);
  const double a = unit(hash2(ix, iy, seed)), b = unit(hash2(ix + 1, iy, seed));
  const double c = unit(hash2(ix, iy + 1, seed)), d = unit(hash2(ix + 1, iy + 1, seed));
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

double value_noise3(double x, double y, double z, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy), iz = static_cast<std::int32_t>(fz);
  const double tx = fade(x - fx), ty = fade(y - fy), tz = fade(z - fz);
  double layer[2];
  for (int k = 0; k < 2; ++k) {
    const double a = unit(hash3(ix, iy, iz + k, seed)), b = unit(hash3(ix + 1, iy, iz + k, seed));
    const double c = unit(hash3(ix, iy + 1, iz + k, seed)), d = unit(hash3(ix + 1, iy + 1, iz + k, seed));
    const double ab = a + (b - a) * tx, cd = c + (d - c) * tx;
    layer[k] = ab + (cd - ab) * ty;
  }
  return layer[0] + (layer[1] - layer[0]) * tz;
}

/// sin and cos to about 1e-9 (range reduction to [-pi/2, pi/2] and Taylor polynomials); the waves call
/// this a dozen times per pixel, where libm's sincos dominated the render time.
inline void fast_sincos(double x, double& s, double& c) {
  constexpr double kTwoPi = 2.0 * kPi, kInvTwoPi = 1.0 / (2.0 * kPi), kHalfPi = 0.5 * kPi;
  x -= kTwoPi * std::nearbyint(x * kInvTwoPi);  // [-pi, pi]
  double sign_c = 1.0;
  if (x > kHalfPi) {
    x = kPi - x;
    sign_c = -1.0;
  } else if (x < -kHalfPi) {
    x = -kPi - x;
    sign_c = -1.0;
  }
  const double x2 = x * x;
  s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 + x2 / 6227020800.0))))));
  c = sign_c * (1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 + x2 / 479001600.0))))));
}

inline double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

cv::Vec3d lerp(const cv::Vec3d& a, const cv::Vec3d& b, double t) { return a + (b - a) * t; }

// ---- geometry helpers ------------------------------------------------------------------------------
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

/// Axis-aligned box [lo, hi] in local coordinates as a convex primitive.
MaritimePrimitive box_primitive(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const cv::Vec3d& colour) {
  MaritimePrimitive p;
  p.type = MaritimePrimitive::Type::kConvex;
  p.planes = {{1, 0, 0, -hi.x()}, {-1, 0, 0, lo.x()}, {0, 1, 0, -hi.y()},
              {0, -1, 0, lo.y()}, {0, 0, 1, -hi.z()}, {0, 0, -1, lo.z()}};
  p.vertices = convex_vertices(p.planes);
  p.colour_bgr = colour;
  return p;
}

/// Vertical prism with `sides` faces approximating a cylinder of `radius` from y_top (negative = up) to y_bottom.
MaritimePrimitive cylinder_primitive(double radius, double y_top, double y_bottom, const cv::Vec3d& colour, int sides = 16) {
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

/// Ray / sphere: nearest t > t_min, or inf.
double intersect_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d);
  const double cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return kInf;
  const double s = std::sqrt(disc);
  const double t0 = -b - s;
  if (t0 > 1e-6) return t0;
  const double t1 = -b + s;
  return t1 > 1e-6 && cc > 0 ? t1 : kInf;
}

/// Ray / convex polytope (Kay-Kajiya clipping); returns entry t (inf when missed) and the entry normal.
double intersect_convex(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const std::vector<Eigen::Vector4d>& planes,
                        Eigen::Vector3d& normal) {
  double t_near = 0.0, t_far = kInf;
  int entry = -1;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Eigen::Vector3d n = planes[i].head<3>();
    const double denom = n.dot(d);
    const double dist = n.dot(o) + planes[i][3];
    if (std::abs(denom) < 1e-12) {
      if (dist > 0) return kInf;
      continue;
    }
    const double t = -dist / denom;
    if (denom < 0) {
      if (t > t_near) {
        t_near = t;
        entry = static_cast<int>(i);
      }
    } else {
      t_far = std::min(t_far, t);
    }
    if (t_near > t_far) return kInf;
  }
  if (entry < 0) return kInf;  // origin inside: not rendered
  normal = planes[static_cast<std::size_t>(entry)].head<3>();
  return t_near;
}

// ---- colours (BGR, linear 0..1) ----------------------------------------------------------------------
const cv::Vec3d kHaze(0.86, 0.82, 0.78);
const cv::Vec3d kZenith(0.78, 0.52, 0.30);
const cv::Vec3d kWater(0.42, 0.33, 0.18);
const cv::Vec3d kWaterLight(0.62, 0.55, 0.42);

/// Sun direction in W (y down): from the front left, 35 degrees high.
const Eigen::Vector3d kSunUp = Eigen::Vector3d(-0.4, -0.57, 0.72).normalized();

struct Instance {
  const MaritimeObstacle* obstacle = nullptr;
  Eigen::Matrix3d R;   // local -> world
  Eigen::Matrix3d Rt;  // world -> local
  Eigen::Vector3d t;
  cv::Rect screen;     // conservative pixel rectangle in this view (empty: none)
};

struct Decal {
  double cx, cy, rx, ry;  // left image
  double disparity_top_px, disparity_bottom_px;  // right-view shift at the top / bottom edge (linear between)
  cv::Vec3d colour;
  double strength;
  std::uint32_t seed;
  bool glint;
};

struct Hit {
  double t = kInf;
  int label = kLabelSky;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  const Instance* instance = nullptr;
  const MaritimePrimitive* part = nullptr;
};

}  // namespace

// ---- scene generation -------------------------------------------------------------------------------
MaritimeScene make_maritime_scene(const MaritimeSimConfig& config, int glint_horizon_frames) {
  config.validate();
  MaritimeScene scene;
  std::mt19937 rng(static_cast<std::uint32_t>(config.seed) * 2654435761U + 12345U);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto uni = [&](double a, double b) { return a + (b - a) * U(rng); };

  // Waves: the dominant swell and three shorter components; deep-water dispersion omega = sqrt(g k).
  const double main_dir = uni(-0.6, 0.6);
  for (int i = 0; i < 4; ++i) {
    const double wavelength = config.sea.wave_length_m * std::pow(0.55, i);
    const double k = 2.0 * kPi / wavelength;
    const double dir = main_dir + (i == 0 ? 0.0 : uni(-1.2, 1.2));
    MaritimeWave w{config.sea.wave_amplitude_m * std::pow(0.5, i), k * std::sin(dir), k * std::cos(dir),
                   std::sqrt(kGravity * k), uni(0, 2 * kPi)};
    scene.waves.push_back(w);
  }
  scene.roll_phase = uni(0, 2 * kPi);
  scene.roll_phase2 = uni(0, 2 * kPi);
  scene.pitch_phase = uni(0, 2 * kPi);
  scene.pitch_phase2 = uni(0, 2 * kPi);
  scene.yaw_phase = uni(0, 2 * kPi);

  const double half_fov = 0.5 * config.horizontal_fov_deg() * kPi / 180.0;
  int next_id = 1;
  const auto place = [&](MaritimeObstacle& o) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double range = uni(config.obstacles.min_distance_m, config.obstacles.max_distance_m);
      const double az = uni(-0.8, 0.8) * half_fov;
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
  };
  const auto make_moving = [&](MaritimeObstacle& o, double max_speed) {
    if (U(rng) < config.obstacles.moving_share) {
      o.moving = true;
      const double speed = uni(0.3, std::max(0.3, max_speed));
      o.velocity_mps = speed * Eigen::Vector3d(std::sin(o.heading_rad), 0.0, std::cos(o.heading_rad));
    }
  };
  const auto reflection = [&](MaritimeObstacle& o) {
    o.has_reflection = config.distractors.reflections && U(rng) < config.distractors.reflection_share;
  };

  // Large structures first so small obstacles are placed clear of them.
  if (config.obstacles.pier) {
    MaritimeObstacle o;
    o.id = next_id++;
    o.kind = "pier";
    o.bobs = false;
    const cv::Vec3d concrete(0.55, 0.57, 0.58);
    o.parts.push_back(box_primitive({0.0, -1.1, 0.0}, {4.0, 0.6, 80.0}, concrete));
    for (int i = 0; i < 8; ++i) {  // a dark band of piles under the deck edge
      o.parts.push_back(box_primitive({-0.25, -0.3, 2.0 + 9.0 * i}, {0.05, 0.6, 2.5 + 9.0 * i}, cv::Vec3d(0.2, 0.22, 0.25)));
    }
    o.position0_m = Eigen::Vector3d(uni(2.5, 4.0), config.camera.height_m, 3.0);
    o.bound_radius_m = bound_radius(o.parts);
    scene.obstacles.push_back(o);
  }
  if (config.obstacles.ship) {
    MaritimeObstacle o;
    o.id = next_id++;
    o.kind = "ship";
    o.bobs = false;
    const double length = 70.0, beam = 12.0, freeboard = 8.0;
    o.parts.push_back(box_primitive({-length / 2, -freeboard, -beam / 2}, {length / 2, 1.0, beam / 2}, cv::Vec3d(0.32, 0.26, 0.24)));
    o.parts.push_back(box_primitive({-12.0, -freeboard - 7.0, -4.0}, {6.0, -freeboard + 0.01, 4.0}, cv::Vec3d(0.85, 0.85, 0.83)));
    o.position0_m = Eigen::Vector3d(uni(-8.0, 8.0), config.camera.height_m, 18.0 + beam / 2);
    o.heading_rad = uni(-0.15, 0.15);
    o.bound_radius_m = bound_radius(o.parts);
    scene.obstacles.push_back(o);
  }
  for (int i = 0; i < config.obstacles.buoys; ++i) {
    MaritimeObstacle o;
    o.id = next_id++;
    o.kind = "buoy";
    const bool red = U(rng) < 0.5;
    const cv::Vec3d colour = red ? cv::Vec3d(0.12, 0.12, 0.78) : cv::Vec3d(0.10, 0.75, 0.90);
    if (U(rng) < 0.5) {
      const double r = uni(0.25, 0.45);
      o.parts.push_back(sphere_primitive({0.0, -0.45 * r, 0.0}, r, colour));
    } else {
      const double r = uni(0.18, 0.28), height = uni(0.8, 1.3);
      o.parts.push_back(cylinder_primitive(r, -height, 0.3, colour));
      o.parts.push_back(sphere_primitive({0.0, -height - 0.12, 0.0}, 0.14, cv::Vec3d(0.1, 0.1, 0.1)));
    }
    o.heading_rad = uni(0, 2 * kPi);
    o.bound_radius_m = bound_radius(o.parts);
    reflection(o);
    place(o);
    scene.obstacles.push_back(o);
  }
  for (int i = 0; i < config.obstacles.boats; ++i) {
    MaritimeObstacle o;
    o.id = next_id++;
    o.kind = "boat";
    const double L = uni(3.0, 6.0), W = std::clamp(0.4 * L, 1.4, 2.4), freeboard = uni(0.5, 0.9), draft = 0.3;
    const cv::Vec3d hulls[3] = {{0.9, 0.9, 0.9}, {0.35, 0.35, 0.38}, {0.15, 0.45, 0.9}};
    const cv::Vec3d hull_colour = hulls[static_cast<int>(U(rng) * 2.999)];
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
    const double cabin_h = uni(0.5, 0.9);
    o.parts.push_back(box_primitive({-0.35 * W, -freeboard - cabin_h, -0.3 * L}, {0.35 * W, -freeboard + 0.01, 0.05 * L},
                                    cv::Vec3d(0.8, 0.75, 0.7)));
    o.heading_rad = uni(0, 2 * kPi);
    o.bound_radius_m = bound_radius(o.parts);
    make_moving(o, config.obstacles.max_speed_mps);
    reflection(o);
    place(o);
    scene.obstacles.push_back(o);
  }
  for (int i = 0; i < config.obstacles.swimmers; ++i) {
    MaritimeObstacle o;
    o.id = next_id++;
    o.kind = "swimmer";
    const double r = uni(0.11, 0.13);
    o.parts.push_back(sphere_primitive({0.0, -0.6 * r, 0.0}, r, cv::Vec3d(0.45, 0.6, 0.85)));
    o.parts.push_back(sphere_primitive({0.0, -0.75 * r, 0.02}, 0.8 * r, cv::Vec3d(0.1, 0.1, 0.12)));  // cap / hair
    o.heading_rad = uni(0, 2 * kPi);
    o.bound_radius_m = bound_radius(o.parts);
    make_moving(o, std::min(0.8, config.obstacles.max_speed_mps));
    reflection(o);
    place(o);
    scene.obstacles.push_back(o);
  }

  // Glint clusters: Poisson arrivals per frame, each fixed on the sea for its lifetime.
  scene.glint_horizon_frames = std::max(0, glint_horizon_frames);
  if (config.distractors.glint_rate > 0) {
    std::poisson_distribution<int> arrivals(config.distractors.glint_rate);
    for (int f = 0; f < scene.glint_horizon_frames; ++f) {
      const int n = arrivals(rng);
      for (int k = 0; k < n; ++k) {
        MaritimeGlint g;
        g.first_frame = f;
        g.last_frame = f + config.distractors.glint_lifetime_frames - 1;
        const double range = uni(3.0, 20.0), az = uni(-0.9, 0.9) * half_fov;
        g.x_m = range * std::sin(az);
        g.z_m = range * std::cos(az);
        g.size_m = uni(0.3, 0.8);
        g.texture_seed = static_cast<std::uint32_t>(rng());
        scene.glints.push_back(g);
      }
    }
  }
  return scene;
}

// ---- renderer -------------------------------------------------------------------------------------------
MaritimeRenderer::MaritimeRenderer(const MaritimeSimConfig& config, int glint_horizon_frames)
    : MaritimeRenderer(config, make_maritime_scene(config, glint_horizon_frames)) {}

MaritimeRenderer::MaritimeRenderer(const MaritimeSimConfig& config, MaritimeScene scene)
    : config_(config), scene_(std::move(scene)) {
  config_.validate();
  focal_px_ = config_.focal_px();
  cx_ = 0.5 * (config_.camera.width_px - 1);
  cy_ = 0.5 * (config_.camera.height_px - 1);
}

io::StereoCalibration MaritimeRenderer::calibration() const {
  io::StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << focal_px_, 0, cx_, 0, focal_px_, cy_, 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = cv::Mat::zeros(1, 5, CV_64F);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -config_.camera.baseline_m, 0, 0);
  c.image_size = cv::Size(config_.camera.width_px, config_.camera.height_px);
  return c;
}

Eigen::Vector3d MaritimeRenderer::attitude(int index) const {
  const double t = index / config_.camera.frame_rate_hz;
  const auto& m = config_.motion;
  const double d2r = kPi / 180.0;
  const double roll = m.roll_amplitude_deg * d2r *
                      (0.8 * std::sin(2 * kPi * t / m.roll_period_s + scene_.roll_phase) +
                       0.2 * std::sin(2 * kPi * t / (0.43 * m.roll_period_s) + scene_.roll_phase2));
  const double pitch = m.pitch_amplitude_deg * d2r *
                       (0.8 * std::sin(2 * kPi * t / m.pitch_period_s + scene_.pitch_phase) +
                        0.2 * std::sin(2 * kPi * t / (0.37 * m.pitch_period_s) + scene_.pitch_phase2));
  const double yaw = m.yaw_amplitude_deg * d2r * std::sin(2 * kPi * t / (5.0 * m.roll_period_s) + scene_.yaw_phase);
  return {roll, pitch, yaw};
}

Eigen::Matrix3d MaritimeRenderer::world_from_camera(int index) const {
  const Eigen::Vector3d a = attitude(index);
  io::ImuSample s{a.x(), a.y(), a.z(), true};
  const Eigen::Matrix3d P = io::default_camera_from_body();
  return P * io::world_from_body(s) * P.transpose();
}

io::ImuSample MaritimeRenderer::imu(int index) const {
  const Eigen::Vector3d a = attitude(index);
  std::mt19937 rng(mix32(static_cast<std::uint32_t>(config_.seed) * 0x9e3779b1U ^ mix32(static_cast<std::uint32_t>(index) + 0x1234567U)));
  std::normal_distribution<double> noise(0.0, config_.motion.imu_noise_deg * kPi / 180.0);
  io::ImuSample s;
  s.roll_rad = a.x() + noise(rng);
  s.pitch_rad = a.y() + noise(rng);
  s.yaw_rad = a.z() + noise(rng);
  s.has_yaw = true;
  return s;
}

double MaritimeRenderer::wave_height(double x, double z, double t) const {
  double h = 0.0;
  for (const auto& w : scene_.waves) {
    double sn, cs;
    fast_sincos(w.kx * x + w.kz * z - w.omega * t + w.phase, sn, cs);
    h += w.amplitude_m * sn;
  }
  return h / (1.0 + (x * x + z * z) / (80.0 * 80.0));  // the same range fade as the rendered surface
}

void MaritimeRenderer::obstacle_pose(const MaritimeObstacle& o, int index, Eigen::Matrix3d& R, Eigen::Vector3d& t) const {
  const double time = index / config_.camera.frame_rate_hz;
  R = rotation_about_y(o.heading_rad);
  t = o.position0_m + o.velocity_mps * time;
  if (o.bobs) t.y() -= 0.8 * wave_height(t.x(), t.z(), time);
}

namespace {

/// Everything needed to shade one view of one frame.
struct FrameContext {
  const MaritimeSimConfig* config = nullptr;
  const MaritimeScene* scene = nullptr;
  const MaritimeRenderer* renderer = nullptr;
  double time_s = 0;
  double focal = 0, cx = 0, cy = 0;
  Eigen::Matrix3d R_wc;
  std::vector<Instance> instances;
};

/// Wave field with gradient, faded with range so far rays see a flat sea (and Newton stays stable).
double wave_and_gradient(const MaritimeScene& scene, double x, double z, double t, double& gx, double& gz) {
  double h = 0.0;
  gx = gz = 0.0;
  for (const auto& w : scene.waves) {
    double sn, cs;
    fast_sincos(w.kx * x + w.kz * z - w.omega * t + w.phase, sn, cs);
    h += w.amplitude_m * sn;
    gx += w.amplitude_m * cs * w.kx;
    gz += w.amplitude_m * cs * w.kz;
  }
  const double r2 = x * x + z * z;
  const double fade_w = 1.0 / (1.0 + r2 / (80.0 * 80.0));
  gx *= fade_w;
  gz *= fade_w;
  return h * fade_w;
}

/// Water hit: t along the ray (inf if the ray does not go down to the sea), with the surface gradient.
/// Newton steps start at `ratio` times the flat-plane distance (the previous pixel's ratio: neighbouring
/// rays hit nearby points, so one or two steps suffice) and `ratio` is updated.
double intersect_water(const FrameContext& ctx, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& gx, double& gz,
                       double& ratio) {
  gx = gz = 0.0;
  const double h = ctx.config->camera.height_m;
  if (d.y() <= 1e-9) return kInf;
  double t = (h - o.y()) / d.y();
  if (t <= 0) return kInf;
  if (t > 150.0) return t;  // waves faded to < 1.5 cm, far below a pixel's footprint at that range
  const double t0 = t;
  t = t0 * std::clamp(ratio, 0.5, 2.0);
  for (int it = 0; it < 4; ++it) {
    const double x = o.x() + t * d.x(), z = o.z() + t * d.z();
    const double w = wave_and_gradient(*ctx.scene, x, z, ctx.time_s, gx, gz);
    const double f = o.y() + t * d.y() - h + w;  // surface at y = h - w
    double df = d.y() + gx * d.x() + gz * d.z();
    if (df < 0.3 * d.y()) df = d.y();
    const double step = f / df;
    t = std::clamp(t - step, 0.5 * t0, 2.0 * t0);
    if (std::abs(step) < 1e-3) break;  // the gradient of the last evaluation is kept for shading
  }
  ratio = t / t0;
  return t;
}

double shore_profile(double x, std::uint32_t seed) {
  return 6.0 + 14.0 * value_noise2(x / 180.0, 0.5, seed) + 4.0 * value_noise2(x / 35.0, 1.5, seed);
}

double intersect_shore(const FrameContext& ctx, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  if (!ctx.config->sea.shore || d.z() <= 1e-9) return kInf;
  const double t = (ctx.config->sea.shore_distance_m - o.z()) / d.z();
  if (t <= 0) return kInf;
  const Eigen::Vector3d p = o + t * d;
  const double height = ctx.config->camera.height_m - p.y();
  if (height < 0 || height > shore_profile(p.x(), static_cast<std::uint32_t>(ctx.config->seed) ^ 0x5a5a5a5aU)) return kInf;
  return t;
}

/// Nearest surface along the ray. With `silhouettes`, instance k's entry is set to 1 when the ray hits
/// that obstacle in front of the water and shore, whether or not another obstacle is nearer (the
/// obstacle's unoccluded silhouette, for MaritimeObstacleTruth::visible_fraction).
Hit trace(const FrameContext& ctx, const Eigen::Vector3d& o, const Eigen::Vector3d& d, int u, int v, bool obstacles,
          double& gx, double& gz, double& ratio, std::uint8_t* silhouettes = nullptr) {
  Hit hit;
  const double tw = intersect_water(ctx, o, d, gx, gz, ratio);
  if (tw < hit.t) {
    hit.t = tw;
    hit.label = kLabelWater;
  }
  const double ts = intersect_shore(ctx, o, d);
  if (ts < hit.t) {
    hit.t = ts;
    hit.label = kLabelShore;
  }
  const double t_background = hit.t;
  for (std::size_t k = 0; k < ctx.instances.size(); ++k) {
    const Instance& inst = ctx.instances[k];
    if (!obstacles && inst.obstacle->kind != "pier") continue;
    if (!inst.screen.contains(cv::Point(u, v))) continue;
    const Eigen::Vector3d ol = inst.Rt * (o - inst.t);
    const Eigen::Vector3d dl = inst.Rt * d;
    for (const auto& part : inst.obstacle->parts) {
      double t;
      Eigen::Vector3d n;
      if (part.type == MaritimePrimitive::Type::kSphere) {
        t = intersect_sphere(ol, dl, part.centre, part.radius_m);
        if (t < hit.t) n = (ol + t * dl - part.centre).normalized();
      } else {
        t = intersect_convex(ol, dl, part.planes, n);
      }
      if (silhouettes != nullptr && t < t_background) silhouettes[k] = 1;
      if (t < hit.t) {
        hit.t = t;
        hit.label = inst.obstacle->id;
        hit.normal = inst.R * n;
        hit.instance = &inst;
        hit.part = &part;
      }
    }
  }
  return hit;
}

cv::Vec3d sky_colour(const Eigen::Vector3d& d, std::uint32_t seed) {
  const double elevation = std::asin(std::clamp(-d.y(), -1.0, 1.0));
  cv::Vec3d c = lerp(kHaze, kZenith, smoothstep(0.0, 0.7, elevation));
  // Clouds: a function of the direction only (infinitely far: zero disparity in both views).
  if (elevation > 0) {
    const double s = 1.0 / std::max(0.05, -d.y());
    const double n = value_noise2(d.x() * s * 1.5, d.z() * s * 1.5, seed) * 0.6 +
                     value_noise2(d.x() * s * 6.0, d.z() * s * 6.0, seed + 7) * 0.4;
    c = lerp(c, cv::Vec3d(0.93, 0.93, 0.93), 0.5 * smoothstep(0.45, 0.8, n));
  }
  return c;
}

cv::Vec3d water_colour(const FrameContext& ctx, const Eigen::Vector3d& p, double gx, double gz) {
  const auto& sea = ctx.config->sea;
  const double h = ctx.config->camera.height_m;
  const double r = std::hypot(p.x(), p.z());
  // Texture coordinates: lateral x and a log-compressed range zeta, in which one pixel covers about
  // r / f in both directions; octaves finer than ~3 pixels are faded out (no aliasing, so both views
  // see the same band-limited pattern).
  const double zeta = h * std::log1p(r / h);
  const double footprint = std::max(1e-4, r / ctx.focal);
  const auto seed = static_cast<std::uint32_t>(ctx.config->seed) * 0x27d4eb2dU;
  double acc = 0.0, weight = 0.0;
    double lambda = sea.texture_scale_m;
  for (int i = 0; i < 10 && lambda >= 0.01; ++i, lambda *= 0.5) {
    const double a = smoothstep(2.5, 5.0, lambda / footprint);
    if (a <= 0.0) break;
    const double w = a;  // equal weights: the fine octaves carry as much contrast as the coarse
    acc += w * (value_noise2(p.x() / lambda + 0.37 * i, zeta / lambda + 0.11 * i, seed + 97U * i) - 0.5);
    weight += w * w;
  }
  // Normalised to a constant variance whatever the number of octaves left (value noise: sd ~ 0.2).
  const double texture = weight > 0 ? acc / std::sqrt(weight) : 0.0;
  // Wave facets towards the sun are lighter (a view-independent shading of the surface normal).
  const Eigen::Vector3d n_up = Eigen::Vector3d(gx, -1.0, gz).normalized();
  const double facet = std::clamp(n_up.dot(kSunUp), 0.0, 1.0);
  cv::Vec3d c = lerp(kWater, kWaterLight, std::clamp(0.35 + 1.6 * (facet - 0.57), 0.0, 1.0));
  c *= std::max(0.05, 1.0 + 2.0 * sea.texture_contrast * texture);
  if (sea.glitter > 0) {
    const double lg = std::max(0.06, 3.5 * footprint);
    const double g = value_noise2(p.x() / lg, zeta / lg, seed ^ 0xabcdefU);
    const double threshold = 1.0 - 0.35 * sea.glitter;
    if (g > threshold) c += cv::Vec3d(1, 1, 1) * (0.8 * (g - threshold) / (1.0 - threshold));
  }
  return lerp(c, kHaze, 1.0 - std::exp(-r / sea.fog_distance_m));
}

cv::Vec3d shore_colour(const FrameContext& ctx, const Eigen::Vector3d& p, double t) {
  const auto seed = static_cast<std::uint32_t>(ctx.config->seed) ^ 0x77777777U;
  const double n = value_noise2(p.x() / 4.0, p.y() / 4.0, seed) * 0.6 + value_noise2(p.x(), p.y(), seed + 1) * 0.4;
  const cv::Vec3d c = lerp(cv::Vec3d(0.18, 0.32, 0.26), cv::Vec3d(0.35, 0.45, 0.5), n);
  return lerp(c, kHaze, 1.0 - std::exp(-t / ctx.config->sea.fog_distance_m));
}

cv::Vec3d obstacle_colour(const FrameContext& ctx, const Hit& hit, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local = hit.instance->Rt * (p - hit.instance->t);
  const auto seed = static_cast<std::uint32_t>(hit.instance->obstacle->id) * 0x3243f6a9U;
  const double n = 0.6 * value_noise3(local.x() / 0.12, local.y() / 0.12, local.z() / 0.12, seed) +
                   0.4 * value_noise3(local.x() / 0.04, local.y() / 0.04, local.z() / 0.04, seed + 1);
  const double lambert = std::max(0.0, hit.normal.dot(kSunUp));  // kSunUp points towards the sun
  const double shade = 0.45 + 0.55 * lambert;
  cv::Vec3d c = hit.part->colour_bgr * (shade * (0.7 + 0.6 * n));
  return lerp(c, kHaze, 1.0 - std::exp(-hit.t / ctx.config->sea.fog_distance_m));
}

std::uint32_t pixel_hash(std::uint32_t seed, int index, int view, int u, int v) {
  return hash3(u, v, index * 2 + view, seed);
}

cv::Rect screen_rect(const FrameContext& ctx, const Eigen::Vector3d& origin, const Instance& inst, cv::Size size) {
  // Project the bounding sphere conservatively: if its centre is near or behind the camera, use the image.
  const Eigen::Matrix3d R_cw = ctx.R_wc.transpose();
  const Eigen::Vector3d c = R_cw * (inst.t - origin);
  const double r = inst.obstacle->bound_radius_m;
  const cv::Rect full(0, 0, size.width, size.height);
  if (c.z() - r < 0.2) return full;
  const double zmin = c.z() - r;
  double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const double x = c.x() + sx * r, y = c.y() + sy * r;
      for (const double z : {zmin, c.z() + r}) {
        u0 = std::min(u0, ctx.cx + ctx.focal * x / z);
        u1 = std::max(u1, ctx.cx + ctx.focal * x / z);
        v0 = std::min(v0, ctx.cy + ctx.focal * y / z);
        v1 = std::max(v1, ctx.cy + ctx.focal * y / z);
      }
    }
  }
  const cv::Rect rect(static_cast<int>(std::floor(u0)) - 2, static_cast<int>(std::floor(v0)) - 2,
                      static_cast<int>(std::ceil(u1 - u0)) + 5, static_cast<int>(std::ceil(v1 - v0)) + 5);
  return rect & full;
}

}  // namespace

namespace {

/// Reflection and glint decals of a frame, in left-image coordinates; their boxes go to `boxes`/`kinds`.
std::vector<Decal> make_decals(const MaritimeRenderer& r, int index, const std::vector<MaritimeObstacleTruth>& obstacles,
                               std::vector<cv::Rect2d>* boxes, std::vector<std::string>* kinds) {
  const auto& config = r.config();
  std::vector<Decal> decals;
  const double f = r.focal_px(), cx = r.principal_point().x, cy = r.principal_point().y;
  const double W = config.camera.width_px, H = config.camera.height_px, h = config.camera.height_m;
  const Eigen::Matrix3d R_wc = r.world_from_camera(index);
  const Eigen::Matrix3d R_cw = R_wc.transpose();
  const auto& dist = config.distractors;
  const double B = config.camera.baseline_m;
  // Depth (camera z) of the mean water plane seen through a left pixel.
  const auto water_z = [&](double u, double v) {
    const Eigen::Vector3d d = R_wc * Eigen::Vector3d((u - cx) / f, (v - cy) / f, 1.0);
    if (d.y() <= 1e-6) return kInf;
    return h / d.y();  // camera z = t * 1 since the camera-frame ray has z = 1
  };
  // Disparity k times the water's, k from base_disparity_factor at the bottom edge to disparity_factor
  // at the top (each jittered per decal): a slanted patch of false points rising from near the water.
  const auto set_disparity = [&](Decal& d) {
    const std::uint32_t hsh = mix32(d.seed ^ 0x2545f491U);
    const double j1 = 2.0 * unit(hsh) - 1.0, j2 = 2.0 * unit(mix32(hsh)) - 1.0;
    const double k_top = dist.disparity_factor * (1.0 + dist.factor_jitter * j1);
    const double k_bottom = std::min(k_top, dist.base_disparity_factor * (1.0 + dist.factor_jitter * j2));
    double z_top = water_z(d.cx, d.cy - d.ry);
    const double z_bottom = water_z(d.cx, d.cy + d.ry);
    if (!std::isfinite(z_bottom)) return false;
    if (!std::isfinite(z_top)) z_top = z_bottom;
    d.disparity_top_px = k_top * f * B / z_top;
    d.disparity_bottom_px = k_bottom * f * B / z_bottom;
    return true;
  };
  const cv::Rect2d full(-0.5, -0.5, W, H);
  const auto add = [&](const Decal& d, const char* kind) {
    const cv::Rect2d box = cv::Rect2d(d.cx - d.rx, d.cy - d.ry, 2 * d.rx, 2 * d.ry) & full;
    if (box.width <= 1 || box.height <= 1) return;
    decals.push_back(d);
    if (boxes != nullptr) boxes->push_back(box);
    if (kinds != nullptr) kinds->emplace_back(kind);
  };
  for (const auto& ob : obstacles) {
    const MaritimeObstacle* o = nullptr;
    for (const auto& cand : r.scene().obstacles) {
      if (cand.id == ob.id) o = &cand;
    }
    if (o == nullptr || !o->has_reflection) continue;
    const double bh = std::min(ob.box_px.height, 0.5 * ob.box_px.width + 10.0);
    Decal d;
    d.cx = ob.box_px.x + 0.5 * ob.box_px.width;
    d.ry = std::max(3.0, 0.35 * bh);
    d.cy = ob.box_px.y + ob.box_px.height + d.ry + 1.0;
    d.rx = std::max(4.0, 0.42 * ob.box_px.width);
    d.colour = o->parts.front().colour_bgr * 0.8;
    d.strength = 0.85;
    d.seed = static_cast<std::uint32_t>(o->id) * 0x51ed27U + static_cast<std::uint32_t>(index / 3);
    d.glint = false;
    if (!set_disparity(d)) continue;
    add(d, "reflection");
  }
  const int life = config.distractors.glint_lifetime_frames;
  for (const auto& g : r.scene().glints) {
    if (g.first_frame > index) break;
    if (g.last_frame < index || g.first_frame + life <= index - life) continue;
    const Eigen::Vector3d c = R_cw * Eigen::Vector3d(g.x_m, h, g.z_m);
    if (c.z() < 1.0) continue;
    Decal d;
    d.cx = cx + f * c.x() / c.z();
    d.cy = cy + f * c.y() / c.z();
    d.rx = std::max(4.0, 0.5 * f * g.size_m / c.z());
    d.ry = std::max(3.0, 0.5 * d.rx);
    d.colour = cv::Vec3d(1.0, 1.0, 1.0);
    d.strength = 0.95;
    d.seed = g.texture_seed;
    d.glint = true;
    if (!set_disparity(d)) continue;
    add(d, "glint");
  }
  return decals;
}

}  // namespace

namespace {

FrameContext make_context(const MaritimeRenderer& r, const MaritimeScene& scene, int index) {
  FrameContext ctx;
  ctx.config = &r.config();
  ctx.scene = &scene;
  ctx.renderer = &r;
  ctx.time_s = index / r.config().camera.frame_rate_hz;
  ctx.focal = r.focal_px();
  ctx.cx = r.principal_point().x;
  ctx.cy = r.principal_point().y;
  ctx.R_wc = r.world_from_camera(index);
  for (const auto& o : scene.obstacles) {
    Instance inst;
    inst.obstacle = &o;
    r.obstacle_pose(o, index, inst.R, inst.t);
    inst.Rt = inst.R.transpose();
    ctx.instances.push_back(inst);
  }
  return ctx;
}

/// Per sampled column of the left view, the first row (top down) whose background ray (sea, shore,
/// pier; no other obstacles) reaches the sea; the image height when none does.
std::vector<cv::Point2d> sea_edge(FrameContext ctx) {
  const int W = ctx.config->camera.width_px, H = ctx.config->camera.height_px;
  const Eigen::Vector3d origin(0, 0, 0);
  for (auto& inst : ctx.instances) inst.screen = screen_rect(ctx, origin, inst, cv::Size(W, H));
  std::vector<cv::Point2d> edge;
  const int samples = 32;
  for (int k = 0; k <= samples; ++k) {
    const int u = static_cast<int>(std::lround(k * (W - 1.0) / samples));
    int row = H;
    for (int v = 0; v < H; ++v) {
      const Eigen::Vector3d d = (ctx.R_wc * Eigen::Vector3d((u - ctx.cx) / ctx.focal, (v - ctx.cy) / ctx.focal, 1.0)).normalized();
      double gx, gz, ratio = 1.0;
      if (trace(ctx, origin, d, u, v, false, gx, gz, ratio).label == kLabelWater) {
        row = v;
        break;
      }
    }
    edge.emplace_back(u, row);
  }
  return edge;
}

}  // namespace

// ---- ground truth -------------------------------------------------------------------------------------
MaritimeFrameTruth MaritimeRenderer::truth(int index) const {
  MaritimeFrameTruth truth;
  truth.index = index;
  truth.time_s = index / config_.camera.frame_rate_hz;
  const Eigen::Vector3d a = attitude(index);
  truth.roll_rad = a.x();
  truth.pitch_rad = a.y();
  truth.yaw_rad = a.z();
  truth.camera_height_m = config_.camera.height_m;
  const Eigen::Matrix3d R_wc = world_from_camera(index);
  const Eigen::Matrix3d R_cw = R_wc.transpose();
  const Eigen::Vector3d down_c = R_cw * Eigen::Vector3d::UnitY();
  truth.water_normal = -down_c;
  truth.water_offset_m = config_.camera.height_m;
  const double W = config_.camera.width_px, H = config_.camera.height_px;

  for (const auto& o : scene_.obstacles) {
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    obstacle_pose(o, index, R, t);
    // The water level at the obstacle: the local wave height at its centre for floating obstacles.
    const double h = config_.camera.height_m - (o.bobs ? wave_height(t.x(), t.z(), truth.time_s) : 0.0);
    // Sample the surface of the part above the mean water level (world y <= h).
    std::vector<Eigen::Vector3d> pts;
    for (const auto& part : o.parts) {
      if (part.type == MaritimePrimitive::Type::kSphere) {
        const int n_lat = 48, n_lon = 96;
        for (int i = 0; i <= n_lat; ++i) {
          const double th = kPi * i / n_lat;
          for (int j = 0; j < n_lon; ++j) {
            const double ph = 2 * kPi * j / n_lon;
            const Eigen::Vector3d local =
                part.centre + part.radius_m * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
            const Eigen::Vector3d w = R * local + t;
            if (w.y() <= h) pts.push_back(w);
          }
        }
        // The waterline circle (the silhouette's lower edge).
        const Eigen::Vector3d c_w = R * part.centre + t;
        const double dy = h - c_w.y();
        if (std::abs(dy) < part.radius_m) {
          const double rr = std::sqrt(part.radius_m * part.radius_m - dy * dy);
          for (int j = 0; j < 180; ++j) {
            const double ph = 2 * kPi * j / 180;
            pts.emplace_back(c_w.x() + rr * std::cos(ph), h, c_w.z() + rr * std::sin(ph));
          }
        }
      } else {
        // Above-water polytope: the part's planes plus y_world <= h expressed locally.
        std::vector<Eigen::Vector4d> planes = part.planes;
        const Eigen::Vector3d n_local = R.transpose() * Eigen::Vector3d::UnitY();  // world y in local
        planes.emplace_back(n_local.x(), n_local.y(), n_local.z(), t.y() - h);
        for (const auto& v : convex_vertices(planes)) pts.push_back(R * v + t);
      }
    }
    if (pts.empty()) continue;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
    double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf, nearest = kInf;
    bool any_front = false;
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      nearest = std::min(nearest, p.norm());
      const Eigen::Vector3d c = R_cw * p;
      if (c.z() < 0.05) continue;
      any_front = true;
      const double u = cx_ + focal_px_ * c.x() / c.z(), v = cy_ + focal_px_ * c.y() / c.z();
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
    }
    if (!any_front) continue;
    // Pixel centres run from 0 to W-1; the visible image spans [-0.5, W-0.5].
    const cv::Rect2d full(-0.5, -0.5, W, H);
    const cv::Rect2d raw(u0, v0, u1 - u0, v1 - v0);
    const cv::Rect2d clipped = raw & full;
    if (clipped.width <= 0 || clipped.height <= 0) continue;
    MaritimeObstacleTruth ot;
    ot.id = o.id;
    ot.kind = o.kind;
    ot.centre_m = R_cw * (0.5 * (lo + hi));
    ot.size_m = hi - lo;
    ot.box_px = clipped;
    ot.distance_m = ot.centre_m.norm();
    ot.nearest_m = nearest;
    ot.moving = o.moving;
    ot.truncated = clipped.width < raw.width - 1e-9 || clipped.height < raw.height - 1e-9;
    truth.obstacles.push_back(ot);
  }
  make_decals(*this, index, truth.obstacles, &truth.distractor_boxes, &truth.distractor_kinds);
  truth.sea_edge = sea_edge(make_context(*this, scene_, index));
  return truth;
}

MaritimeStereoFrame MaritimeRenderer::render(int index) const {
  if (index < 0) throw std::invalid_argument("MaritimeRenderer::render: frame index " + std::to_string(index) + " < 0");
  MaritimeStereoFrame out;
  out.truth = truth(index);
  out.imu = imu(index);
  const std::vector<Decal> decals = make_decals(*this, index, out.truth.obstacles, nullptr, nullptr);
  FrameContext ctx = make_context(*this, scene_, index);
  const int W = config_.camera.width_px, H = config_.camera.height_px;
  const cv::Size size(W, H);

  const auto seed = static_cast<std::uint32_t>(config_.seed);
  const double noise_sigma = config_.camera.sensor_noise;
  for (int view = 0; view < 2; ++view) {
    const Eigen::Vector3d origin = ctx.R_wc * Eigen::Vector3d(view == 0 ? 0.0 : config_.camera.baseline_m, 0, 0);
    for (auto& inst : ctx.instances) inst.screen = screen_rect(ctx, origin, inst, size);
    cv::Mat image(size, CV_8UC3), labels(size, CV_32S), depth;
    if (view == 0) depth.create(size, CV_32F);
    // Left view: per obstacle, pixels of its unoccluded silhouette and pixels where it is the nearest.
    const std::size_t n_inst = ctx.instances.size();
    // And the bounding box of the pixels where it is the nearest: (u0, v0, u1, v1), inclusive.
    std::vector<long> silhouette_px(n_inst, 0), visible_px(n_inst, 0);
    std::vector<cv::Vec4i> visible_box(n_inst, cv::Vec4i(W, H, -1, -1));
    std::mutex count_mutex;
    cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
      std::vector<std::uint8_t> marks(n_inst, 0);
      std::vector<long> sil(n_inst, 0), vis(n_inst, 0);
      std::vector<cv::Vec4i> vbox(n_inst, cv::Vec4i(W, H, -1, -1));
      for (int v = rows.start; v < rows.end; ++v) {
        auto* px = image.ptr<cv::Vec3b>(v);
        auto* lab = labels.ptr<int>(v);
        float* dep = view == 0 ? depth.ptr<float>(v) : nullptr;
        double ratio = 1.0;  // Newton start for the water hit, carried along the row
        for (int u = 0; u < W; ++u) {
          const Eigen::Vector3d dc((u - cx_) / focal_px_, (v - cy_) / focal_px_, 1.0);
          const Eigen::Vector3d d = (ctx.R_wc * dc).normalized();
          double gx = 0, gz = 0;
          if (view == 0) std::fill(marks.begin(), marks.end(), std::uint8_t{0});
          const Hit hit = trace(ctx, origin, d, u, v, true, gx, gz, ratio, view == 0 ? marks.data() : nullptr);
          if (view == 0) {
            for (std::size_t k = 0; k < n_inst; ++k) {
              sil[k] += marks[k];
              if (hit.instance == &ctx.instances[k]) {
                ++vis[k];
                cv::Vec4i& b = vbox[k];
                b[0] = std::min(b[0], u);
                b[1] = std::min(b[1], v);
                b[2] = std::max(b[2], u);
                b[3] = std::max(b[3], v);
              }
            }
          }
          cv::Vec3d c;
          if (hit.label == kLabelSky) {
            c = sky_colour(d, seed ^ 0x13572468U);
          } else {
            const Eigen::Vector3d p = origin + hit.t * d;
            if (hit.label == kLabelWater) {
              c = water_colour(ctx, p, gx, gz);
            } else if (hit.label == kLabelShore) {
              c = shore_colour(ctx, p, hit.t);
            } else {
              c = obstacle_colour(ctx, hit, p);
            }
          }
          int label = hit.label;
          if (hit.label == kLabelWater) {
            for (const auto& dec : decals) {
              const double dv = v - dec.cy;
              const double shift = view == 1 ? dec.disparity_top_px + (dec.disparity_bottom_px - dec.disparity_top_px) *
                                                                         (dv + dec.ry) / (2.0 * dec.ry)
                                             : 0.0;
              const double du = u + shift - dec.cx;
              if (std::abs(du) >= dec.rx || std::abs(dv) >= dec.ry) continue;
              const double m = 1.0 - (du * du) / (dec.rx * dec.rx) - (dv * dv) / (dec.ry * dec.ry);
              if (m <= 0) continue;
              double alpha;
              cv::Vec3d colour = dec.colour;
              if (dec.glint) {
                const double n = value_noise2(du / 1.7, dv / 1.7, dec.seed);
                alpha = dec.strength * smoothstep(0.0, 0.25, m) * smoothstep(0.3, 0.55, n);
              } else {
                const double n = 0.6 * value_noise2(du / 3.0, dv / 1.2, dec.seed) +
                                 0.4 * value_noise2(du / 1.5, dv / 2.5, dec.seed + 1);
                alpha = dec.strength * smoothstep(0.0, 0.3, m);
                colour = dec.colour * (0.3 + 1.2 * n);
              }
              c = lerp(c, colour, alpha);
              label = kLabelDistractor;
            }
          }
          if (noise_sigma > 0) {
            const std::uint32_t hh = pixel_hash(seed, index, view, u, v);
            const double n = ((hh & 0xffff) / 65535.0 + (hh >> 16) / 65535.0 - 1.0) * std::sqrt(6.0) * noise_sigma / 255.0;
            c += cv::Vec3d(n, n, n);
          }
          px[u] = cv::Vec3b(cv::saturate_cast<uchar>(c[0] * 255.0), cv::saturate_cast<uchar>(c[1] * 255.0),
                            cv::saturate_cast<uchar>(c[2] * 255.0));
          lab[u] = label;
          if (dep != nullptr) {
            dep[u] = hit.label == kLabelSky ? std::numeric_limits<float>::infinity()
                                            : static_cast<float>(hit.t * (ctx.R_wc.transpose() * d).z());
          }
        }
      }
      const std::lock_guard<std::mutex> lock(count_mutex);
      for (std::size_t k = 0; k < n_inst; ++k) {
        silhouette_px[k] += sil[k];
        visible_px[k] += vis[k];
        for (int c = 0; c < 2; ++c) visible_box[k][c] = std::min(visible_box[k][c], vbox[k][c]);
        for (int c = 2; c < 4; ++c) visible_box[k][c] = std::max(visible_box[k][c], vbox[k][c]);
      }
    });
    if (view == 0) {
      for (auto& ot : out.truth.obstacles) {
        for (std::size_t k = 0; k < n_inst; ++k) {
          if (ctx.instances[k].obstacle->id != ot.id) continue;
          ot.silhouette_px = silhouette_px[k];
          ot.visible_fraction = silhouette_px[k] > 0 ? static_cast<double>(visible_px[k]) / silhouette_px[k] : 0.0;
          const cv::Vec4i& b = visible_box[k];
          ot.visible_box_px = b[2] >= b[0] ? cv::Rect2d(b[0], b[1], b[2] - b[0] + 1, b[3] - b[1] + 1) : cv::Rect2d();
        }
      }
      out.left = image;
      out.left_labels = labels;
      out.left_depth_m = depth;
    } else {
      out.right = image;
      out.right_labels = labels;
    }
  }

  return out;
}

// ---- raw cameras ---------------------------------------------------------------------------------------
MaritimeRawCameras::MaritimeRawCameras(const MaritimeRenderer& renderer) {
  const auto& config = renderer.config();
  const io::StereoCalibration ideal = renderer.calibration();
  const double f = renderer.focal_px(), W = config.camera.width_px, H = config.camera.height_px;
  const double B = config.camera.baseline_m;
  const Eigen::Matrix3d G =
      Eigen::AngleAxisd(config.output.raw_rotation_deg * kPi / 180.0, Eigen::Vector3d(0.3, 1.0, 0.2).normalized())
          .toRotationMatrix();
  cv::Mat Gcv, GtCv;
  cv::eigen2cv(G, Gcv);
  cv::eigen2cv(Eigen::Matrix3d(G.transpose()), GtCv);
  io::StereoCalibration& c = calibration_;
  c.M1 = (cv::Mat_<double>(3, 3) << 1.08 * f, 0, 0.5 * (W - 1) + 0.01 * W, 0, 1.08 * f, 0.5 * (H - 1) - 0.008 * H, 0, 0, 1);
  c.M2 = (cv::Mat_<double>(3, 3) << 1.08 * f, 0, 0.5 * (W - 1) - 0.006 * W, 0, 1.08 * f, 0.5 * (H - 1) + 0.005 * H, 0, 0, 1);
  const double k1 = config.output.raw_distortion_k1;
  c.D1 = (cv::Mat_<double>(1, 5) << k1, -0.3 * k1, 0.0, 0.0, 0.0);
  c.D2 = (cv::Mat_<double>(1, 5) << 0.9 * k1, -0.25 * k1, 0.0, 0.0, 0.0);
  c.R = Gcv * Gcv;
  c.T = -Gcv * (cv::Mat_<double>(3, 1) << B, 0.0, 0.0);
  c.image_size = ideal.image_size;
  c.R1 = Gcv.clone();
  c.R2 = GtCv.clone();
  c.P1 = cv::Mat::zeros(3, 4, CV_64F);
  ideal.M1.copyTo(c.P1(cv::Rect(0, 0, 3, 3)));
  c.P2 = c.P1.clone();
  c.P2.at<double>(0, 3) = -f * B;
  // For every raw pixel, where its ray lands in the rectified view: undistort, rotate by R_k, project.
  std::vector<cv::Point2f> raw;
  raw.reserve(static_cast<std::size_t>(W * H));
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) raw.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  const auto build = [&](const cv::Mat& M, const cv::Mat& D, const cv::Mat& Rk, cv::Mat& mx, cv::Mat& my) {
    std::vector<cv::Point2f> rect;
    cv::undistortPoints(raw, rect, M, D, Rk, ideal.M1,
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-6));
    mx.create(c.image_size, CV_32F);
    my.create(c.image_size, CV_32F);
    for (int v = 0; v < c.image_size.height; ++v) {
      for (int u = 0; u < c.image_size.width; ++u) {
        const auto& p = rect[static_cast<std::size_t>(v) * c.image_size.width + u];
        mx.at<float>(v, u) = p.x;
        my.at<float>(v, u) = p.y;
      }
    }
  };
  build(c.M1, c.D1, c.R1, map1x_, map1y_);
  build(c.M2, c.D2, c.R2, map2x_, map2y_);
}

void MaritimeRawCameras::distort(const cv::Mat& left_rectified, const cv::Mat& right_rectified, cv::Mat& left_raw,
                                 cv::Mat& right_raw) const {
  cv::remap(left_rectified, left_raw, map1x_, map1y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(right_rectified, right_raw, map2x_, map2y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

}  // namespace tidewatch::sim
