#include "tidewatch/sim/primitive.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace tidewatch::sim {

namespace {

constexpr double kEps = 1e-12;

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

// Rotation about +z by the angle with cosine cs and sine sn.
inline Eigen::Vector3d rotate_cs(const Eigen::Vector3d& v, double cs, double sn) {
  return {cs * v.x() - sn * v.y(), sn * v.x() + cs * v.y(), v.z()};
}

// Ray against a sphere: the nearer root of |o + s d - c|^2 = r^2.
double intersect_sphere(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                        Eigen::Vector3d* normal) {
  const Eigen::Vector3d& c = p.centre_m;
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

// Ray against a vertical cylinder: the side (a circle in xy) or one of the two caps.
double intersect_cylinder(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                          Eigen::Vector3d* normal) {
  const Eigen::Vector3d& c = p.centre_m;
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

// Ray against a yawed box (yaw cosine cs, sine sn): slabs in the box frame.
double intersect_box(const Primitive& p, double cs, double sn, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                     double max_s, Eigen::Vector3d* normal) {
  const Eigen::Vector3d& c = p.centre_m;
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

// Ray against a vertical cone: the side (a quadric) or the base disc.
double intersect_cone(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                      Eigen::Vector3d* normal) {
  const Eigen::Vector3d& c = p.centre_m;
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

// Ray against a vertical tube (not convex): inner and outer walls and the two ring caps.
double intersect_tube(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                      Eigen::Vector3d* normal) {
  const Eigen::Vector3d& c = p.centre_m;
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

double intersect(const Primitive& p, double cs, double sn, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 double max_s, Eigen::Vector3d* normal) {
  switch (p.kind) {
    case PrimitiveKind::Sphere: return intersect_sphere(p, o, d, max_s, normal);
    case PrimitiveKind::Cylinder: return intersect_cylinder(p, o, d, max_s, normal);
    case PrimitiveKind::Box: return intersect_box(p, cs, sn, o, d, max_s, normal);
    case PrimitiveKind::Cone: return intersect_cone(p, o, d, max_s, normal);
    case PrimitiveKind::Tube: return intersect_tube(p, o, d, max_s, normal);
  }
  return kInfinity;
}

double intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                 Eigen::Vector3d* normal) {
  return intersect(p, std::cos(p.yaw_rad), std::sin(p.yaw_rad), o, d, max_s, normal);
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

nlohmann::json to_json(const Primitive& p) {
  using nlohmann::json;
  auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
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
  return j;
}

}  // namespace tidewatch::sim
