#include "tidewatch/sim/underwater_world.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>
#include <stdexcept>
#include <utility>

namespace tidewatch::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-12;

// ---- small geometry helpers ---------------------------------------------------------------------

// Smallest root > 0 of a s^2 + 2 b s + c = 0 that passes `accept`, or +inf. Tries both roots.
template <class Accept>
double quadratic_hit(double a, double b, double c, double max_s, Accept accept) {
  if (std::abs(a) < kEps) {
    if (std::abs(b) < kEps) return kInfinity;
    const double s = -c / (2.0 * b);
    return (s > 0.0 && s <= max_s && accept(s)) ? s : kInfinity;
  }
  const double disc = b * b - a * c;
  if (disc < 0.0) return kInfinity;
  const double root = std::sqrt(disc);
  double s0 = (-b - root) / a;
  double s1 = (-b + root) / a;
  if (s0 > s1) std::swap(s0, s1);
  if (s0 > 0.0 && s0 <= max_s && accept(s0)) return s0;
  if (s1 > 0.0 && s1 <= max_s && accept(s1)) return s1;
  return kInfinity;
}

// Signed distance from point q to a convex polygon (vertices counter-clockwise).
double polygon_sdf(const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& v) {
  double best = kInfinity;
  bool inside = true;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d& b = v[(i + 1) % v.size()];
    const Eigen::Vector2d e = b - a;
    const Eigen::Vector2d w = q - a;
    const double h = std::clamp(w.dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (w - e * h).norm());
    if (e.x() * w.y() - e.y() * w.x() < 0.0) inside = false;
  }
  return inside ? -best : best;
}

// Signed distance to an axis-aligned 2D box given centre and half sizes.
double box2_sdf(double x, double y, double cx, double cy, double hx, double hy) {
  const double dx = std::abs(x - cx) - hx;
  const double dy = std::abs(y - cy) - hy;
  const double outside = std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
  return outside + std::min(std::max(dx, dy), 0.0);
}

Eigen::Vector3d rotate_z(const Eigen::Vector3d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// ---- deterministic hashing for procedural textures ---------------------------------------------

inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t seed) {
  std::uint32_t h = seed * 0x9E3779B1u;
  h ^= static_cast<std::uint32_t>(x) * 0x85EBCA77u;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<std::uint32_t>(y) * 0xC2B2AE3Du;
  h = (h << 17) | (h >> 15);
  h ^= static_cast<std::uint32_t>(z) * 0x27D4EB2Fu;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}
inline double unit(std::uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }

// Trilinear value noise in [0, 1].
double value_noise(const Eigen::Vector3d& p, std::uint32_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy),
             iz = static_cast<std::int32_t>(fz);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  auto lerp = [](double u, double v, double t) { return u + (v - u) * t; };
  if (tz == 0.0) {  // on a lattice plane (the seabed): 2D noise, four corners
    const double a = unit(hash3(ix, iy, iz, seed)), b = unit(hash3(ix + 1, iy, iz, seed));
    const double c0 = unit(hash3(ix, iy + 1, iz, seed)), d = unit(hash3(ix + 1, iy + 1, iz, seed));
    return lerp(lerp(a, b, tx), lerp(c0, d, tx), ty);
  }
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = unit(hash3(ix + a, iy + b, iz + d, seed));
  const double x00 = lerp(c[0][0][0], c[1][0][0], tx), x10 = lerp(c[0][1][0], c[1][1][0], tx);
  const double x01 = lerp(c[0][0][1], c[1][0][1], tx), x11 = lerp(c[0][1][1], c[1][1][1], tx);
  return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
}

}  // namespace

const char* to_string(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::Sphere: return "sphere";
    case PrimitiveKind::Cylinder: return "cylinder";
    case PrimitiveKind::Box: return "box";
    case PrimitiveKind::Cone: return "cone";
    case PrimitiveKind::Tube: return "tube";
  }
  return "?";
}

// ---- primitives ---------------------------------------------------------------------------------

Primitive Primitive::sphere(const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& albedo,
                            std::string label) {
  if (!(radius > 0.0)) throw std::invalid_argument("Primitive::sphere: radius_m must be > 0");
  Primitive p;
  p.kind = PrimitiveKind::Sphere;
  p.centre_m = centre;
  p.radius_m = radius;
  p.albedo_bgr = albedo;
  p.label = std::move(label);
  return p;
}

Primitive Primitive::cylinder(const Eigen::Vector2d& axis_xy, double z0, double height, double radius,
                              const Eigen::Vector3d& albedo, std::string label) {
  if (!(radius > 0.0 && height > 0.0)) throw std::invalid_argument("Primitive::cylinder: radius and height must be > 0");
  Primitive p;
  p.kind = PrimitiveKind::Cylinder;
  p.centre_m = {axis_xy.x(), axis_xy.y(), z0};
  p.height_m = height;
  p.radius_m = radius;
  p.albedo_bgr = albedo;
  p.label = std::move(label);
  return p;
}

Primitive Primitive::box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, double yaw,
                         const Eigen::Vector3d& albedo, std::string label) {
  if (!(half.minCoeff() > 0.0)) throw std::invalid_argument("Primitive::box: half extents must be > 0");
  Primitive p;
  p.kind = PrimitiveKind::Box;
  p.centre_m = centre;
  p.half_extents_m = half;
  p.yaw_rad = yaw;
  p.albedo_bgr = albedo;
  p.label = std::move(label);
  return p;
}

Primitive Primitive::cone(const Eigen::Vector3d& base, double base_radius, double height,
                          const Eigen::Vector3d& albedo, std::string label) {
  if (!(base_radius > 0.0 && height > 0.0)) throw std::invalid_argument("Primitive::cone: radius and height must be > 0");
  Primitive p;
  p.kind = PrimitiveKind::Cone;
  p.centre_m = base;
  p.radius_m = base_radius;
  p.height_m = height;
  p.albedo_bgr = albedo;
  p.label = std::move(label);
  return p;
}

Primitive Primitive::tube(const Eigen::Vector2d& axis_xy, double z0, double height, double inner, double outer,
                          const Eigen::Vector3d& albedo, std::string label) {
  if (!(inner > 0.0 && outer > inner && height > 0.0)) {
    throw std::invalid_argument("Primitive::tube: expected 0 < inner_radius_m < outer_radius_m and height > 0");
  }
  Primitive p;
  p.kind = PrimitiveKind::Tube;
  p.centre_m = {axis_xy.x(), axis_xy.y(), z0};
  p.height_m = height;
  p.radius_m = inner;
  p.outer_radius_m = outer;
  p.albedo_bgr = albedo;
  p.label = std::move(label);
  return p;
}

void Primitive::bounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
  const Eigen::Vector3d& c = centre_m;
  switch (kind) {
    case PrimitiveKind::Sphere:
      *lo = c.array() - radius_m;
      *hi = c.array() + radius_m;
      return;
    case PrimitiveKind::Cylinder:
    case PrimitiveKind::Cone: {
      *lo = Eigen::Vector3d(c.x() - radius_m, c.y() - radius_m, c.z());
      *hi = Eigen::Vector3d(c.x() + radius_m, c.y() + radius_m, c.z() + height_m);
      return;
    }
    case PrimitiveKind::Tube: {
      *lo = Eigen::Vector3d(c.x() - outer_radius_m, c.y() - outer_radius_m, c.z());
      *hi = Eigen::Vector3d(c.x() + outer_radius_m, c.y() + outer_radius_m, c.z() + height_m);
      return;
    }
    case PrimitiveKind::Box: {
      const double cs = std::abs(std::cos(yaw_rad)), sn = std::abs(std::sin(yaw_rad));
      const Eigen::Vector3d ext(cs * half_extents_m.x() + sn * half_extents_m.y(),
                                sn * half_extents_m.x() + cs * half_extents_m.y(), half_extents_m.z());
      *lo = c - ext;
      *hi = c + ext;
      return;
    }
  }
}

namespace {
// Rotation about +z by the angle with cosine cs and sine sn.
inline Eigen::Vector3d rotate_cs(const Eigen::Vector3d& v, double cs, double sn) {
  return {cs * v.x() - sn * v.y(), sn * v.x() + cs * v.y(), v.z()};
}

// intersect() with the box yaw's cosine and sine given (the world caches them per primitive).
double intersect_impl(const Primitive& p, double cs, double sn, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      double max_s, Eigen::Vector3d* normal) {
  const Eigen::Vector3d& c = p.centre_m;
  switch (p.kind) {
    case PrimitiveKind::Sphere: {
      const Eigen::Vector3d oc = o - c;
      const double cc = oc.squaredNorm() - p.radius_m * p.radius_m;
      if (cc <= 0.0) {
        if (normal) *normal = oc.norm() > kEps ? Eigen::Vector3d(oc.normalized()) : Eigen::Vector3d::UnitZ();
        return 0.0;
      }
      const double b = oc.dot(d);
      if (b >= 0.0) return kInfinity;  // moving away
      const double disc = b * b - cc;
      if (disc < 0.0) return kInfinity;
      const double s = -b - std::sqrt(disc);
      if (s <= 0.0 || s > max_s) return kInfinity;
      if (normal) *normal = (oc + s * d) / p.radius_m;
      return s;
    }
    case PrimitiveKind::Cylinder: {
      const double ox = o.x() - c.x(), oy = o.y() - c.y();
      const double z0 = c.z(), z1 = c.z() + p.height_m, r2 = p.radius_m * p.radius_m;
      const double cc = ox * ox + oy * oy - r2;
      if (cc <= 0.0 && o.z() >= z0 && o.z() <= z1) {
        if (normal) *normal = Eigen::Vector3d::UnitZ();
        return 0.0;
      }
      double best = kInfinity;
      Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
      if (cc > 0.0) {  // entry through the side
        const double a = d.x() * d.x() + d.y() * d.y();
        const double b = ox * d.x() + oy * d.y();
        if (a > kEps && b < 0.0) {
          const double disc = b * b - a * cc;
          if (disc >= 0.0) {
            const double s = (-b - std::sqrt(disc)) / a;
            const double z = o.z() + s * d.z();
            if (s > 0.0 && s <= max_s && z >= z0 && z <= z1) {
              best = s;
              n = Eigen::Vector3d((ox + s * d.x()) / p.radius_m, (oy + s * d.y()) / p.radius_m, 0.0);
            }
          }
        }
      }
      if (std::abs(d.z()) > kEps) {  // entry through a cap
        const double zc = o.z() > z1 ? z1 : (o.z() < z0 ? z0 : std::nan(""));
        if (!std::isnan(zc)) {
          const double s = (zc - o.z()) / d.z();
          const double x = ox + s * d.x(), y = oy + s * d.y();
          if (s > 0.0 && s < best && s <= max_s && x * x + y * y <= r2) {
            best = s;
            n = Eigen::Vector3d(0.0, 0.0, zc == z1 ? 1.0 : -1.0);
          }
        }
      }
      if (normal && best < kInfinity) *normal = n;
      return best;
    }
    case PrimitiveKind::Box: {
      const Eigen::Vector3d lo = rotate_cs(o - c, cs, -sn);
      const Eigen::Vector3d ld = rotate_cs(d, cs, -sn);
      const Eigen::Vector3d& h = p.half_extents_m;
      double t_near = -kInfinity, t_far = kInfinity;
      int axis = -1;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(ld[i]) < kEps) {
          if (std::abs(lo[i]) > h[i]) return kInfinity;
          continue;
        }
        double t0 = (-h[i] - lo[i]) / ld[i];
        double t1 = (h[i] - lo[i]) / ld[i];
        if (t0 > t1) std::swap(t0, t1);
        if (t0 > t_near) {
          t_near = t0;
          axis = i;
        }
        t_far = std::min(t_far, t1);
      }
      if (t_near > t_far || t_far < 0.0) return kInfinity;
      if (t_near <= 0.0) {  // inside (all slabs contain the origin)
        if (normal) *normal = Eigen::Vector3d::UnitZ();
        return 0.0;
      }
      if (t_near > max_s) return kInfinity;
      if (normal) {
        Eigen::Vector3d ln = Eigen::Vector3d::Zero();
        ln[axis] = ld[axis] > 0.0 ? -1.0 : 1.0;
        *normal = rotate_cs(ln, cs, sn);
      }
      return t_near;
    }
    case PrimitiveKind::Cone: {
      const double ox = o.x() - c.x(), oy = o.y() - c.y();
      const double z0 = c.z(), za = c.z() + p.height_m;
      const double k = p.radius_m / p.height_m, k2 = k * k;
      const double wa = za - o.z();  // height of the apex above the origin
      const double r_o = std::hypot(ox, oy);
      if (o.z() >= z0 && o.z() <= za && r_o <= k * wa) {
        if (normal) *normal = Eigen::Vector3d::UnitZ();
        return 0.0;
      }
      double best = kInfinity;
      Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
      const double a = d.x() * d.x() + d.y() * d.y() - k2 * d.z() * d.z();
      const double b = ox * d.x() + oy * d.y() + k2 * wa * d.z();
      const double cc = ox * ox + oy * oy - k2 * wa * wa;
      const double s_side = quadratic_hit(a, b, cc, max_s, [&](double s) {
        const double z = o.z() + s * d.z();
        return z >= z0 && z <= za;
      });
      if (s_side < best) {
        best = s_side;
        const double x = ox + s_side * d.x(), y = oy + s_side * d.y(), w = za - (o.z() + s_side * d.z());
        n = Eigen::Vector3d(x, y, k2 * w).normalized();
      }
      if (o.z() < z0 && d.z() > kEps) {
        const double s = (z0 - o.z()) / d.z();
        const double x = ox + s * d.x(), y = oy + s * d.y();
        if (s > 0.0 && s < best && s <= max_s && x * x + y * y <= p.radius_m * p.radius_m) {
          best = s;
          n = -Eigen::Vector3d::UnitZ();
        }
      }
      if (normal && best < kInfinity) *normal = n;
      return best;
    }
    case PrimitiveKind::Tube: {
      const double ox = o.x() - c.x(), oy = o.y() - c.y();
      const double z0 = c.z(), z1 = c.z() + p.height_m;
      const double ri = p.radius_m, ro = p.outer_radius_m;
      const double r_o = std::hypot(ox, oy);
      if (r_o >= ri && r_o <= ro && o.z() >= z0 && o.z() <= z1) {
        if (normal) *normal = Eigen::Vector3d::UnitZ();
        return 0.0;
      }
      // Not convex: the first boundary point along the ray over every surface piece is the entry.
      double best = kInfinity;
      Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
      const double a = d.x() * d.x() + d.y() * d.y();
      const double b = ox * d.x() + oy * d.y();
      auto z_ok = [&](double s) {
        const double z = o.z() + s * d.z();
        return z >= z0 && z <= z1;
      };
      for (int which = 0; which < 2; ++which) {
        const double r = which == 0 ? ri : ro;
        const double s = quadratic_hit(a, b, ox * ox + oy * oy - r * r, std::min(max_s, best), z_ok);
        if (s < best) {
          best = s;
          const Eigen::Vector3d radial((ox + s * d.x()) / r, (oy + s * d.y()) / r, 0.0);
          n = which == 0 ? Eigen::Vector3d(-radial) : radial;
        }
      }
      if (std::abs(d.z()) > kEps) {
        for (const double zc : {z0, z1}) {
          const double s = (zc - o.z()) / d.z();
          if (!(s > 0.0 && s < best && s <= max_s)) continue;
          const double rr = std::hypot(ox + s * d.x(), oy + s * d.y());
          if (rr >= ri && rr <= ro) {
            best = s;
            n = Eigen::Vector3d(0.0, 0.0, zc == z1 ? 1.0 : -1.0);
          }
        }
      }
      if (normal && best < kInfinity) *normal = n;
      return best;
    }
  }
  return kInfinity;
}

}  // namespace

double intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                 Eigen::Vector3d* normal) {
  return intersect_impl(p, std::cos(p.yaw_rad), std::sin(p.yaw_rad), o, d, max_s, normal);
}

double signed_distance(const Primitive& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d& c = p.centre_m;
  switch (p.kind) {
    case PrimitiveKind::Sphere:
      return (q - c).norm() - p.radius_m;
    case PrimitiveKind::Box: {
      const Eigen::Vector3d l = rotate_z(q - c, -p.yaw_rad);
      const Eigen::Vector3d dq = l.cwiseAbs() - p.half_extents_m;
      return dq.cwiseMax(0.0).norm() + std::min(dq.maxCoeff(), 0.0);
    }
    case PrimitiveKind::Cylinder: {
      const double r = std::hypot(q.x() - c.x(), q.y() - c.y());
      return box2_sdf(r, q.z(), 0.0, c.z() + 0.5 * p.height_m, p.radius_m, 0.5 * p.height_m);
    }
    case PrimitiveKind::Tube: {
      const double r = std::hypot(q.x() - c.x(), q.y() - c.y());
      return box2_sdf(r, q.z(), 0.5 * (p.radius_m + p.outer_radius_m), c.z() + 0.5 * p.height_m,
                      0.5 * (p.outer_radius_m - p.radius_m), 0.5 * p.height_m);
    }
    case PrimitiveKind::Cone: {
      // The solid of revolution of the triangle (0, z0), (R, z0), (0, z0 + h) in the (r, z) half plane:
      // distance in 3D equals distance in that plane; the mirrored triangle is symmetric, so use it.
      const double r = std::hypot(q.x() - c.x(), q.y() - c.y());
      const std::vector<Eigen::Vector2d> tri = {
          {-p.radius_m, c.z()}, {p.radius_m, c.z()}, {0.0, c.z() + p.height_m}};
      return polygon_sdf(Eigen::Vector2d(r, q.z()), tri);
    }
  }
  return kInfinity;
}

// ---- corridor path ------------------------------------------------------------------------------

CorridorPath CorridorPath::from_seed(std::uint64_t seed, double z_m) {
  std::mt19937_64 rng(seed ^ 0x5EEDC0FFEEULL);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  CorridorPath p;
  p.z_m = z_m;
  p.phase_rad = phase(rng);
  p.phase2_rad = phase(rng);
  p.z_phase_rad = phase(rng);
  return p;
}

Eigen::Vector3d CorridorPath::at(double x) const {
  const double y = amplitude_m * std::sin(2.0 * kPi * x / wavelength_m + phase_rad) +
                   amplitude2_m * std::sin(2.0 * kPi * x / wavelength2_m + phase2_rad);
  const double z = z_m + z_amplitude_m * std::sin(2.0 * kPi * x / z_wavelength_m + z_phase_rad);
  return {x, y, z};
}

double CorridorPath::heading_rad(double x) const {
  const double dy = amplitude_m * 2.0 * kPi / wavelength_m * std::cos(2.0 * kPi * x / wavelength_m + phase_rad) +
                    amplitude2_m * 2.0 * kPi / wavelength2_m * std::cos(2.0 * kPi * x / wavelength2_m + phase2_rad);
  return std::atan(dy);
}

double CorridorPath::climb_rad(double x) const {
  return std::atan(z_amplitude_m * 2.0 * kPi / z_wavelength_m *
                   std::cos(2.0 * kPi * x / z_wavelength_m + z_phase_rad));
}

// ---- the world ----------------------------------------------------------------------------------

UnderwaterWorld::UnderwaterWorld(std::vector<Primitive> primitives, Seabed seabed, double surface_z_m)
    : primitives_(std::move(primitives)), seabed_(seabed), surface_z_m_(surface_z_m) {
  build_grid();
}

void UnderwaterWorld::build_grid() {
  yaw_cos_.resize(primitives_.size());
  yaw_sin_.resize(primitives_.size());
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    yaw_cos_[i] = std::cos(primitives_[i].yaw_rad);
    yaw_sin_[i] = std::sin(primitives_[i].yaw_rad);
  }
  grid_nx_ = grid_ny_ = 0;
  cell_start_.clear();
  cell_items_.clear();
  if (primitives_.empty()) return;
  Eigen::Vector3d lo_all = Eigen::Vector3d::Constant(kInfinity), hi_all = -lo_all;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes(primitives_.size());
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    primitives_[i].bounds(&boxes[i].first, &boxes[i].second);
    lo_all = lo_all.cwiseMin(boxes[i].first);
    hi_all = hi_all.cwiseMax(boxes[i].second);
  }
  const double extent = std::max(hi_all.x() - lo_all.x(), hi_all.y() - lo_all.y());
  // Cells of at most 2 m (finer for small worlds such as the pool), and at most 1024 per axis.
  cell_m_ = std::max({0.25, std::min(2.0, extent / 8.0), extent / 1024.0});
  grid_x0_ = lo_all.x();
  grid_y0_ = lo_all.y();
  grid_nx_ = std::max(1, static_cast<int>(std::ceil((hi_all.x() - lo_all.x()) / cell_m_)) + 1);
  grid_ny_ = std::max(1, static_cast<int>(std::ceil((hi_all.y() - lo_all.y()) / cell_m_)) + 1);
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(grid_nx_) * grid_ny_);
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    const int x0 = std::clamp(static_cast<int>(std::floor((boxes[i].first.x() - grid_x0_) / cell_m_)), 0, grid_nx_ - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor((boxes[i].second.x() - grid_x0_) / cell_m_)), 0, grid_nx_ - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor((boxes[i].first.y() - grid_y0_) / cell_m_)), 0, grid_ny_ - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor((boxes[i].second.y() - grid_y0_) / cell_m_)), 0, grid_ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells[static_cast<std::size_t>(y) * grid_nx_ + x].push_back(static_cast<int>(i));
  }
  cell_start_.resize(cells.size() + 1);
  cell_start_[0] = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    cell_items_.insert(cell_items_.end(), cells[k].begin(), cells[k].end());
    cell_start_[k + 1] = static_cast<int>(cell_items_.size());
  }
}

namespace {
// Distance along the ray to the seabed plane (0 when starting below it), +inf if it is not hit.
inline double seabed_distance(const Seabed& seabed, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  if (!seabed.enabled) return kInfinity;
  if (o.z() <= seabed.z_m) return 0.0;
  if (d.z() < -kEps) return (seabed.z_m - o.z()) / d.z();
  return kInfinity;
}

inline void finish_hit(bool found, double best, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* hit) {
  if (!hit) return;
  if (found) {
    hit->distance_m = best;
    hit->point_m = o + best * d;
  } else {
    hit->distance_m = kInfinity;
    hit->primitive = -1;
    hit->seabed = false;
  }
}
}  // namespace

double UnderwaterWorld::cast_candidates(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const int* candidates,
                                        int count, Hit* hit, double max_distance, const float* lower_bounds) const {
  double best = max_distance;
  bool found = false;
  if (hit) {
    hit->primitive = -1;
    hit->seabed = false;
    hit->normal = Eigen::Vector3d::UnitZ();
  }
  const double sb = seabed_distance(seabed_, o, d);
  if (sb < kInfinity && sb <= best) {
    best = sb;
    found = true;
    if (hit) hit->seabed = true;
  }
  Eigen::Vector3d n;
  for (int k = 0; k < count; ++k) {
    if (lower_bounds && lower_bounds[k] > best) break;
    const int i = candidates[k];
    const double s = intersect_impl(primitives_[i], yaw_cos_[i], yaw_sin_[i], o, d, best, hit ? &n : nullptr);
    if (s < best || (!found && s < kInfinity && s <= best)) {
      best = s;
      found = true;
      if (hit) {
        hit->primitive = i;
        hit->seabed = false;
        hit->normal = n;
      }
    }
  }
  finish_hit(found, best, o, d, hit);
  return found ? best : kInfinity;
}

double UnderwaterWorld::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* hit,
                             double max_distance) const {
  double best = max_distance;
  bool found = false;
  if (hit) {
    hit->primitive = -1;
    hit->seabed = false;
  }
  {
    const double sb = seabed_distance(seabed_, o, d);
    if (sb < kInfinity && sb <= best) {
      best = sb;
      found = true;
      if (hit) {
        hit->seabed = true;
        hit->normal = Eigen::Vector3d::UnitZ();
      }
    }
  }
  if (grid_nx_ > 0) {
    Eigen::Vector3d n;
    auto test_cell = [&](int cx, int cy) {
      const std::size_t k = static_cast<std::size_t>(cy) * grid_nx_ + cx;
      for (int j = cell_start_[k]; j < cell_start_[k + 1]; ++j) {
        const int i = cell_items_[j];
        const double s = intersect_impl(primitives_[i], yaw_cos_[i], yaw_sin_[i], o, d, best, hit ? &n : nullptr);
        if (s < best || (!found && s < kInfinity && s <= best)) {
          best = s;
          found = true;
          if (hit) {
            hit->primitive = i;
            hit->seabed = false;
            hit->normal = n;
          }
        }
      }
    };
    const double gx1 = grid_x0_ + grid_nx_ * cell_m_, gy1 = grid_y0_ + grid_ny_ * cell_m_;
    // Clip the ray's xy projection to the grid rectangle.
    double s_in = 0.0, s_out = best;
    bool miss = false;
    const double lo[2] = {grid_x0_, grid_y0_}, hi[2] = {gx1, gy1};
    for (int a = 0; a < 2 && !miss; ++a) {
      const double oa = o[a], da = d[a];
      if (std::abs(da) < kEps) {
        if (oa < lo[a] || oa > hi[a]) miss = true;
        continue;
      }
      double t0 = (lo[a] - oa) / da, t1 = (hi[a] - oa) / da;
      if (t0 > t1) std::swap(t0, t1);
      s_in = std::max(s_in, t0);
      s_out = std::min(s_out, t1);
    }
    if (!miss && s_in <= s_out) {
      const Eigen::Vector3d p = o + s_in * d;
      int cx = std::clamp(static_cast<int>(std::floor((p.x() - grid_x0_) / cell_m_)), 0, grid_nx_ - 1);
      int cy = std::clamp(static_cast<int>(std::floor((p.y() - grid_y0_) / cell_m_)), 0, grid_ny_ - 1);
      const int step_x = d.x() > 0.0 ? 1 : -1, step_y = d.y() > 0.0 ? 1 : -1;
      const bool move_x = std::abs(d.x()) >= kEps, move_y = std::abs(d.y()) >= kEps;
      double next_x = move_x ? (grid_x0_ + (cx + (step_x > 0 ? 1 : 0)) * cell_m_ - o.x()) / d.x() : kInfinity;
      double next_y = move_y ? (grid_y0_ + (cy + (step_y > 0 ? 1 : 0)) * cell_m_ - o.y()) / d.y() : kInfinity;
      const double delta_x = move_x ? cell_m_ / std::abs(d.x()) : kInfinity;
      const double delta_y = move_y ? cell_m_ / std::abs(d.y()) : kInfinity;
      while (true) {
        test_cell(cx, cy);
        const double cell_exit = std::min(next_x, next_y);
        if (best <= cell_exit || cell_exit >= s_out) break;
        if (next_x < next_y) {
          cx += step_x;
          next_x += delta_x;
          if (cx < 0 || cx >= grid_nx_) break;
        } else {
          cy += step_y;
          next_y += delta_y;
          if (cy < 0 || cy >= grid_ny_) break;
        }
      }
    }
  }
  finish_hit(found, best, o, d, hit);
  return found ? best : kInfinity;
}

double UnderwaterWorld::clearance_m(const Eigen::Vector3d& p) const {
  double best = kInfinity;
  if (seabed_.enabled) best = p.z() - seabed_.z_m;
  for (const auto& prim : primitives_) best = std::min(best, signed_distance(prim, p));
  return best;
}

bool UnderwaterWorld::collides(const Eigen::Vector3d& centre, double radius_m) const {
  return clearance_m(centre) <= radius_m;
}

int UnderwaterWorld::nearest(const Eigen::Vector3d& p, double* distance_m) const {
  double best = kInfinity;
  int index = -1;
  if (seabed_.enabled) best = p.z() - seabed_.z_m;
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    const double s = signed_distance(primitives_[i], p);
    if (s < best) {
      best = s;
      index = static_cast<int>(i);
    }
  }
  if (distance_m) *distance_m = best;
  return index;
}

Eigen::Vector3d UnderwaterWorld::albedo_at(const Hit& hit, bool textured) const {
  const Eigen::Vector3d& q = hit.point_m;
  if (hit.seabed && !textured) return seabed_.albedo_bgr;
  if (hit.seabed) {
    if (seabed_.style == Seabed::Style::White) {
      return seabed_.albedo_bgr * (0.97 + 0.06 * value_noise(q * 3.0, 7u));
    }
    // Sediment: mottled mud (2D noise: the seabed is a plane) plus one possible stone per 0.7 m cell.
    Eigen::Vector3d a = seabed_.albedo_bgr * (0.6 + 0.8 * value_noise(Eigen::Vector3d(q.x() * 1.7, q.y() * 1.7, 0.0), 11u));
    constexpr double kCell = 0.7;
    const double fx = std::floor(q.x() / kCell), fy = std::floor(q.y() / kCell);
    const std::uint32_t h = hash3(static_cast<std::int32_t>(fx), static_cast<std::int32_t>(fy), 0, 23u);
    if ((h & 3u) != 0u) {  // 3 of 4 cells have a stone
      const double cx = (fx + 0.3 + 0.4 * unit(hash3(static_cast<std::int32_t>(fx), 1, 5, h))) * kCell;
      const double cy = (fy + 0.3 + 0.4 * unit(hash3(static_cast<std::int32_t>(fy), 2, 9, h))) * kCell;
      const double r = kCell * (0.12 + 0.16 * unit(h * 2654435761u));
      const double dx = q.x() - cx, dy = q.y() - cy;
      if (dx * dx + dy * dy < r * r) {
        const double shade = 0.3 + 1.2 * unit(h ^ 0xA5A5A5A5u);
        a = Eigen::Vector3d(0.05, 0.06, 0.07) * shade;
      }
    }
    return a;
  }
  if (hit.primitive < 0) return Eigen::Vector3d::Zero();
  const Primitive& p = primitives_[hit.primitive];
  if (p.texture_amplitude <= 0.0 || !textured) return p.albedo_bgr;
  const double n = value_noise(q * 2.3, static_cast<std::uint32_t>(hit.primitive) * 31u + 3u);
  return p.albedo_bgr * (1.0 + p.texture_amplitude * (2.0 * n - 1.0));
}

// ---- scene factories ----------------------------------------------------------------------------

namespace {

// Albedo palette (B, G, R): most surfaces have a dark G or B channel, as the UDCP prior assumes.
Eigen::Vector3d draw_albedo(std::mt19937_64& rng, double bright_fraction) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) < bright_fraction) {
    const double v = 0.45 + 0.3 * u(rng);  // pale sandstone / painted concrete: bright in every channel
    return Eigen::Vector3d(v * 0.95, v, v * 1.05);
  }
  static const Eigen::Vector3d kPalette[] = {
      {0.04, 0.06, 0.08},  // dark rock
      {0.06, 0.07, 0.07},  // basalt
      {0.03, 0.16, 0.10},  // green algae (B dark)
      {0.04, 0.10, 0.20},  // brown kelp (B dark)
      {0.05, 0.09, 0.40},  // red/orange coral (B dark)
      {0.22, 0.04, 0.20},  // purple sponge (G dark)
      {0.08, 0.10, 0.11},  // fouled concrete
      {0.04, 0.45, 0.55},  // yellow sponge: bright, but B dark
      {0.35, 0.06, 0.55},  // pink coral: bright, but G dark
  };
  constexpr int kColours = static_cast<int>(sizeof(kPalette) / sizeof(kPalette[0]));
  const int k = static_cast<int>(u(rng) * kColours) % kColours;
  return kPalette[k] * (0.8 + 0.4 * u(rng));
}

// Smallest distance from a primitive to the path, sampled every 0.25 m of x around the primitive.
double distance_to_path(const Primitive& p, const CorridorPath& path, double margin) {
  Eigen::Vector3d lo, hi;
  p.bounds(&lo, &hi);
  double best = kInfinity;
  for (double x = lo.x() - margin; x <= hi.x() + margin; x += 0.25) {
    best = std::min(best, signed_distance(p, path.at(x)));
  }
  return best;
}

std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t salt) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (salt + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

void add_rock_cluster(std::vector<Primitive>& out, std::mt19937_64& rng, const Eigen::Vector2d& xy,
                      double seabed_z, double bright_fraction) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d albedo = draw_albedo(rng, bright_fraction);
  const int n = 1 + static_cast<int>(u(rng) * 3.0);
  const double r0 = 0.4 + 1.0 * u(rng);
  for (int k = 0; k < n; ++k) {
    const double r = r0 * (k == 0 ? 1.0 : 0.5 + 0.4 * u(rng));
    const double a = 2.0 * kPi * u(rng);
    Eigen::Vector2d off = Eigen::Vector2d::Zero();
    if (k > 0) off = Eigen::Vector2d(std::cos(a), std::sin(a)) * r0 * (0.5 + 0.5 * u(rng));
    const double z = seabed_z + r * (0.1 + 0.5 * u(rng));  // partly buried
    out.push_back(Primitive::sphere(Eigen::Vector3d(xy.x() + off.x(), xy.y() + off.y(), z), r, albedo, "rock"));
  }
}

int poisson_count(std::mt19937_64& rng, double mean) {
  if (mean <= 0.0) return 0;
  std::poisson_distribution<int> d(mean);
  return d(rng);
}

}  // namespace

UnderwaterWorld UnderwaterWorld::random_field(std::uint64_t seed, const RandomFieldOptions& o) {
  if (!(o.x_end_m > o.x_begin_m) || !(o.half_width_m > 0.0) || !(o.surface_z_m > o.seabed_z_m)) {
    throw std::invalid_argument("UnderwaterWorld::random_field: expected x_end_m > x_begin_m, half_width_m > 0, "
                                "surface_z_m > seabed_z_m");
  }
  std::mt19937_64 rng(mix_seed(seed, 1));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const CorridorPath& path = o.path;
  const double length = o.x_end_m - o.x_begin_m;
  const double area = length * 2.0 * o.half_width_m;
  const double full_height = o.surface_z_m - o.seabed_z_m;
  std::vector<Primitive> candidates;

  // Canyon walls either side of the path, in segments with occasional openings.
  if (o.side_wall_offset_m > 0.0) {
    for (int side = -1; side <= 1; side += 2) {
      double x = o.x_begin_m;
      while (x < o.x_end_m) {
        const double seg = 5.0 + 7.0 * u(rng);
        if (u(rng) < 0.8) {
          const double xm = x + 0.5 * seg;
          const Eigen::Vector3d c = path.at(xm);
          // Usually a canyon wall at about side_wall_offset_m; sometimes a narrows right beside the path.
          const bool narrows = u(rng) < 0.3;
          const double offset = narrows ? o.path_clearance_m + 0.8 + 0.8 * u(rng) : o.side_wall_offset_m + 1.5 * u(rng) + 0.6;
          const double heading = path.heading_rad(xm);
          const double top = o.seabed_z_m + full_height * (0.55 + 0.45 * u(rng));
          const double h = 0.5 * (top - o.seabed_z_m);
          const Eigen::Vector3d centre(xm - side * offset * std::sin(heading), c.y() + side * offset * std::cos(heading),
                                       o.seabed_z_m + h);
          candidates.push_back(Primitive::box(centre, Eigen::Vector3d(0.5 * seg, 0.6, h), heading,
                                              draw_albedo(rng, o.bright_fraction), "wall"));
        }
        x += seg;
      }
    }
  }
  // Cross walls, each with a gap centred on the path.
  if (o.wall_spacing_m > 0.0) {
    double x = o.x_begin_m + o.wall_spacing_m * (0.3 + 0.7 * u(rng));
    while (x < o.x_end_m) {
      const double yc = path.at(x).y();
      const double half_gap = 0.5 * o.gap_width_m;
      const double top = o.seabed_z_m + full_height * (0.7 + 0.3 * u(rng));
      const double h = 0.5 * (top - o.seabed_z_m);
      const Eigen::Vector3d albedo = draw_albedo(rng, o.bright_fraction);
      const double span = o.half_width_m;
      for (int side = -1; side <= 1; side += 2) {
        const double y_in = yc + side * half_gap, y_out = yc + side * span;
        candidates.push_back(Primitive::box(Eigen::Vector3d(x, 0.5 * (y_in + y_out), o.seabed_z_m + h),
                                            Eigen::Vector3d(0.3, 0.5 * std::abs(y_out - y_in), h), 0.0, albedo,
                                            "wall"));
      }
      x += o.wall_spacing_m * (0.6 + 0.8 * u(rng));
    }
  }
  // Pillars and rock clusters scattered over the field.
  const int n_pillars = poisson_count(rng, o.pillar_density_per_100m2 * area / 100.0);
  for (int k = 0; k < n_pillars; ++k) {
    const double x = o.x_begin_m + length * u(rng);
    const double y = path.at(x).y() + o.half_width_m * (2.0 * u(rng) - 1.0);
    const double r = 0.2 + 0.6 * u(rng);
    const double height = u(rng) < 0.7 ? full_height + 0.5 : full_height * (0.3 + 0.6 * u(rng));
    candidates.push_back(Primitive::cylinder(Eigen::Vector2d(x, y), o.seabed_z_m - 0.2, height + 0.2, r,
                                             draw_albedo(rng, o.bright_fraction), "pillar"));
  }
  const int n_rocks = poisson_count(rng, o.rock_density_per_100m2 * area / 100.0);
  for (int k = 0; k < n_rocks; ++k) {
    const double x = o.x_begin_m + length * u(rng);
    const double y = path.at(x).y() + o.half_width_m * (2.0 * u(rng) - 1.0);
    add_rock_cluster(candidates, rng, Eigen::Vector2d(x, y), o.seabed_z_m, o.bright_fraction);
  }
  // Keep the path itself clear.
  std::vector<Primitive> kept;
  kept.reserve(candidates.size());
  for (auto& p : candidates) {
    if (distance_to_path(p, path, o.path_clearance_m + 1.0) >= o.path_clearance_m) kept.push_back(std::move(p));
  }
  Seabed seabed;
  seabed.enabled = o.seabed;
  seabed.z_m = o.seabed_z_m;
  UnderwaterWorld world(std::move(kept), seabed, o.surface_z_m);
  world.start_m = path.at(o.x_begin_m);
  world.goal_m = path.at(o.x_end_m);
  world.x_min_m = o.x_begin_m;
  world.x_max_m = o.x_end_m;
  world.y_min_m = -o.half_width_m - path.amplitude_m - path.amplitude2_m;
  world.y_max_m = -world.y_min_m;
  return world;
}

namespace {
// Breadth-first search on a 2D grid at height z: can a sphere of `radius` get from start to goal?
bool passable(const UnderwaterWorld& w, const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double x_lo,
              double x_hi, double y_lo, double y_hi, double radius) {
  constexpr double kRes = 0.1;
  const int nx = static_cast<int>(std::ceil((x_hi - x_lo) / kRes)) + 1;
  const int ny = static_cast<int>(std::ceil((y_hi - y_lo) / kRes)) + 1;
  std::vector<signed char> state(static_cast<std::size_t>(nx) * ny, -1);  // -1 unknown, 0 blocked, 1 free, 2 seen
  auto idx = [&](int x, int y) { return static_cast<std::size_t>(y) * nx + x; };
  auto free_at = [&](int x, int y) {
    signed char& s = state[idx(x, y)];
    if (s < 0) s = w.clearance_m(Eigen::Vector3d(x_lo + x * kRes, y_lo + y * kRes, start.z())) > radius ? 1 : 0;
    return s == 1;
  };
  auto cell_of = [&](const Eigen::Vector3d& p, int* x, int* y) {
    *x = std::clamp(static_cast<int>(std::lround((p.x() - x_lo) / kRes)), 0, nx - 1);
    *y = std::clamp(static_cast<int>(std::lround((p.y() - y_lo) / kRes)), 0, ny - 1);
  };
  int sx, sy, gx, gy;
  cell_of(start, &sx, &sy);
  cell_of(goal, &gx, &gy);
  if (!free_at(sx, sy) || !free_at(gx, gy)) return false;
  std::deque<std::pair<int, int>> queue{{sx, sy}};
  state[idx(sx, sy)] = 2;
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    if (x == gx && y == gy) return true;
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int xn = x + dx[k], yn = y + dy[k];
      if (xn < 0 || yn < 0 || xn >= nx || yn >= ny) continue;
      if (state[idx(xn, yn)] == 2 || !free_at(xn, yn)) continue;
      state[idx(xn, yn)] = 2;
      queue.emplace_back(xn, yn);
    }
  }
  return false;
}
}  // namespace

UnderwaterWorld UnderwaterWorld::course(std::uint64_t seed, const CourseOptions& o) {
  if (!(o.length_m > 2.0 * o.start_clearance_m) || !(o.half_width_m > o.vehicle_radius_m + o.gap_width_m * 0.5) ||
      !(o.surface_z_m > o.cruise_z_m && o.cruise_z_m > o.seabed_z_m) || !(o.gap_width_m > 2.0 * o.vehicle_radius_m)) {
    throw std::invalid_argument("UnderwaterWorld::course: expected length_m > 2 start_clearance_m, "
                                "seabed_z_m < cruise_z_m < surface_z_m, gap_width_m > 2 vehicle_radius_m and "
                                "half_width_m > vehicle_radius_m + gap_width_m / 2");
  }
  const Eigen::Vector3d start(0.0, 0.0, o.cruise_z_m), goal(o.length_m, 0.0, o.cruise_z_m);
  const double full_height = o.surface_z_m - o.seabed_z_m;
  const double wall_h = 0.5 * (full_height + 0.5);
  const double wall_zc = o.seabed_z_m + wall_h;
  for (int attempt = 0; attempt < 200; ++attempt) {
    std::mt19937_64 rng(mix_seed(seed, 1000 + attempt));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Primitive> prims;
    const Eigen::Vector3d side_albedo(0.05, 0.07, 0.09);
    // Channel: side walls and a back wall behind the start.
    const double x_lo = -3.0, x_hi = o.length_m + 3.0;
    for (int side = -1; side <= 1; side += 2) {
      prims.push_back(Primitive::box(Eigen::Vector3d(0.5 * (x_lo + x_hi), side * (o.half_width_m + 0.5), wall_zc),
                                     Eigen::Vector3d(0.5 * (x_hi - x_lo), 0.5, wall_h), 0.0, side_albedo, "side_wall"));
    }
    prims.push_back(Primitive::box(Eigen::Vector3d(x_lo - 0.5, 0.0, wall_zc),
                                   Eigen::Vector3d(0.5, o.half_width_m + 1.0, wall_h), 0.0, side_albedo, "back_wall"));
    const double inner_lo = o.start_clearance_m, inner_hi = o.length_m - o.start_clearance_m;
    // Cross walls with one gap each.
    for (int k = 0; k < o.walls_with_gaps; ++k) {
      const double x = inner_lo + (inner_hi - inner_lo) * (k + 0.2 + 0.6 * u(rng)) / std::max(1, o.walls_with_gaps);
      const double half_gap = 0.5 * o.gap_width_m;
      const double yc = (o.half_width_m - half_gap - 0.2) * (2.0 * u(rng) - 1.0);
      const Eigen::Vector3d albedo = draw_albedo(rng, o.bright_fraction);
      const double y_edges[2][2] = {{-o.half_width_m, yc - half_gap}, {yc + half_gap, o.half_width_m}};
      for (const auto& e : y_edges) {
        if (e[1] - e[0] < 0.05) continue;
        prims.push_back(Primitive::box(Eigen::Vector3d(x, 0.5 * (e[0] + e[1]), wall_zc),
                                       Eigen::Vector3d(0.3, 0.5 * (e[1] - e[0]), wall_h), 0.0, albedo, "wall"));
      }
    }
    // Dead ends: U-shaped pockets open towards the start.
    for (int k = 0; k < o.dead_ends; ++k) {
      const double w = 2.0 + 1.5 * u(rng), depth = 2.0 + 2.0 * u(rng);
      const double xb = inner_lo + depth + (inner_hi - inner_lo - depth) * u(rng);
      const double yc = (o.half_width_m - 0.5 * w - 0.5) * (2.0 * u(rng) - 1.0);
      const Eigen::Vector3d albedo = draw_albedo(rng, o.bright_fraction);
      prims.push_back(Primitive::box(Eigen::Vector3d(xb, yc, wall_zc), Eigen::Vector3d(0.25, 0.5 * w + 0.25, wall_h), 0.0,
                                     albedo, "dead_end"));
      for (int side = -1; side <= 1; side += 2) {
        prims.push_back(Primitive::box(Eigen::Vector3d(xb - 0.5 * depth, yc + side * 0.5 * w, wall_zc),
                                       Eigen::Vector3d(0.5 * depth, 0.2, wall_h), 0.0, albedo, "dead_end"));
      }
    }
    const double area = (inner_hi - inner_lo) * 2.0 * o.half_width_m;
    const int n_pillars = poisson_count(rng, o.pillar_density_per_100m2 * area / 100.0);
    for (int k = 0; k < n_pillars; ++k) {
      const double x = inner_lo + (inner_hi - inner_lo) * u(rng);  // separate statements: fixed draw order
      const Eigen::Vector2d xy(x, o.half_width_m * (2.0 * u(rng) - 1.0));
      prims.push_back(Primitive::cylinder(xy, o.seabed_z_m - 0.2, full_height + 0.7, 0.2 + 0.5 * u(rng),
                                          draw_albedo(rng, o.bright_fraction), "pillar"));
    }
    const int n_rocks = poisson_count(rng, o.rock_density_per_100m2 * area / 100.0);
    for (int k = 0; k < n_rocks; ++k) {
      const double x = inner_lo + (inner_hi - inner_lo) * u(rng);  // separate statements: fixed draw order
      const Eigen::Vector2d xy(x, o.half_width_m * (2.0 * u(rng) - 1.0));
      add_rock_cluster(prims, rng, xy, o.seabed_z_m, o.bright_fraction);
    }
    // Nothing near the start and the goal.
    std::vector<Primitive> kept;
    for (auto& p : prims) {
      if (signed_distance(p, start) >= o.start_clearance_m && signed_distance(p, goal) >= o.start_clearance_m) {
        kept.push_back(std::move(p));
      }
    }
    Seabed seabed;
    seabed.z_m = o.seabed_z_m;
    UnderwaterWorld world(std::move(kept), seabed, o.surface_z_m);
    world.start_m = start;
    world.goal_m = goal;
    world.x_min_m = x_lo;
    world.x_max_m = x_hi;
    world.y_min_m = -o.half_width_m - 1.0;
    world.y_max_m = o.half_width_m + 1.0;
    if (passable(world, start, goal, 0.0, o.length_m, -o.half_width_m, o.half_width_m, o.vehicle_radius_m)) {
      return world;
    }
  }
  throw std::runtime_error("UnderwaterWorld::course: no passable course in 200 attempts; lower the obstacle "
                           "densities or widen gap_width_m");
}

UnderwaterWorld UnderwaterWorld::pool(const PoolOptions& o) {
  if (!(o.radius_m > 0.5 && o.depth_m > 0.1 && o.wall_thickness_m > 0.0 && o.cones >= 0)) {
    throw std::invalid_argument("UnderwaterWorld::pool: expected radius_m > 0.5, depth_m > 0.1, wall_thickness_m > 0");
  }
  const Eigen::Vector3d white(0.85, 0.85, 0.85);
  std::vector<Primitive> prims;
  Primitive wall = Primitive::tube(Eigen::Vector2d::Zero(), -o.depth_m - 0.1, o.depth_m + 0.3, o.radius_m,
                                   o.radius_m + o.wall_thickness_m, white, "pool_wall");
  wall.texture_amplitude = 0.03;
  prims.push_back(wall);
  const Eigen::Vector3d start(-0.6 * o.radius_m, 0.0, -0.5 * o.depth_m);
  const Eigen::Vector3d goal(0.6 * o.radius_m, 0.0, -0.5 * o.depth_m);
  std::mt19937_64 rng(mix_seed(o.seed, 7));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector2d> placed;
  for (int attempt = 0; attempt < 1000 && static_cast<int>(placed.size()) < o.cones; ++attempt) {
    const double r = (o.radius_m - 0.35) * std::sqrt(u(rng)), a = 2.0 * kPi * u(rng);
    const Eigen::Vector2d xy(r * std::cos(a), r * std::sin(a));
    if ((xy - start.head<2>()).norm() < 0.45) continue;
    bool ok = true;
    for (const auto& q : placed) ok = ok && (xy - q).norm() > 0.5;
    if (!ok) continue;
    placed.push_back(xy);
    Primitive cone = Primitive::cone(Eigen::Vector3d(xy.x(), xy.y(), -o.depth_m), o.cone_base_radius_m,
                                     o.cone_height_m, Eigen::Vector3d(0.04, 0.30, 0.90), "cone");
    cone.texture_amplitude = 0.05;
    prims.push_back(cone);
  }
  Seabed floor;
  floor.z_m = -o.depth_m;
  floor.style = Seabed::Style::White;
  floor.albedo_bgr = white;
  UnderwaterWorld world(std::move(prims), floor, 0.0);
  world.start_m = start;
  world.goal_m = goal;
  world.x_min_m = world.y_min_m = -o.radius_m - o.wall_thickness_m;
  world.x_max_m = world.y_max_m = o.radius_m + o.wall_thickness_m;
  return world;
}

nlohmann::json to_json(const UnderwaterWorld& world) {
  using nlohmann::json;
  auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json prims = json::array();
  for (const auto& p : world.primitives()) {
    json j{{"kind", to_string(p.kind)}, {"label", p.label}, {"albedo_bgr", vec(p.albedo_bgr)}};
    switch (p.kind) {
      case PrimitiveKind::Sphere:
        j["centre_m"] = vec(p.centre_m);
        j["radius_m"] = p.radius_m;
        break;
      case PrimitiveKind::Cylinder:
      case PrimitiveKind::Cone:
        j["base_centre_m"] = vec(p.centre_m);
        j["radius_m"] = p.radius_m;
        j["height_m"] = p.height_m;
        break;
      case PrimitiveKind::Tube:
        j["base_centre_m"] = vec(p.centre_m);
        j["inner_radius_m"] = p.radius_m;
        j["outer_radius_m"] = p.outer_radius_m;
        j["height_m"] = p.height_m;
        break;
      case PrimitiveKind::Box:
        j["centre_m"] = vec(p.centre_m);
        j["half_extents_m"] = vec(p.half_extents_m);
        j["yaw_rad"] = p.yaw_rad;
        break;
    }
    prims.push_back(std::move(j));
  }
  const Seabed& s = world.seabed();
  return json{{"frame", "x forward, y left, z up (metres)"},
              {"surface_z_m", world.surface_z_m()},
              {"seabed",
               {{"enabled", s.enabled},
                {"z_m", s.z_m},
                {"style", s.style == Seabed::Style::White ? "white" : "sediment"},
                {"albedo_bgr", vec(s.albedo_bgr)}}},
              {"start_m", vec(world.start_m)},
              {"goal_m", vec(world.goal_m)},
              {"extent_m", {{"x", {world.x_min_m, world.x_max_m}}, {"y", {world.y_min_m, world.y_max_m}}}},
              {"primitives", std::move(prims)}};
}

void CourseOptions::describe(ParamList& list) {
  list.add("length_m", &length_m, 5.0, 1000.0, "m", "start at x = 0, goal at x = length_m");
  list.add("half_width_m", &half_width_m, 1.0, 100.0, "m", "side walls at y = +-half_width_m");
  list.add("seabed_z_m", &seabed_z_m, -100.0, -0.5, "m", "seabed height");
  list.add("cruise_z_m", &cruise_z_m, -100.0, -0.1, "m", "start and goal height");
  list.add("pillar_density_per_100m2", &pillar_density_per_100m2, 0.0, 50.0, "1/100m^2", "pillars");
  list.add("rock_density_per_100m2", &rock_density_per_100m2, 0.0, 50.0, "1/100m^2", "rock clusters");
  list.add("walls_with_gaps", &walls_with_gaps, 0, 20, "1", "cross walls with one gap each");
  list.add("gap_width_m", &gap_width_m, 0.5, 20.0, "m", "gap width in a cross wall");
  list.add("dead_ends", &dead_ends, 0, 20, "1", "U-shaped pockets open towards the start");
  list.add("vehicle_radius_m", &vehicle_radius_m, 0.05, 5.0, "m", "passable path radius guaranteed");
  list.add("bright_fraction", &bright_fraction, 0.0, 1.0, "1",
           "share of obstacles bright in every channel (they break the UDCP prior)");
}

void PoolOptions::describe(ParamList& list) {
  list.add("radius_m", &radius_m, 0.5, 50.0, "m", "pool radius (paper: 1.5 m)");
  list.add("depth_m", &depth_m, 0.2, 20.0, "m", "water depth (paper: 0.5 m)");
  list.add("cones", &cones, 0, 50, "1", "traffic cones on the floor");
}

}  // namespace tidewatch::sim
