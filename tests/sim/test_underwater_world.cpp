// UnderwaterWorld: ray casting and clearance against independent references written here.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>
#include <vector>

#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- independent references -----------------------------------------------------------------------

// Point-in-solid predicate per primitive kind, written from the definitions in the header.
bool inside_reference(const Primitive& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d& c = p.centre_m;
  const double r = std::hypot(q.x() - c.x(), q.y() - c.y());
  const double z0 = c.z(), z1 = c.z() + p.height_m;
  switch (p.kind) {
    case PrimitiveKind::Sphere:
      return (q - c).squaredNorm() <= p.radius_m * p.radius_m;
    case PrimitiveKind::Cylinder:
      return r <= p.radius_m && q.z() >= z0 && q.z() <= z1;
    case PrimitiveKind::Tube:
      return r >= p.radius_m && r <= p.outer_radius_m && q.z() >= z0 && q.z() <= z1;
    case PrimitiveKind::Cone:
      return q.z() >= z0 && q.z() <= z1 && r <= p.radius_m * (z1 - q.z()) / p.height_m;
    case PrimitiveKind::Box: {
      // Express q in the box axes: u along the yawed x axis, v along the yawed y axis.
      const Eigen::Vector3d d = q - c;
      const double u = d.x() * std::cos(p.yaw_rad) + d.y() * std::sin(p.yaw_rad);
      const double v = -d.x() * std::sin(p.yaw_rad) + d.y() * std::cos(p.yaw_rad);
      return std::abs(u) <= p.half_extents_m.x() && std::abs(v) <= p.half_extents_m.y() &&
             std::abs(d.z()) <= p.half_extents_m.z();
    }
  }
  return false;
}

// First inside sample along the ray, stepping by `step`; +inf if none within max_s.
double march_reference(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                       double step) {
  for (double s = 0.0; s <= max_s; s += step) {
    if (inside_reference(p, o + s * d)) return s;
  }
  return kInfinity;
}

// Dense samples of a primitive's surface (spacing about h).
std::vector<Eigen::Vector3d> surface_samples(const Primitive& p, double h) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector3d& c = p.centre_m;
  auto ring = [&](double radius, double z) {
    const int n = std::max(8, static_cast<int>(2.0 * kPi * radius / h));
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * kPi * k / n;
      out.emplace_back(c.x() + radius * std::cos(a), c.y() + radius * std::sin(a), z);
    }
  };
  auto disk = [&](double r_in, double r_out, double z) {
    for (double rr = r_in; rr <= r_out + 1e-12; rr += h) ring(std::max(rr, 1e-6), z);
    ring(r_out, z);
  };
  switch (p.kind) {
    case PrimitiveKind::Sphere: {
      const int n = static_cast<int>(4.0 * kPi * p.radius_m * p.radius_m / (h * h)) + 100;
      for (int k = 0; k < n; ++k) {  // Fibonacci sphere
        const double z = 1.0 - 2.0 * (k + 0.5) / n, rho = std::sqrt(1.0 - z * z), a = k * 2.399963229728653;
        out.push_back(c + p.radius_m * Eigen::Vector3d(rho * std::cos(a), rho * std::sin(a), z));
      }
      break;
    }
    case PrimitiveKind::Cylinder:
      for (double z = c.z(); z <= c.z() + p.height_m; z += h) ring(p.radius_m, z);
      disk(0.0, p.radius_m, c.z());
      disk(0.0, p.radius_m, c.z() + p.height_m);
      break;
    case PrimitiveKind::Tube:
      for (double z = c.z(); z <= c.z() + p.height_m; z += h) {
        ring(p.radius_m, z);
        ring(p.outer_radius_m, z);
      }
      disk(p.radius_m, p.outer_radius_m, c.z());
      disk(p.radius_m, p.outer_radius_m, c.z() + p.height_m);
      break;
    case PrimitiveKind::Cone:
      for (double z = c.z(); z <= c.z() + p.height_m; z += h * 0.7) {
        ring(std::max(1e-6, p.radius_m * (c.z() + p.height_m - z) / p.height_m), z);
      }
      disk(0.0, p.radius_m, c.z());
      break;
    case PrimitiveKind::Box: {
      const Eigen::Vector3d& e = p.half_extents_m;
      auto add_local = [&](double u, double v, double w) {
        const double cs = std::cos(p.yaw_rad), sn = std::sin(p.yaw_rad);
        out.emplace_back(c.x() + cs * u - sn * v, c.y() + sn * u + cs * v, c.z() + w);
      };
      for (double u = -e.x(); u <= e.x() + 1e-12; u += h)
        for (double v = -e.y(); v <= e.y() + 1e-12; v += h) {
          add_local(u, v, -e.z());
          add_local(u, v, e.z());
        }
      for (double u = -e.x(); u <= e.x() + 1e-12; u += h)
        for (double w = -e.z(); w <= e.z() + 1e-12; w += h) {
          add_local(u, -e.y(), w);
          add_local(u, e.y(), w);
        }
      for (double v = -e.y(); v <= e.y() + 1e-12; v += h)
        for (double w = -e.z(); w <= e.z() + 1e-12; w += h) {
          add_local(-e.x(), v, w);
          add_local(e.x(), v, w);
        }
      break;
    }
  }
  return out;
}

Primitive random_primitive(PrimitiveKind kind, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d centre(2.0 * u(rng) - 1.0, 2.0 * u(rng) - 1.0, 2.0 * u(rng) - 1.0);
  const Eigen::Vector3d albedo(0.1, 0.1, 0.1);
  switch (kind) {
    case PrimitiveKind::Sphere:
      return Primitive::sphere(centre, 0.3 + 0.7 * u(rng), albedo);
    case PrimitiveKind::Cylinder:
      return Primitive::cylinder(centre.head<2>(), centre.z() - 0.8, 0.4 + 1.2 * u(rng), 0.2 + 0.6 * u(rng), albedo);
    case PrimitiveKind::Box: {
      const Eigen::Vector3d half(0.1 + 0.7 * u(rng), 0.1 + 0.7 * u(rng), 0.1 + 0.7 * u(rng));
      return Primitive::box(centre, half, 2.0 * kPi * u(rng), albedo);
    }
    case PrimitiveKind::Cone:
      return Primitive::cone(centre - Eigen::Vector3d(0, 0, 0.5), 0.2 + 0.6 * u(rng), 0.3 + 1.2 * u(rng), albedo);
    case PrimitiveKind::Tube: {
      const double ri = 0.3 + 0.8 * u(rng);
      return Primitive::tube(centre.head<2>(), centre.z() - 0.5, 0.3 + 1.0 * u(rng), ri, ri + 0.1 + 0.4 * u(rng),
                             albedo);
    }
  }
  return {};
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

const PrimitiveKind kKinds[] = {PrimitiveKind::Sphere, PrimitiveKind::Cylinder, PrimitiveKind::Box,
                                PrimitiveKind::Cone, PrimitiveKind::Tube};

// ---- per-primitive ray intersection ----------------------------------------------------------------

class PrimitiveKindTest : public ::testing::TestWithParam<PrimitiveKind> {};

TEST_P(PrimitiveKindTest, IntersectMatchesRayMarching) {
  std::mt19937_64 rng(42 + static_cast<int>(GetParam()));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr double kStep = 2e-4;
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Primitive p = random_primitive(GetParam(), rng);
    // Half the rays aimed at a point near the primitive, half random.
    const Eigen::Vector3d origin = p.centre_m + random_unit(rng) * (1.5 + 2.0 * u(rng));
    Eigen::Vector3d target = p.centre_m + Eigen::Vector3d(0.0, 0.0, 0.3 * p.height_m) + random_unit(rng) * 0.5 * u(rng);
    const Eigen::Vector3d dir = trial % 2 == 0 ? Eigen::Vector3d((target - origin).normalized()) : random_unit(rng);
    const double max_s = 5.0;
    Eigen::Vector3d normal;
    const double s = intersect(p, origin, dir, max_s, &normal);
    const double ref = march_reference(p, origin, dir, max_s, kStep);
    if (ref == 0.0) {
      EXPECT_EQ(s, 0.0) << "origin inside, trial " << trial;
      continue;
    }
    if (!std::isfinite(ref)) {
      // The marcher can step over a sliver thinner than kStep; the exact hit must then be a graze.
      if (std::isfinite(s)) {
        EXPECT_TRUE(inside_reference(p, origin + (s + 1e-9) * dir) || inside_reference(p, origin + s * dir) ||
                    std::abs(signed_distance(p, origin + s * dir)) < 1e-6)
            << "trial " << trial;
      }
      ++misses;
      continue;
    }
    ++hits;
    ASSERT_TRUE(std::isfinite(s)) << to_string(p.kind) << " trial " << trial << ": reference hit at " << ref;
    EXPECT_LE(s, ref + 1e-9) << "trial " << trial;
    EXPECT_GE(s, ref - kStep - 1e-9) << "trial " << trial;
    // The hit lies on the surface and the normal faces the incoming ray.
    EXPECT_NEAR(signed_distance(p, origin + s * dir), 0.0, 1e-7) << "trial " << trial;
    EXPECT_NEAR(normal.norm(), 1.0, 1e-9);
    EXPECT_LE(normal.dot(dir), 1e-9) << "trial " << trial;
  }
  EXPECT_GT(hits, 60);
  EXPECT_GT(misses, 20);
}

TEST_P(PrimitiveKindTest, SignedDistanceMatchesSurfaceSampling) {
  std::mt19937_64 rng(7 + static_cast<int>(GetParam()));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr double kH = 0.01;
  for (int trial = 0; trial < 6; ++trial) {
    const Primitive p = random_primitive(GetParam(), rng);
    const std::vector<Eigen::Vector3d> surface = surface_samples(p, kH);
    for (int q = 0; q < 40; ++q) {
      const Eigen::Vector3d point = p.centre_m + random_unit(rng) * (2.0 * u(rng));
      double best = kInfinity;
      for (const auto& s : surface) best = std::min(best, (s - point).norm());
      const double expected = inside_reference(p, point) ? -best : best;
      EXPECT_NEAR(signed_distance(p, point), expected, 0.75 * kH)
          << to_string(p.kind) << " trial " << trial << " point " << point.transpose();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllKinds, PrimitiveKindTest, ::testing::ValuesIn(kKinds),
                         [](const ::testing::TestParamInfo<PrimitiveKind>& kind_info) {
                           return std::string(to_string(kind_info.param));
                         });

TEST(Intersect, AnalyticSphereCylinderBox) {
  const Eigen::Vector3d albedo(0.1, 0.1, 0.1);
  // Ray along +x towards a sphere of radius 1 at x = 5: hit at 4.
  EXPECT_NEAR(intersect(Primitive::sphere({5, 0, 0}, 1.0, albedo), {0, 0, 0}, {1, 0, 0}, 100), 4.0, 1e-12);
  // Offset ray at height 0.6: hit at 5 - sqrt(1 - 0.36) = 4.2.
  EXPECT_NEAR(intersect(Primitive::sphere({5, 0, 0.6}, 1.0, albedo), {0, 0, 0}, {1, 0, 0}, 100), 4.2, 1e-12);
  // Pillar radius 0.5 at x = 3 from z = -1 to 1: horizontal ray hits at 2.5; a ray above it misses.
  const Primitive pillar = Primitive::cylinder({3, 0}, -1.0, 2.0, 0.5, albedo);
  EXPECT_NEAR(intersect(pillar, {0, 0, 0}, {1, 0, 0}, 100), 2.5, 1e-12);
  EXPECT_FALSE(std::isfinite(intersect(pillar, {0, 0, 1.5}, {1, 0, 0}, 100)));
  // Looking down on it from above: the top cap at z = 1.
  EXPECT_NEAR(intersect(pillar, {3, 0.2, 4}, {0, 0, -1}, 100), 3.0, 1e-12);
  // A wall (box) yawed by 90 degrees: its x half extent now spans y. Front face at x = 10 - 0.25.
  const Primitive wall = Primitive::box({10, 0, 0}, {3.0, 0.25, 2.0}, kPi / 2, albedo);
  EXPECT_NEAR(intersect(wall, {0, 0, 0}, {1, 0, 0}, 100), 9.75, 1e-9);
  EXPECT_NEAR(intersect(wall, {0, 2.9, 0}, {1, 0, 0}, 100), 9.75, 1e-9);
  EXPECT_FALSE(std::isfinite(intersect(wall, {0, 3.1, 0}, {1, 0, 0}, 100)));
  // max_s is respected.
  EXPECT_FALSE(std::isfinite(intersect(wall, {0, 0, 0}, {1, 0, 0}, 9.0)));
  // From inside the pool wall's ring looking outwards: the tube's inner face.
  const Primitive tube = Primitive::tube({0, 0}, -0.5, 0.8, 1.5, 1.7, albedo);
  EXPECT_NEAR(intersect(tube, {0.5, 0, -0.25}, {1, 0, 0}, 100), 1.0, 1e-12);
  EXPECT_NEAR(intersect(tube, {-3, 0, -0.25}, {1, 0, 0}, 100), 1.3, 1e-12);
}

TEST(Primitive, RejectsBadGeometry) {
  const Eigen::Vector3d a(0.1, 0.1, 0.1);
  EXPECT_THROW(Primitive::sphere({0, 0, 0}, 0.0, a), std::invalid_argument);
  EXPECT_THROW(Primitive::cylinder({0, 0}, 0.0, -1.0, 1.0, a), std::invalid_argument);
  EXPECT_THROW(Primitive::box({0, 0, 0}, {1, 0, 1}, 0.0, a), std::invalid_argument);
  EXPECT_THROW(Primitive::tube({0, 0}, 0.0, 1.0, 2.0, 1.0, a), std::invalid_argument);
}

TEST(Primitive, BoundsContainSurface) {
  std::mt19937_64 rng(3);
  for (PrimitiveKind kind : kKinds) {
    for (int trial = 0; trial < 5; ++trial) {
      const Primitive p = random_primitive(kind, rng);
      Eigen::Vector3d lo, hi;
      p.bounds(&lo, &hi);
      for (const auto& s : surface_samples(p, 0.05)) {
        EXPECT_TRUE((s.array() >= lo.array() - 1e-9).all() && (s.array() <= hi.array() + 1e-9).all())
            << to_string(kind) << " " << s.transpose();
      }
    }
  }
}

// ---- whole worlds ------------------------------------------------------------------------------------

// Brute force: every primitive and the seabed, no grid.
double cast_brute_force(const UnderwaterWorld& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s) {
  double best = kInfinity;
  if (w.seabed().enabled) {
    if (o.z() <= w.seabed().z_m) best = 0.0;
    else if (d.z() < 0.0) best = (w.seabed().z_m - o.z()) / d.z();
  }
  for (const auto& p : w.primitives()) best = std::min(best, intersect(p, o, d, max_s));
  return best <= max_s ? best : kInfinity;
}

std::vector<UnderwaterWorld> test_worlds() {
  RandomFieldOptions field;
  field.x_begin_m = 0.0;
  field.x_end_m = 60.0;
  field.path = CorridorPath::from_seed(5);
  CourseOptions course;
  return {UnderwaterWorld::random_field(5, field), UnderwaterWorld::course(11, course), UnderwaterWorld::pool()};
}

TEST(World, GridCastEqualsBruteForce) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const UnderwaterWorld& w : test_worlds()) {
    ASSERT_FALSE(w.primitives().empty());
    int finite = 0;
    std::vector<int> all(w.primitives().size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    for (int k = 0; k < 4000; ++k) {
      const Eigen::Vector3d o(w.x_min_m + (w.x_max_m - w.x_min_m) * u(rng), w.y_min_m + (w.y_max_m - w.y_min_m) * u(rng),
                              w.seabed().z_m + (w.surface_z_m() - w.seabed().z_m) * u(rng));
      const Eigen::Vector3d d = random_unit(rng);
      const double max_s = k % 3 == 0 ? 5.0 : kInfinity;
      Hit hit;
      const double s = w.cast(o, d, &hit, max_s);
      const double ref = cast_brute_force(w, o, d, max_s);
      if (std::isfinite(ref)) {
        ++finite;
        ASSERT_NEAR(s, ref, 1e-12) << "ray " << k;
        EXPECT_NEAR(hit.distance_m, ref, 1e-12);
        EXPECT_NEAR((hit.point_m - (o + ref * d)).norm(), 0.0, 1e-9);
        if (hit.primitive >= 0 && ref > 0.0) {
          EXPECT_NEAR(signed_distance(w.primitives()[hit.primitive], hit.point_m), 0.0, 1e-6);
        }
        if (hit.seabed) {
          EXPECT_NEAR(hit.point_m.z(), w.seabed().z_m, 1e-9);
        }
      } else {
        ASSERT_FALSE(std::isfinite(s)) << "ray " << k;
        EXPECT_EQ(hit.primitive, -1);
        EXPECT_FALSE(hit.seabed);
      }
      ASSERT_EQ(w.cast_candidates(o, d, all.data(), static_cast<int>(all.size()), nullptr, max_s), s);
    }
    EXPECT_GT(finite, 1000);
  }
}

// Fibonacci directions on the sphere.
std::vector<Eigen::Vector3d> directions(int n) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / n, rho = std::sqrt(1.0 - z * z), a = k * 2.399963229728653;
    out.emplace_back(rho * std::cos(a), rho * std::sin(a), z);
  }
  return out;
}

TEST(World, ClearanceMatchesRaySampling) {
  // The distance to the nearest surface is the shortest ray to any surface: sample 6000 directions.
  const auto dirs = directions(6000);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const UnderwaterWorld& w : test_worlds()) {
    int checked = 0;
    for (int k = 0; k < 60 && checked < 25; ++k) {
      const Eigen::Vector3d p(w.x_min_m + (w.x_max_m - w.x_min_m) * u(rng), w.y_min_m + (w.y_max_m - w.y_min_m) * u(rng),
                              w.seabed().z_m + (w.surface_z_m() - w.seabed().z_m) * u(rng));
      const double c = w.clearance_m(p);
      if (c <= 0.0) {
        EXPECT_TRUE(w.collides(p, 0.0));
        EXPECT_EQ(w.cast(p, Eigen::Vector3d::UnitX()), 0.0) << "inside an obstacle: a cast starts at 0";
        continue;
      }
      double shortest = kInfinity;
      for (const auto& d : dirs) shortest = std::min(shortest, w.cast(p, d));
      if (!std::isfinite(shortest)) continue;
      ++checked;
      EXPECT_LE(c, shortest + 1e-9) << p.transpose();
      EXPECT_GE(c, shortest * 0.97 - 0.01) << p.transpose();
      EXPECT_TRUE(w.collides(p, c + 1e-6));
      EXPECT_FALSE(w.collides(p, c - 1e-6));
    }
    EXPECT_GE(checked, 10);
  }
}

TEST(World, SparseWorldTenKilometresWide) {
  // The grid's cell size grows with the extent (at most 1024 cells per axis): casts stay exact.
  Seabed none;
  none.enabled = false;
  const Eigen::Vector3d a(0.1, 0.1, 0.1);
  const UnderwaterWorld w({Primitive::sphere({0, 0, 0}, 1.0, a), Primitive::sphere({10000, 5000, 0}, 2.0, a),
                           Primitive::cylinder({5000, 2500}, -5, 10, 0.5, a)},
                          none);
  const Eigen::Vector3d dir = Eigen::Vector3d(10000, 5000, 0).normalized();
  EXPECT_NEAR(w.cast({0, 0, 0.0}, dir), 0.0, 1e-12);  // inside the first sphere
  EXPECT_NEAR(w.cast(dir * 2.0, dir), std::hypot(5000.0, 2500.0) - 0.5 - 2.0, 1e-6);  // the pillar
  EXPECT_NEAR(w.cast({10000, 5000, 10}, {0, 0, -1}), 8.0, 1e-9);
  EXPECT_FALSE(std::isfinite(w.cast({10000, 5000, 10}, {0, 0, 1})));
}

TEST(World, ClearanceOfSingleSphereAndSeabed) {
  Seabed seabed;
  seabed.z_m = -10.0;
  UnderwaterWorld w({Primitive::sphere({0, 0, 0}, 1.0, {0.1, 0.1, 0.1})}, seabed);
  EXPECT_NEAR(w.clearance_m({3, 0, 0}), 2.0, 1e-12);
  EXPECT_NEAR(w.clearance_m({0, 0, 0.5}), -0.5, 1e-12);
  EXPECT_NEAR(w.clearance_m({30, 0, -9}), 1.0, 1e-12);  // the seabed is nearer
  EXPECT_TRUE(w.collides({1.8, 0, 0}, 0.85));
  EXPECT_FALSE(w.collides({1.8, 0, 0}, 0.75));
  double d = 0.0;
  EXPECT_EQ(w.nearest({3, 0, 0}, &d), 0);
  EXPECT_NEAR(d, 2.0, 1e-12);
  EXPECT_EQ(w.nearest({30, 0, -9}), -1);
}

// ---- factories ---------------------------------------------------------------------------------------

bool same_world(const UnderwaterWorld& a, const UnderwaterWorld& b) {
  if (a.primitives().size() != b.primitives().size()) return false;
  for (std::size_t i = 0; i < a.primitives().size(); ++i) {
    const Primitive &p = a.primitives()[i], &q = b.primitives()[i];
    if (p.kind != q.kind || p.centre_m != q.centre_m || p.radius_m != q.radius_m || p.albedo_bgr != q.albedo_bgr) {
      return false;
    }
  }
  return true;
}

TEST(Factories, DeterministicBySeed) {
  RandomFieldOptions field;
  field.path = CorridorPath::from_seed(1);
  EXPECT_TRUE(same_world(UnderwaterWorld::random_field(1, field), UnderwaterWorld::random_field(1, field)));
  EXPECT_FALSE(same_world(UnderwaterWorld::random_field(1, field), UnderwaterWorld::random_field(2, field)));
  CourseOptions course;
  EXPECT_TRUE(same_world(UnderwaterWorld::course(3, course), UnderwaterWorld::course(3, course)));
  EXPECT_FALSE(same_world(UnderwaterWorld::course(3, course), UnderwaterWorld::course(4, course)));
}

TEST(Factories, RandomFieldKeepsThePathClearAndHasEveryKind) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    RandomFieldOptions o;
    o.path = CorridorPath::from_seed(seed);
    const UnderwaterWorld w = UnderwaterWorld::random_field(seed, o);
    int pillars = 0, rocks = 0, walls = 0;
    for (const auto& p : w.primitives()) {
      pillars += p.label == "pillar";
      rocks += p.label == "rock";
      walls += p.label == "wall";
      // Most albedos have a dark G or B channel (the UDCP prior).
    }
    EXPECT_GT(pillars, 5);
    EXPECT_GT(rocks, 20);
    EXPECT_GT(walls, 5);
    int dark = 0;
    for (const auto& p : w.primitives()) dark += std::min(p.albedo_bgr[0], p.albedo_bgr[1]) < 0.15;
    EXPECT_GT(dark, 0.8 * static_cast<double>(w.primitives().size()));
    for (double x = o.x_begin_m; x < o.x_end_m; x += 0.1) {
      const Eigen::Vector3d p = o.path.at(x);
      ASSERT_GT(w.clearance_m(p), o.path_clearance_m - 0.05) << "seed " << seed << " x " << x;
    }
  }
}

TEST(Factories, CoursesArePassableAndStartClear) {
  // Independent check: 8-connected flood fill at the cruise height with the vehicle radius.
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    CourseOptions o;
    const UnderwaterWorld w = UnderwaterWorld::course(seed, o);
    for (const auto& p : w.primitives()) {
      EXPECT_GE(signed_distance(p, w.start_m), o.start_clearance_m - 1e-9);
      EXPECT_GE(signed_distance(p, w.goal_m), o.start_clearance_m - 1e-9);
    }
    int walls = 0, dead_ends = 0;
    for (const auto& p : w.primitives()) {
      walls += p.label == "wall";
      dead_ends += p.label == "dead_end";
    }
    EXPECT_GE(walls, o.walls_with_gaps);
    EXPECT_EQ(dead_ends, 3 * o.dead_ends);
    const double res = 0.1;
    const int nx = static_cast<int>(o.length_m / res) + 1, ny = static_cast<int>(2 * o.half_width_m / res) + 1;
    std::vector<int> seen(static_cast<std::size_t>(nx) * ny, 0);
    auto ok = [&](int x, int y) {
      return w.clearance_m({x * res, -o.half_width_m + y * res, o.cruise_z_m}) > o.vehicle_radius_m;
    };
    std::deque<std::pair<int, int>> q{{0, ny / 2}};
    seen[static_cast<std::size_t>(ny / 2) * nx] = 1;
    bool reached = false;
    while (!q.empty() && !reached) {
      auto [x, y] = q.front();
      q.pop_front();
      if (x == nx - 1) reached = true;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          const int a = x + dx, b = y + dy;
          if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
          int& s = seen[static_cast<std::size_t>(b) * nx + a];
          if (s || !ok(a, b)) continue;
          s = 1;
          q.emplace_back(a, b);
        }
    }
    EXPECT_TRUE(reached) << "course " << seed;
    // Going straight along y = 0 hits something on most courses (checked over the set below).
  }
}

TEST(Factories, StraightLineUsuallyBlocked) {
  int blocked = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    CourseOptions o;
    const UnderwaterWorld w = UnderwaterWorld::course(seed, o);
    for (double x = 0; x <= o.length_m; x += 0.05) {
      if (w.collides({x, 0.0, o.cruise_z_m}, o.vehicle_radius_m)) {
        ++blocked;
        break;
      }
    }
  }
  EXPECT_GE(blocked, 7);
}

TEST(Factories, PoolMatchesThePaper) {
  const UnderwaterWorld w = UnderwaterWorld::pool();
  EXPECT_EQ(w.seabed().style, Seabed::Style::White);
  EXPECT_NEAR(w.seabed().z_m, -0.5, 1e-12);
  EXPECT_GT(w.seabed().albedo_bgr.minCoeff(), 0.7);
  int cones = 0;
  for (const auto& p : w.primitives()) {
    if (p.kind == PrimitiveKind::Cone) {
      ++cones;
      EXPECT_LT(p.albedo_bgr[0], 0.1);  // orange: blue dark
      EXPECT_LT(std::hypot(p.centre_m.x(), p.centre_m.y()), 1.5);
    }
  }
  EXPECT_EQ(cones, 4);
  // From the centre, a horizontal ray meets the pool wall at 1.5 m.
  EXPECT_NEAR(w.cast({0, 0, -0.1}, {0, 1, 0}), 1.5, 1e-9);  // above the 0.28 m cones
}

}  // namespace
}  // namespace tidewatch::sim
