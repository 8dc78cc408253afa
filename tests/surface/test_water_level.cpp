// The local water level (water_level.hpp): recovered on water that rises with the distance, against
// per-band peaks found here by counting every window (the stage takes them from 1 mm histograms); off,
// too little data, the clamp, bad options, max_points against an explicit subset, the float cut
// (WaterLevelCut) against level_at. And in the detector: the above-surface pass with the level against a plain loop, and a far swell crest that the
// level drops while a real obstacle on the same water is kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "surface/ray_scene.hpp"
#include "support/expect_error.hpp"
#include "tidewatch/surface/detector.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace ts = tidewatch::surface;
namespace tt = tidewatch::surface::testing;

namespace {

// A level camera 0.7 m above the plane z = 0 (ray_scene.hpp's world and camera frames).
const tt::RayScene kLevelCamera{};
const double kCameraHeight = kLevelCamera.camera_height_m;

// Water that stands higher the farther it is: b y + c max(0, y - y0)^2 above the plane z = 0 (world:
// x right, y forward, z up).
struct RisingWater {
  double b = 0.004, c = 0.0003, y0 = 0.0;  // 0.2 m at 20 m
  double at(double y) const { return b * y + c * std::max(0.0, y - y0) * std::max(0.0, y - y0); }
};

tidewatch::Point3f to_camera(double x, double y, double z) { return kLevelCamera.to_camera({x, y, z}).cast<float>(); }

// The same points in the plane frame of the water z = 0 (lateral, forward, height), as the stage takes them.
std::vector<Eigen::Vector3f> in_plane_frame(const std::vector<tidewatch::Point3f>& camera_points) {
  const ts::PlaneFrame frame = ts::make_plane_frame(kLevelCamera.camera_plane());
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : camera_points) out.push_back(frame.to_plane(p.cast<double>()).cast<float>());
  return out;
}

// Points on the rising water (noise sigma 2 cm) plus 5 % points of obstacle bodies 0.5-1.5 m up.
std::vector<tidewatch::Point3f> water_sample(const RisingWater& w, unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-5, 5), forward(1, 20), up(0.5, 1.5), u01(0, 1);
  std::normal_distribution<double> noise(0, 0.02);
  std::vector<tidewatch::Point3f> pts;
  for (int i = 0; i < n; ++i) {
    const double y = forward(rng);
    const double z = u01(rng) < 0.05 ? up(rng) : w.at(y) + noise(rng);
    pts.push_back(to_camera(lateral(rng), y, z));
  }
  return pts;
}

// Where the ray from the camera (height h, world direction per unit camera depth (dy, dz)) meets the
// rising water h + t dz = L(t dy): marching in 0.1 m steps of t, then bisection; -1 when it does not.
double water_depth(const RisingWater& w, double dy_world, double dz_world) {
  const auto above = [&](double t) { return kCameraHeight + t * dz_world - w.at(t * dy_world); };
  double lo = 0.0;
  for (double t = 0.1; t < 30.0; t += 0.1) {
    if (above(t) <= 0) {
      double hi = t;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (above(mid) > 0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = t;
  }
  return -1;
}

// A stereo-like cloud (one point per pixel, depth noise ~ Z^2) of the rising water and world boxes.
std::vector<tidewatch::Point3f> rising_water_cloud(const RisingWater& w, const std::vector<tt::WorldBox>& boxes,
                                            const tt::RayCamera& cam, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  const Eigen::Vector3d centre = kLevelCamera.camera_centre();
  std::vector<tidewatch::Point3f> pts;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const double rx = (u - cam.cx) / cam.f, ry = (v - cam.cy) / cam.f;
      const Eigen::Vector3d dir(rx, 1.0, -ry);  // world direction per unit camera depth
      double best = 1e30;
      for (const auto& b : boxes) {
        const auto t = tt::hit_box(centre, dir, b);
        if (t && *t > 1e-6) best = std::min(best, *t);
      }
      if (dir.z() < 0) {
        const double t = water_depth(w, dir.y(), dir.z());
        if (t > 0) best = std::min(best, t);
      }
      if (best > 25.0) continue;
      const double sigma = best * best * 0.1 / (cam.f * 0.2);
      const double z = best + sigma * gauss(rng);
      pts.emplace_back(static_cast<float>(rx * z), static_cast<float>(ry * z), static_cast<float>(z));
    }
  }
  return pts;
}

}  // namespace

TEST(WaterLevel, RecoversARisingLevel) {
  const RisingWater w;
  const auto sample = water_sample(w, 3, 40000);
  ts::WaterLevelOptions o;
  o.enabled = true;
  o.max_level_m = 1.0;
  const ts::WaterLevelResult r = ts::fit_water_level(in_plane_frame(sample), 20.0, o);
  ASSERT_TRUE(r.applied);
  // Reference: per 2 m band, of the points within window_m, those in the peak_window_m window (starts
  // every 1 mm) that holds the most of them, and their mean height; by counting every window.
  std::vector<std::vector<double>> bands(10);
  for (const auto& p : sample) {
    const double y = p.z(), z = kCameraHeight - p.y();
    if (std::abs(z) < o.window_m && y >= 0 && y < 20) bands[static_cast<std::size_t>(y / 2)].push_back(z);
  }
  std::size_t used = 0;
  for (auto& b : bands) {
    if (static_cast<int>(b.size()) < o.min_band_points) continue;
    int best = -1;
    double best_mean = 0;
    for (double lo = -o.window_m; lo + o.peak_window_m <= o.window_m + 1e-9; lo += 0.001) {
      int n = 0;
      double sum = 0;
      for (double z : b) {
        if (z >= lo && z < lo + o.peak_window_m) {
          ++n;
          sum += z;
        }
      }
      if (n > best) {
        best = n;
        best_mean = sum / n;
      }
    }
    ASSERT_LT(used, r.bands.size());
    EXPECT_NEAR(r.bands[used].level_m, best_mean, 0.002) << "band " << used;  // 1 mm histogram bins
    EXPECT_EQ(r.bands[used].points, static_cast<int>(b.size()));
    ++used;
  }
  EXPECT_EQ(used, r.bands.size());
  // The fitted quadratic follows the water within 1.5 cm over the bands' range.
  for (double f = 2.0; f <= 19.0; f += 1.0) EXPECT_NEAR(r.level_at(f), w.at(f), 0.015) << "at " << f << " m";
  // Outside the bands' range the level is that of its ends (forward clamped).
  EXPECT_DOUBLE_EQ(r.level_at(50.0), r.level_at(r.forward_hi));
  EXPECT_DOUBLE_EQ(r.level_at(-3.0), r.level_at(r.forward_lo));
}

TEST(WaterLevel, FlatWaterGivesNoLevel) {
  RisingWater flat;
  flat.b = 0.0;
  flat.c = 0.0;
  ts::WaterLevelOptions o;
  o.enabled = true;
  const ts::WaterLevelResult r = ts::fit_water_level(in_plane_frame(water_sample(flat, 5, 40000)), 20.0, o);
  ASSERT_TRUE(r.applied);
  for (double f = 1.0; f <= 20.0; f += 1.0) EXPECT_NEAR(r.level_at(f), 0.0, 0.01) << "at " << f << " m";
}

TEST(WaterLevel, OffOrTooLittleWaterIsNotApplied) {
  const RisingWater w;
  ts::WaterLevelOptions o;
  o.enabled = false;
  ts::WaterLevelResult r = ts::fit_water_level(in_plane_frame(water_sample(w, 1, 5000)), 20.0, o);
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.level_at(15.0), 0.0);
  o.enabled = true;
  // All the water in one band: no level.
  std::vector<tidewatch::Point3f> one_band;
  for (int i = 0; i < 100; ++i) one_band.push_back(to_camera(0.01 * i, 5.0 + 0.01 * i, 0.05));
  r = ts::fit_water_level(in_plane_frame(one_band), 20.0, o);
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.level_at(5.0), 0.0);
  // Too few points per band: no band used.
  r = ts::fit_water_level(in_plane_frame(water_sample(w, 2, 50)), 20.0, o);
  EXPECT_TRUE(r.bands.empty());
  EXPECT_FALSE(r.applied);
  // Empty sample.
  EXPECT_FALSE(ts::fit_water_level({}, 20.0, o).applied);
}

// To [0, max_level_m].
TEST(WaterLevel, LevelIsClamped) {
  RisingWater steep;
  steep.c = 0.0012;  // 0.56 m at 20 m
  ts::WaterLevelOptions o;
  o.enabled = true;
  o.window_m = 1.0;
  o.max_level_m = 0.15;
  const ts::WaterLevelResult r = ts::fit_water_level(in_plane_frame(water_sample(steep, 4, 40000)), 20.0, o);
  ASSERT_TRUE(r.applied);
  EXPECT_DOUBLE_EQ(r.level_at(19.0), 0.15);
  EXPECT_NEAR(r.level_at(5.0), steep.at(5.0), 0.02);
  // Water lower than the plane ahead: the level never lowers the cut.
  RisingWater falling;
  falling.b = -0.008;
  falling.c = 0.0;
  const ts::WaterLevelResult low = ts::fit_water_level(in_plane_frame(water_sample(falling, 6, 40000)), 20.0, o);
  ASSERT_TRUE(low.applied);
  EXPECT_LT(low.c0 + 15.0 * (low.c1 + 15.0 * low.c2), -0.1);
  EXPECT_EQ(low.level_at(15.0), 0.0);
}

// max_points: the fit reads every k-th point, k = n / max_points, as if given those points only.
TEST(WaterLevel, MaxPointsReadsEveryKthPoint) {
  const RisingWater w;
  const std::vector<Eigen::Vector3f> all = in_plane_frame(water_sample(w, 8, 12000));
  ts::WaterLevelOptions o;
  o.max_points = 4000;  // k = 3
  const ts::WaterLevelResult sub = ts::fit_water_level(all, 20.0, o);
  std::vector<Eigen::Vector3f> every_third;
  for (std::size_t i = 0; i < all.size(); i += 3) every_third.push_back(all[i]);
  o.max_points = 0;
  const ts::WaterLevelResult ref = ts::fit_water_level(every_third, 20.0, o);
  const ts::WaterLevelResult full = ts::fit_water_level(all, 20.0, o);
  ASSERT_TRUE(sub.applied);
  ASSERT_EQ(sub.bands.size(), ref.bands.size());
  for (std::size_t b = 0; b < ref.bands.size(); ++b) {
    EXPECT_EQ(sub.bands[b].points, ref.bands[b].points) << "band " << b;
    EXPECT_DOUBLE_EQ(sub.bands[b].level_m, ref.bands[b].level_m) << "band " << b;
  }
  EXPECT_DOUBLE_EQ(sub.level_at(12.0), ref.level_at(12.0));
  // And the full sample has three times the points (within one per band).
  ASSERT_EQ(full.bands.size(), ref.bands.size());
  for (std::size_t b = 0; b < ref.bands.size(); ++b) EXPECT_NEAR(full.bands[b].points, 3 * ref.bands[b].points, 0.1 * full.bands[b].points);
}

// The float cut of the per-point loops against level_at in double, over forward distances past both
// ends of the bands and heights around the cut; and with no level, plain epsilon.
TEST(WaterLevel, FloatCutKeepsWhatLevelAtKeeps) {
  RisingWater steep;
  steep.c = 0.0008;  // past the 0.25 m clamp before 20 m
  ts::WaterLevelOptions o;
  o.window_m = 1.0;
  const ts::WaterLevelResult r = ts::fit_water_level(in_plane_frame(water_sample(steep, 9, 40000)), 20.0, o);
  ASSERT_TRUE(r.applied);
  // One by hand that is below 0 near the camera and past the clamp far out.
  ts::WaterLevelResult by_hand;
  by_hand.applied = true;
  by_hand.c0 = -0.1;
  by_hand.c1 = 0.004;
  by_hand.c2 = 0.0009;
  by_hand.forward_lo = 2.0;
  by_hand.forward_hi = 19.0;
  by_hand.max_level_m = 0.25;
  ASSERT_LT(by_hand.c0 + 2.0 * (by_hand.c1 + 2.0 * by_hand.c2), -0.05);
  ASSERT_GT(by_hand.c0 + 19.0 * (by_hand.c1 + 19.0 * by_hand.c2), 0.3);
  const ts::WaterLevelResult none;
  // One epsilon (0.2 m), and an epsilon falling towards the camera (above.near_epsilon_m), against
  // AboveSurfaceOptions::epsilon_at plus level_at.
  ts::AboveSurfaceOptions one, falling, steep_fall;
  one.near_epsilon_m = one.epsilon_m;
  falling.near_epsilon_m = 0.1;
  falling.epsilon_range_m = 20.0;
  steep_fall.near_epsilon_m = 0.12;
  steep_fall.epsilon_range_m = 9.0;
  for (const ts::AboveSurfaceOptions& above_options : {one, falling, steep_fall}) {
    for (const ts::WaterLevelResult* level : std::vector<const ts::WaterLevelResult*>{&r, &by_hand, &none}) {
      const ts::WaterLevelResult& l = *level;
      const ts::WaterLevelCut cut =
          above_options.near_epsilon_m < above_options.epsilon_m
              ? ts::WaterLevelCut::of(l, above_options.epsilon_m, above_options.near_epsilon_m, above_options.epsilon_range_m)
              : ts::WaterLevelCut::of(l, above_options.epsilon_m);
      int above = 0, below = 0;
      for (double f = -3.0; f <= 26.0; f += 0.013) {
        for (double h = 0.0; h <= 0.6; h += 0.0007) {
          const double at = above_options.epsilon_at(f) + l.level_at(f);
          if (std::abs(h - at) < 1e-5) continue;
          const bool expected = h > at;
          ASSERT_EQ(cut.keeps(static_cast<float>(f), static_cast<float>(h)), expected)
              << "f " << f << " h " << h << " near epsilon " << above_options.near_epsilon_m;
          (expected ? above : below) += 1;
        }
      }
      EXPECT_GT(above, 1000);
      EXPECT_GT(below, 1000);
    }
  }
}

TEST(AboveSurface, EpsilonFallsTowardsTheCamera) {
  ts::AboveSurfaceOptions o;
  o.near_epsilon_m = o.epsilon_m;
  for (const double f : {-1.0, 0.0, 5.0, 19.0, 40.0}) EXPECT_DOUBLE_EQ(o.epsilon_at(f), 0.2) << f;  // one epsilon
  o.near_epsilon_m = 0.12;
  o.epsilon_range_m = 20.0;
  EXPECT_DOUBLE_EQ(o.epsilon_at(-1.0), 0.12);
  EXPECT_DOUBLE_EQ(o.epsilon_at(0.0), 0.12);
  EXPECT_DOUBLE_EQ(o.epsilon_at(12.0), 0.12);  // 0.2 x 12 / 20 = 0.12: the ramp starts here
  EXPECT_NEAR(o.epsilon_at(15.0), 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(o.epsilon_at(20.0), 0.2);
  EXPECT_DOUBLE_EQ(o.epsilon_at(30.0), 0.2);
  // More than epsilon_m near the camera is a configuration error naming the field.
  ts::SurfaceConfig config;
  config.above.near_epsilon_m = 0.3;
  tidewatch::testing::expect_error_naming<tidewatch::ConfigError>([&] { config.validate(); }, "above.near_epsilon_m");
  config.above.near_epsilon_m = std::nan("");
  tidewatch::testing::expect_error_naming<tidewatch::ConfigError>([&] { config.validate(); }, "above.near_epsilon_m");
  config = {};
  config.above.epsilon_range_m = 0.0;
  tidewatch::testing::expect_error_naming<tidewatch::ConfigError>([&] { config.validate(); }, "above.epsilon_range_m");
}

TEST(WaterLevel, BadOptionsNameTheField) {
  const auto expect_field = [](ts::WaterLevelOptions o, const std::string& field) {
    tidewatch::testing::expect_error_naming<std::invalid_argument>([&] { ts::fit_water_level({}, 20.0, o); }, field);
  };
  ts::WaterLevelOptions o;
  o.band_m = 0.0;
  expect_field(o, "band_m");
  o = {};
  o.window_m = -1.0;
  expect_field(o, "window_m");
  o = {};
  o.min_band_points = 1;
  expect_field(o, "min_band_points");
  o = {};
  o.max_level_m = std::nan("");
  expect_field(o, "max_level_m");
  o = {};
  o.max_points = -1;
  expect_field(o, "max_points");
  o = {};
  o.peak_window_m = 0.0;
  expect_field(o, "peak_window_m");
  ts::SurfaceConfig config;
  config.level.band_m = -2;
  EXPECT_THROW(config.validate(), tidewatch::ConfigError);
}

// Step 7 with the level (the vectorised pass) against a plain loop: in range and higher than epsilon
// plus level_at(forward) above the fitted plane, in cloud order. Points within 1e-4 m of the cut are not
// compared (float against double).
// With above.near_epsilon_m, epsilon_at(forward) replaces epsilon, with the level and without it.
class AboveSurfaceCut : public ::testing::TestWithParam<std::tuple<bool, double>> {};

TEST_P(AboveSurfaceCut, MatchesPlainFilter) {
  const auto [with_level, near_epsilon_m] = GetParam();
  const auto cam = tt::vga_camera();
  RisingWater w;
  w.b = 0.0;
  w.c = 0.0017;
  w.y0 = 8.0;  // flat to 8 m, 0.17 m at 18 m
  const std::vector<tt::WorldBox> boxes = {{{-1.5, 9, -0.3}, {-0.8, 9.6, 0.8}}, {{2, 17, -0.3}, {3, 17.5, 0.9}}};
  tidewatch::PointCloud cloud;
  cloud.points = rising_water_cloud(w, boxes, cam, 7);
  ts::SurfaceConfig config;
  config.level.enabled = with_level;
  config.above.near_epsilon_m = near_epsilon_m;
  ts::SurfaceDetector detector(config, ts::ideal_stereo_geometry({cam.width, cam.height}, cam.f, cam.cx, cam.cy, 0.2));
  const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{0, 0, 0});
  ASSERT_EQ(r.water_level.applied, with_level);
  // Epsilon's ramp is scaled to this pair's f b (500 px x 0.2 m) from the 933.3 px x 0.2 m it is set for.
  EXPECT_NEAR(detector.epsilon_range_m(), config.above.epsilon_range_m * (cam.f * 0.2) / (933.333333333 * 0.2), 1e-9);
  ts::AboveSurfaceOptions applied = config.above;
  applied.epsilon_range_m = detector.epsilon_range_m();
  if (with_level) {
    EXPECT_GT(r.water_level.level_at(18.0), 0.05);
  }
  const Eigen::Vector3d n = r.plane.normal();
  const double d = r.plane.offset();
  const Eigen::Vector3d forward = r.frame.rotation.row(1).transpose();
  std::vector<tidewatch::Point3f> expected, ambiguous;
  int between_cuts = 0;
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d q = p.cast<double>();
    if (q.norm() < config.range.min_range_m || q.norm() > config.range.max_range_m) continue;
    const double f = forward.dot(q - r.frame.origin);
    const double cut = applied.epsilon_at(f) + r.water_level.level_at(f);
    const double h = n.dot(q) + d;
    // Points the first cut (at the least epsilon) keeps and the second must take out.
    if (h > std::min(config.above.near_epsilon_m, config.above.epsilon_m) + 1e-4 && h < cut - 1e-4) ++between_cuts;
    if (std::abs(h - cut) < 1e-4) {
      ambiguous.push_back(p);
    } else if (h > cut) {
      expected.push_back(p);
    }
  }
  ASSERT_GT(expected.size(), 500u);
  if (with_level || near_epsilon_m < config.above.epsilon_m) {
    EXPECT_GT(between_cuts, 40);
  }
  std::vector<tidewatch::Point3f> got;
  for (const auto& p : r.above_water.points) {
    if (std::find(ambiguous.begin(), ambiguous.end(), p) == ambiguous.end()) got.push_back(p);
  }
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expected[i]) << "point " << i;
}

INSTANTIATE_TEST_SUITE_P(LevelAndNearEpsilon, AboveSurfaceCut,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(0.2, 0.12, 0.08)));

// Water flat to 8 m and rising to 0.17 m at 18 m: a swell crest there (a low hump 0.17 m above the water
// around it) comes through a plain epsilon cut and not through the level; a buoy standing on the same
// far water is found either way, its base measured from the local water (not floating).
TEST(WaterLevel, DropsAFarCrestAndKeepsAnObstacleOnTheSameWater) {
  const auto cam = tt::vga_camera();
  RisingWater w;
  w.b = 0.0;
  w.c = 0.0017;
  w.y0 = 8.0;
  const double crest_top = w.at(18.0) + 0.17;
  const std::vector<tt::WorldBox> crest = {{{-2.5, 18, w.at(18.0) - 0.1}, {-1.3, 18.6, crest_top}}};
  const std::vector<tt::WorldBox> buoy = {{{1.5, 18, -0.3}, {2.1, 18.6, w.at(18.0) + 0.5}}};
  std::vector<tt::WorldBox> both = crest;
  both.push_back(buoy[0]);
  tidewatch::PointCloud cloud;
  cloud.points = rising_water_cloud(w, both, cam, 11);
  const auto geometry = ts::ideal_stereo_geometry({cam.width, cam.height}, cam.f, cam.cx, cam.cy, 0.2);
  const auto count_near = [&](const ts::DetectionResult& r, double lateral) {
    int n = 0;
    for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
      if (!r.boxes.kept[i]) continue;
      const Eigen::Vector3d q = r.frame.to_plane(r.obstacles[i].centre);
      n += std::abs(q.x() - lateral) < 1.0 && std::abs(q.y() - 18.3) < 1.5;
    }
    return n;
  };
  ts::SurfaceConfig plain;
  plain.level.enabled = false;
  ts::SurfaceDetector without(plain, geometry);
  const auto r0 = without.detect_cloud(cloud, ts::ImuAttitude{0, 0, 0});
  ts::SurfaceConfig with_level = plain;
  with_level.level.enabled = true;
  ts::SurfaceDetector with(with_level, geometry);
  const auto r1 = with.detect_cloud(cloud, ts::ImuAttitude{0, 0, 0});
  ASSERT_TRUE(r1.water_level.applied);
  // The water at 18 m, as high above the fitted plane as it stands.
  const Eigen::Vector3d far_water = to_camera(0.0, 18.0, w.at(18.0)).cast<double>();
  EXPECT_NEAR(r1.water_level.level_at(r1.frame.to_plane(far_water).y()), r1.plane.normal().dot(far_water) + r1.plane.offset(),
              0.04);
  EXPECT_EQ(count_near(r0, -1.9), 1) << "the crest should come through a plain epsilon cut";
  EXPECT_EQ(count_near(r1, -1.9), 0) << "the level should drop the crest";
  EXPECT_EQ(count_near(r0, 1.8), 1);
  EXPECT_EQ(count_near(r1, 1.8), 1) << "the buoy on the far water should be kept";
}
