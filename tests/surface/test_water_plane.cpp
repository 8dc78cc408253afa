// Water plane RANSAC (Algorithm 1 steps 3-6): accuracy with outliers, the IMU constraint, the fallbacks.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

#include "surface/ray_scene.hpp"
#include "tidewatch/surface/water_plane.hpp"

namespace ts = tidewatch::surface;
using tidewatch::Point3f;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }

double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
}

// Points on the plane (n, d) spread over the water ahead of the camera, Gaussian noise along n.
void add_plane_points(const Eigen::Vector3d& n, double d, int count, double noise_m, std::mt19937& rng,
                      std::vector<Point3f>& out) {
  const Eigen::Vector3d foot = -d * n;
  std::uniform_real_distribution<double> lat(-10, 10), fwd(1, 20);
  std::normal_distribution<double> g(0, noise_m);
  // Forward direction on the plane roughly along camera z.
  Eigen::Vector3d forward = (Eigen::Vector3d::UnitZ() - n * n.z()).normalized();
  Eigen::Vector3d lateral = forward.cross(n).normalized();
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d p = foot + lat(rng) * lateral + fwd(rng) * forward + g(rng) * n;
    out.push_back(p.cast<float>());
  }
}

void add_outliers(int count, std::mt19937& rng, std::vector<Point3f>& out) {
  std::uniform_real_distribution<double> x(-10, 10), y(-4, 0.6), z(1, 20);
  for (int i = 0; i < count; ++i) out.emplace_back(float(x(rng)), float(y(rng)), float(z(rng)));
}

// A vertical wall facing the camera at depth z0 (normal along the optical axis).
void add_wall(double z0, int count, double noise_m, std::mt19937& rng, std::vector<Point3f>& out) {
  std::uniform_real_distribution<double> x(-8, 8), y(-4, 0.6);
  std::normal_distribution<double> g(0, noise_m);
  for (int i = 0; i < count; ++i) out.emplace_back(float(x(rng)), float(y(rng)), float(z0 + g(rng)));
}

}  // namespace

TEST(ImuWaterNormal, LevelAndSigns) {
  const Eigen::Vector3d level = ts::imu_water_normal({}, {});
  EXPECT_NEAR((level - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-12);
  // Bow up by 10 deg: the up vector leans towards the optical axis.
  const Eigen::Vector3d up_pitch = ts::imu_water_normal({0.0, deg(10), 0.0}, {});
  EXPECT_NEAR(up_pitch.z(), std::sin(deg(10)), 1e-12);
  EXPECT_NEAR(up_pitch.y(), -std::cos(deg(10)), 1e-12);
  // Starboard down by 10 deg: up leans to the camera's left (-x).
  const Eigen::Vector3d up_roll = ts::imu_water_normal({deg(10), 0.0, 0.0}, {});
  EXPECT_NEAR(up_roll.x(), -std::sin(deg(10)), 1e-12);
  // A camera mounted 5 deg nose-down cancels a 5 deg bow-up attitude.
  ts::CameraMount mount;
  mount.pitch_offset_deg = -5.0;
  EXPECT_NEAR((ts::imu_water_normal({0.0, deg(5), 0.0}, mount) - level).norm(), 0.0, 1e-12);
}

// The IMU normal must equal the water normal of an independently built scene for any roll and pitch.
TEST(ImuWaterNormal, MatchesRayScenePlane) {
  for (double roll : {-12.0, -3.0, 0.0, 4.0, 15.0}) {
    for (double pitch : {-10.0, -2.0, 0.0, 6.0, 11.0}) {
      ts::testing::RayScene scene;
      scene.roll_rad = deg(roll);
      scene.pitch_rad = deg(pitch);
      const Eigen::Vector3d expected = scene.camera_plane().head<3>();
      const Eigen::Vector3d got = ts::imu_water_normal({deg(roll), deg(pitch), 0.3}, {});
      EXPECT_LT(angle_between_deg(expected, got), 1e-9) << "roll " << roll << " pitch " << pitch;
    }
  }
}

struct PlaneCase {
  double roll_deg, pitch_deg, height_m;
  bool with_imu;
  int seed;
};

class PlaneRecovery : public ::testing::TestWithParam<PlaneCase> {};

TEST_P(PlaneRecovery, KnownPlaneWith70PercentOutliers) {
  const PlaneCase c = GetParam();
  std::mt19937 rng(static_cast<unsigned>(c.seed));
  const Eigen::Vector3d n = ts::imu_water_normal({deg(c.roll_deg), deg(c.pitch_deg), 0}, {});
  std::vector<Point3f> pts;
  add_plane_points(n, c.height_m, 9000, 0.02, rng, pts);
  add_outliers(21000, rng, pts);  // 70 % outliers
  std::shuffle(pts.begin(), pts.end(), rng);
  ts::WaterPlaneOptions o;
  o.seed = c.seed;
  o.camera_height_m = 0.7;
  o.height_prior_tolerance_m = 1.0;
  // The IMU reading is off by 1.5 deg: the fit must still find the true plane.
  std::optional<Eigen::Vector3d> imu;
  if (c.with_imu) imu = ts::imu_water_normal({deg(c.roll_deg + 1.5), deg(c.pitch_deg), 0}, {});
  const ts::WaterPlaneResult r = ts::fit_water_plane(pts, imu, o);
  EXPECT_FALSE(r.used_imu_fallback);
  EXPECT_FALSE(r.used_level_fallback);
  EXPECT_EQ(r.used_imu_constraint, c.with_imu);
  EXPECT_LT(angle_between_deg(r.normal(), n), 0.5);
  EXPECT_NEAR(r.offset(), c.height_m, 0.02);
  EXPECT_NEAR(r.inlier_ratio, 0.3, 0.06);
  EXPECT_NEAR(r.normal().norm(), 1.0, 1e-9);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LE(r.iterations, o.max_iterations);
  if (c.with_imu) {
    EXPECT_NEAR(r.angle_to_imu_deg, angle_between_deg(r.normal(), *imu), 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Grid, PlaneRecovery,
                         ::testing::Values(PlaneCase{0, 0, 0.7, true, 1}, PlaneCase{3, -2, 0.7, true, 2},
                                           PlaneCase{-8, 5, 0.9, true, 3}, PlaneCase{12, -9, 0.5, true, 4},
                                           PlaneCase{0, 0, 0.7, false, 5}, PlaneCase{5, 4, 0.8, false, 6},
                                           PlaneCase{-6, -3, 0.6, false, 7}));

TEST(WaterPlane, ImuConstraintRejectsLargerWall) {
  std::mt19937 rng(11);
  const Eigen::Vector3d n = ts::imu_water_normal({deg(2), deg(-1), 0}, {});
  std::vector<Point3f> pts;
  add_plane_points(n, 0.7, 6000, 0.02, rng, pts);
  add_wall(6.0, 12000, 0.02, rng, pts);  // the pier wall has twice the water's points
  add_outliers(3000, rng, pts);
  std::shuffle(pts.begin(), pts.end(), rng);
  ts::WaterPlaneOptions o;
  o.height_prior_tolerance_m = 0.0;  // fully unconstrained without IMU
  const auto unconstrained = ts::fit_water_plane(pts, std::nullopt, o);
  // Unconstrained RANSAC takes the wall (normal along the optical axis).
  EXPECT_LT(angle_between_deg(unconstrained.normal(), Eigen::Vector3d(0, 0, -1)), 2.0);
  EXPECT_NEAR(unconstrained.offset(), 6.0, 0.05);
  const auto constrained = ts::fit_water_plane(pts, n, o);
  EXPECT_FALSE(constrained.used_imu_fallback);
  EXPECT_LT(angle_between_deg(constrained.normal(), n), 0.5);
  EXPECT_NEAR(constrained.offset(), 0.7, 0.02);
  EXPECT_GT(constrained.rejected_by_imu, 0);
}

TEST(WaterPlane, FallbackWhenWaterHidden) {
  std::mt19937 rng(12);
  std::vector<Point3f> pts;
  add_wall(4.0, 8000, 0.02, rng, pts);
  add_outliers(4000, rng, pts);
  ts::WaterPlaneOptions o;
  o.camera_height_m = 0.65;
  const Eigen::Vector3d imu = ts::imu_water_normal({deg(4), deg(3), 0}, {});
  const auto r = ts::fit_water_plane(pts, imu, o);
  EXPECT_TRUE(r.used_imu_fallback);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_LT(angle_between_deg(r.normal(), imu), 1e-9);
  EXPECT_DOUBLE_EQ(r.offset(), 0.65);
  // Without IMU the height prior rejects the wall; the level plane is the fallback.
  const Eigen::Vector3d level(0, -1, 0);
  const auto r2 = ts::fit_water_plane(pts, std::nullopt, o, level);
  EXPECT_TRUE(r2.used_level_fallback);
  EXPECT_FALSE(r2.used_imu_fallback);
  EXPECT_LT(angle_between_deg(r2.normal(), level), 1e-9);
  // No points at all.
  const auto r3 = ts::fit_water_plane({}, imu, o);
  EXPECT_TRUE(r3.used_imu_fallback);
}

TEST(WaterPlane, SeededAndReproducible) {
  std::mt19937 rng(13);
  const Eigen::Vector3d n = ts::imu_water_normal({deg(1), deg(2), 0}, {});
  std::vector<Point3f> pts;
  add_plane_points(n, 0.7, 5000, 0.03, rng, pts);
  add_outliers(5000, rng, pts);
  ts::WaterPlaneOptions o;
  o.seed = 77;
  const auto a = ts::fit_water_plane(pts, n, o);
  const auto b = ts::fit_water_plane(pts, n, o);
  EXPECT_EQ(a.plane, b.plane);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.inliers, b.inliers);
}

TEST(WaterPlane, StoppingRuleStopsEarlyOnCleanData) {
  std::mt19937 rng(14);
  const Eigen::Vector3d n(0, -1, 0);
  std::vector<Point3f> pts;
  add_plane_points(n, 0.7, 5000, 0.01, rng, pts);
  ts::WaterPlaneOptions o;
  o.max_iterations = 1000;
  o.min_iterations = 10;
  const auto r = ts::fit_water_plane(pts, n, o);
  // w ~ 1: log(0.001)/log(1 - w^3) < 10, so the rule stops at min_iterations.
  EXPECT_EQ(r.iterations, 10);
}

TEST(WaterPlane, InvalidOptionsThrow) {
  ts::WaterPlaneOptions o;
  o.max_normal_angle_deg = 0.0;
  EXPECT_THROW(ts::fit_water_plane({}, std::nullopt, o), std::invalid_argument);
  o = {};
  o.min_iterations = o.max_iterations + 1;
  EXPECT_THROW(ts::fit_water_plane({}, std::nullopt, o), std::invalid_argument);
  o = {};
  EXPECT_THROW(ts::fit_water_plane({}, Eigen::Vector3d(0, -2, 0), o), std::invalid_argument);
}
