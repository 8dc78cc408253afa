// End to end on ray-cast clouds (Algorithm 1 from step 3): detection F-score against projected ground
// truth, the IMU constraint in a pier scene, bad inputs. The stereo end to end on rendered maritime
// sequences is in test_detector_stereo.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "surface/ray_scene.hpp"
#include "support/expect_error.hpp"
#include "tidewatch/surface/detector.hpp"

namespace ts = tidewatch::surface;
namespace tt = tidewatch::surface::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Random obstacles on the water, separated so that their image boxes do not overlap much.
tt::RayScene random_scene(unsigned seed, const tt::RayCamera& cam) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(3.0, 19.0), size(0.25, 1.2), height(0.4, 1.5), att(-4, 4), u01(0, 1);
  tt::RayScene s;
  s.roll_rad = att(rng) * kPi / 180;
  s.pitch_rad = att(rng) * kPi / 180;
  const int n = 2 + static_cast<int>(u01(rng) * 4);
  std::vector<std::pair<double, double>> used;  // (bearing, half-width) in radians
  for (int tries = 0; tries < 100 && static_cast<int>(s.boxes.size()) < n; ++tries) {
    const double y = dist(rng);
    const double w = u01(rng) < 0.25 ? 1.5 + 2.0 * u01(rng) : size(rng);  // some boats
    const double half_fov = std::atan(cam.width / 2.0 / cam.f) * 0.8;
    const double bearing = (2 * u01(rng) - 1) * half_fov;
    const double half = std::atan(w / y) + 0.04;
    bool clash = false;
    for (auto [b, h] : used) clash |= std::abs(b - bearing) < h + half;
    if (clash) continue;
    used.emplace_back(bearing, half);
    const double x = y * std::tan(bearing);
    const double d = std::min(w, size(rng));
    s.boxes.push_back({{x - w / 2, y, -0.3}, {x + w / 2, y + d, height(rng)}});
  }
  return s;
}

struct Score {
  int tp = 0, fp = 0, fn = 0, frames = 0;
  double f() const { return 2.0 * tp / std::max(1, 2 * tp + fp + fn); }
  double afp() const { return static_cast<double>(fp) / std::max(1, frames); }
};

void score_frame(const tt::RayScene& scene, const tt::RayCamera& cam, const ts::DetectionResult& r, Score& s) {
  std::vector<tt::Rect> truth, det;
  for (const auto& b : scene.boxes) truth.push_back(tt::ground_truth_box(scene, cam, b));
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    if (!r.boxes.kept[i]) continue;
    const auto& b = r.boxes.boxes[i];
    det.push_back({b.x, b.y, b.x + b.width, b.y + b.height});
  }
  const int m = tt::match_boxes(truth, det, 0.5);
  s.tp += m;
  s.fp += static_cast<int>(det.size()) - m;
  s.fn += static_cast<int>(truth.size()) - m;
  ++s.frames;
}

ts::SurfaceDetector make_detector(const tt::RayCamera& cam, ts::SurfaceConfig config = {}) {
  config.density.disparity_noise_px = 0.25;
  return ts::SurfaceDetector(config, ts::ideal_stereo_geometry({cam.width, cam.height}, cam.f, cam.cx, cam.cy, 0.2));
}

// The scene ray cast with 0.25 px of depth noise, as a point cloud.
tidewatch::PointCloud ray_cloud(const tt::RayScene& scene, const tt::RayCamera& cam) {
  tt::RayCloudOptions o;
  o.depth_noise_px = 0.25;
  tidewatch::PointCloud cloud;
  cloud.points = tt::ray_cast(scene, cam, o).points;
  return cloud;
}

// The best IoU of a kept box of `r` with `truth`.
double best_kept_iou(const ts::DetectionResult& r, const tt::Rect& truth) {
  double best = 0.0;
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    if (!r.boxes.kept[i]) continue;
    const auto& bx = r.boxes.boxes[i];
    best = std::max(best, tt::iou(truth, {bx.x, bx.y, bx.x + bx.width, bx.y + bx.height}));
  }
  return best;
}

}  // namespace

TEST(DetectorCloud, FScoreOnRandomScenes) {
  const auto cam = tt::vga_camera();
  auto detector = make_detector(cam);
  Score with_imu, without_imu;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const tt::RayScene scene = random_scene(seed, cam);
    tt::RayCloudOptions o;
    o.seed = seed;
    o.depth_noise_px = 0.25;
    const tt::RayCloud rc = tt::ray_cast(scene, cam, o);
    tidewatch::PointCloud cloud;
    cloud.points = rc.points;
    const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{scene.roll_rad, scene.pitch_rad, 0.0});
    EXPECT_FALSE(r.plane.used_imu_fallback) << r.plane.reason;
    const Eigen::Vector3d n_true = scene.camera_plane().head<3>();
    EXPECT_LT(std::acos(std::min(1.0, r.plane.normal().dot(n_true))) * 180 / kPi, 0.5) << "seed " << seed;
    EXPECT_NEAR(r.plane.offset(), scene.camera_height_m, 0.03) << "seed " << seed;
    score_frame(scene, cam, r, with_imu);
    score_frame(scene, cam, detector.detect_cloud(cloud, std::nullopt), without_imu);
  }
  std::cout << "[ ray-cast clouds ] with IMU: F = " << with_imu.f() << " (TP " << with_imu.tp << ", FP " << with_imu.fp
            << ", FN " << with_imu.fn << "), aFP = " << with_imu.afp() << "; without IMU: F = " << without_imu.f()
            << ", aFP = " << without_imu.afp() << "\n";
  EXPECT_GE(with_imu.f(), 0.9);
  EXPECT_GE(without_imu.f(), 0.9);
}

// The thinning of near points (above.thin_face_points, on by default) against the detector without it,
// on the random scenes and on obstacles 1.5-4 m away (Z0 = 500 px * 0.2 m / sqrt(500) = 4.5 m here):
// the same obstacles, boxes within a few pixels of each other, and far fewer points above the water
// where an obstacle is near.
TEST(DetectorCloud, ThinningKeepsTheDetectionsOfTheFullCloud) {
  const auto cam = tt::vga_camera();
  ts::SurfaceConfig full_config;
  full_config.above.thin_face_points = 0.0;
  auto thinned = make_detector(cam);
  auto full = make_detector(cam, full_config);
  ASSERT_GT(ts::SurfaceConfig{}.above.thin_face_points, 0.0) << "the thinning is on by default";
  Score s_thinned, s_full;
  int boxes = 0, close_boxes = 0;
  long points_thinned = 0, points_full = 0;
  for (unsigned seed = 1; seed <= 16; ++seed) {
    tt::RayScene scene = random_scene(seed, cam);
    if (seed > 12) {  // one obstacle 1.5-4 m ahead besides the random ones
      const double y = 1.5 + 0.6 * (seed - 12);
      scene.boxes.push_back({{-0.4, y, -0.3}, {0.4, y + 0.5, 0.9}});
    }
    tt::RayCloudOptions o;
    o.seed = seed;
    o.depth_noise_px = 0.25;
    tidewatch::PointCloud cloud;
    cloud.points = tt::ray_cast(scene, cam, o).points;
    const ts::ImuAttitude imu{scene.roll_rad, scene.pitch_rad, 0.0};
    const auto a = thinned.detect_cloud(cloud, imu);
    const auto b = full.detect_cloud(cloud, imu);
    score_frame(scene, cam, a, s_thinned);
    score_frame(scene, cam, b, s_full);
    if (seed > 12) {
      points_thinned += static_cast<long>(a.above_water.size());
      points_full += static_cast<long>(b.above_water.size());
    }
    for (std::size_t i = 0; i < b.obstacles.size(); ++i) {
      if (!b.boxes.kept[i]) continue;
      const auto& bb = b.boxes.boxes[i];
      double best = 0.0;
      for (std::size_t j = 0; j < a.obstacles.size(); ++j) {
        if (!a.boxes.kept[j]) continue;
        const auto& ab = a.boxes.boxes[j];
        best = std::max(best, tt::iou({bb.x, bb.y, bb.x + bb.width, bb.y + bb.height},
                                      {ab.x, ab.y, ab.x + ab.width, ab.y + ab.height}));
      }
      ++boxes;
      close_boxes += best >= 0.9 ? 1 : 0;
    }
  }
  EXPECT_EQ(s_thinned.tp, s_full.tp);
  EXPECT_LE(s_thinned.fp, s_full.fp + 1);
  EXPECT_GT(boxes, 30);
  EXPECT_GE(close_boxes, boxes - 1) << "boxes of the full cloud matched by a box of the thinned one at IoU >= 0.9";
  EXPECT_LT(points_thinned, points_full * 7 / 10) << "obstacles within Z0 bring fewer points";
  // An extreme setting thins nearly everything away (Z0 of kilometres) but is no error.
  ts::SurfaceConfig extreme;
  extreme.above.thin_face_points = 1e-6;
  auto sparse = make_detector(cam, extreme);
  const tt::RayScene scene = random_scene(1, cam);
  tidewatch::PointCloud cloud;
  cloud.points = tt::ray_cast(scene, cam, {}).points;
  const auto r = sparse.detect_cloud(cloud, ts::ImuAttitude{scene.roll_rad, scene.pitch_rad, 0.0});
  EXPECT_LT(r.above_water.size(), 50u);
}

TEST(DetectorCloud, PierWallDoesNotBecomeTheWater) {
  const auto cam = tt::vga_camera();
  tt::RayScene scene;
  scene.pitch_rad = 2 * kPi / 180;
  // A pier wall across most of the view at 7 m, 3 m high, and a buoy in front of it.
  scene.boxes.push_back({{-12, 7, -1}, {12, 9, 3}});
  scene.boxes.push_back({{0.8, 4, -0.2}, {1.4, 4.5, 0.8}});
  tt::RayCloudOptions o;
  const auto rc = tt::ray_cast(scene, cam, o);
  tidewatch::PointCloud cloud;
  cloud.points = rc.points;
  ts::SurfaceConfig config;
  config.plane.min_inlier_ratio = 0.15;
  auto detector = make_detector(cam, config);
  const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{0.0, scene.pitch_rad, 0.0});
  const Eigen::Vector3d n_true = scene.camera_plane().head<3>();
  EXPECT_LT(std::acos(std::min(1.0, r.plane.normal().dot(n_true))) * 180 / kPi, 1.0) << r.plane.reason;
  // The buoy is found with its distance.
  bool buoy = false;
  for (const auto& ob : r.obstacles) buoy |= std::abs(ob.range_m - 4.0) < 0.5 && ob.centre.x() > 0.5;
  EXPECT_TRUE(buoy);
}

TEST(DetectorCloud, WaterHiddenUsesImuFallback) {
  const auto cam = tt::vga_camera();
  tt::RayScene scene;
  scene.water_visible = false;
  scene.boxes.push_back({{-12, 5, -1}, {12, 6, 3}});
  const auto rc = tt::ray_cast(scene, cam, {});
  tidewatch::PointCloud cloud;
  cloud.points = rc.points;
  auto detector = make_detector(cam);
  const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{0.02, -0.01, 0.0});
  EXPECT_TRUE(r.plane.used_imu_fallback);
  EXPECT_LT((r.plane.normal() - detector.imu_normal({0.02, -0.01, 0.0})).norm(), 1e-12);
}

TEST(DetectorCloud, EmptyAndRangeLimitedClouds) {
  const auto cam = tt::vga_camera();
  auto detector = make_detector(cam);
  const auto r = detector.detect_cloud({}, std::nullopt);
  EXPECT_TRUE(r.plane.used_level_fallback);
  EXPECT_TRUE(r.obstacles.empty());
  tidewatch::PointCloud far;
  for (int i = 0; i < 1000; ++i) far.points.emplace_back(0.0f, 0.0f, 30.0f + static_cast<float>(i) * 0.01f);
  const auto r2 = detector.detect_cloud(far, std::nullopt);
  EXPECT_EQ(r2.cloud_points, 0);
  EXPECT_EQ(r2.input_points, 1000);
  EXPECT_TRUE(r2.obstacles.empty());
  EXPECT_GE(r2.times.post_stereo_ms(), 0.0);
}

TEST(DetectorCloud, InvalidConfigThrows) {
  ts::SurfaceConfig c;
  c.range.min_range_m = 30;
  EXPECT_THROW(ts::SurfaceDetector{c}, tidewatch::ConfigError);
  c = {};
  c.stereo.num_disparities = 40;
  EXPECT_THROW(ts::SurfaceDetector{c}, tidewatch::ConfigError);
  c = {};
  c.objects.connectivity = 8;
  EXPECT_THROW(ts::SurfaceDetector{c}, tidewatch::ConfigError);
  c = {};
  c.objects.support_sample_points = 0;  // the sample's stride divides by it
  tidewatch::testing::expect_error_naming<tidewatch::ConfigError>([&] { ts::SurfaceDetector d{c}; },
                                                                   "objects.support_sample_points");
}

// The support test (ObstacleOptions::max_see_through): a slab hovering 15 cm above the water -- too low
// for the floating test, its lowest point above epsilon is at 0.2 m -- lets the camera see the water
// under it and is dropped; a box standing in the water next to it is kept.
TEST(DetectorCloud, SupportTestDropsHoveringPatch) {
  const auto cam = tt::vga_camera();
  tt::RayScene scene;
  scene.boxes.push_back({{-2.0, 6.0, 0.15}, {-0.8, 6.2, 0.5}});  // hovering
  scene.boxes.push_back({{0.8, 6.0, -0.2}, {1.6, 6.4, 0.6}});     // standing
  tt::RayCloudOptions o;
  o.depth_noise_px = 0.25;
  const auto rc = tt::ray_cast(scene, cam, o);
  tidewatch::PointCloud cloud;
  cloud.points = rc.points;
  for (double max_see_through : {1.0, 0.15}) {
    ts::SurfaceConfig config;
    config.objects.max_see_through = max_see_through;
    auto detector = make_detector(cam, config);
    const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{});
    bool hovering = false, standing = false;
    for (const auto& ob : r.obstacles) {
      hovering |= ob.centre.x() < -0.5 && std::abs(ob.range_m - 6.0) < 0.6;
      standing |= ob.centre.x() > 0.5 && std::abs(ob.range_m - 6.0) < 0.6;
    }
    EXPECT_TRUE(standing) << max_see_through;
    EXPECT_EQ(hovering, max_see_through >= 1.0) << max_see_through;
    EXPECT_EQ(r.rejected_see_through, max_see_through >= 1.0 ? 0 : 1);
  }
}

// The slope test (ObstacleOptions::min/max_rise_angle_deg). The water below an obstacle is falsely
// matched as the maritime renderer's reflections are (paper Fig. 2): 2.5 times its disparity at the
// obstacle's waterline falling to 1.2 times lower down. Below a wide boat the patch is tall against its
// depth below the horizon, and it reconstructs as a gentle ramp rising away from the camera; below a
// narrow far buoy it is short, and it reconstructs as an overhang leaning towards the camera with nothing
// on top. Both are dropped, each by its own side of the test. Kept whatever the setting: the boat, the
// buoy, a low pontoon (a steep front under a flat deck, seen from above) and a low hull whose deck
// overhangs its waterline by 0.1 m (a flared bow). The support test is off, so that the slope test alone
// is measured.
TEST(DetectorCloud, SlopeTestDropsFalseMatchRampsAndOverhangs) {
  const auto cam = tt::vga_camera();
  tt::RayScene scene;
  scene.boxes.push_back({{-4.5, 9.0, -0.3}, {-0.5, 9.4, 2.2}});  // a boat with its cabin
  scene.boxes.push_back({{0.0, 11.0, -0.3}, {1.0, 11.4, 1.2}});  // a narrow buoy
  scene.boxes.push_back({{1.0, 6.0, -0.2}, {2.5, 9.0, 0.45}});   // pontoon: deck 0.45 m, camera at 0.7 m
  scene.boxes.push_back({{4.0, 8.1, -0.2}, {5.0, 9.0, 0.3}});    // low hull ...
  scene.boxes.push_back({{4.0, 8.0, 0.3}, {5.0, 9.0, 0.6}});     // ... and its deck, 0.1 m further forward
  for (std::size_t i : {0, 1}) scene.false_patches.push_back(tt::reflection_patch(scene, cam, i));
  tt::RayCloudOptions o;
  o.depth_noise_px = 0.25;
  const auto rc = tt::ray_cast(scene, cam, o);
  tidewatch::PointCloud cloud;
  cloud.points = rc.points;
  int false_points = 0;
  for (int w : rc.box_of_point) false_points += w == -2;
  ASSERT_GT(false_points, 500);
  struct Setting {
    double min_deg, max_deg;
  };
  for (const Setting set : {Setting{0.0, 180.0}, Setting{18.0, 180.0}, Setting{0.0, 120.0}, Setting{18.0, 120.0}}) {
    ts::SurfaceConfig config;
    config.objects.max_see_through = 1.0;
    config.objects.min_rise_angle_deg = set.min_deg;
    config.objects.max_rise_angle_deg = set.max_deg;
    // The scene was built for epsilon's ramp unscaled (15 m). Scaled to this 500 px pair's f b (8 m), the
    // cut at the pontoon (6-9 m) rises from 0.12 m to 0.15-0.2 m, and its component is then not tested
    // whole (no rise fitted).
    config.above.epsilon_range_focal_baseline_px_m = 0.0;
    auto detector = make_detector(cam, config);
    const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{});
    const std::string what = "min " + std::to_string(set.min_deg) + " max " + std::to_string(set.max_deg);
    bool boat = false, buoy = false, pontoon = false, hull = false, ramp = false, overhang = false;
    for (const auto& ob : r.obstacles) {
      const double x = ob.centre.x(), range = ob.range_m;
      boat |= x < -1.0 && std::abs(range - 9.0) < 0.8;
      buoy |= x > -0.3 && x < 1.3 && std::abs(range - 11.0) < 1.0;
      pontoon |= x > 0.8 && x < 3.0 && range > 5.0 && range < 7.0;
      hull |= x > 3.5 && range > 8.0 && range < 10.0;
      ramp |= x < 0.0 && range < 6.0;
      overhang |= x > -0.5 && x < 1.0 && range > 3.5 && range < 8.0;
      const bool tested = set.min_deg > 0.0 || set.max_deg < 180.0;
      if (x > 0.8 && x < 3.0 && range > 5.0 && range < 7.0 && tested) {
        EXPECT_TRUE(ob.rise.fitted) << "pontoon";
        EXPECT_LT(ob.rise.correlation, 0.8) << "pontoon";
      }
      if (x < -1.0 && std::abs(range - 9.0) < 0.8) {
        EXPECT_FALSE(ob.rise.fitted) << "boat: above the camera";
      }
      if (x > 3.5 && range > 8.0 && range < 10.0 && tested) {
        EXPECT_TRUE(ob.rise.fitted) << "hull";
        EXPECT_GT(ob.rise.correlation, -0.8) << "hull";
        EXPECT_GT(ob.rise.angle_deg, 90.0) << "hull";
      }
    }
    EXPECT_TRUE(boat) << what;
    EXPECT_TRUE(buoy) << what;
    EXPECT_TRUE(pontoon) << what;
    EXPECT_TRUE(hull) << what;
    EXPECT_EQ(ramp, set.min_deg == 0.0) << what;
    EXPECT_EQ(overhang, set.max_deg == 180.0) << what;
    EXPECT_EQ(r.rejected_slope, (set.min_deg > 0.0 ? 1 : 0) + (set.max_deg < 180.0 ? 1 : 0)) << what;
  }
}

// The slope test's slices (ObstacleOptions::rise_slice_m, 0.2 m by default): a far boat's false-match
// patch reconstructs at about 1 / 2.5 of its depth, right beside a buoy standing there, and the flood
// fill joins the two. Tested whole, the component passes and its box spans both (IoU with the buoy's
// 0.27 when written); tested in slices, the patch's slices are removed and the buoy's box is its own
// (0.83). The support test is off, so that the slope test alone is measured.
TEST(DetectorCloud, SlopeTestSlicesPeelAFalsePatchOffAnObstacle) {
  const auto cam = tt::vga_camera();
  tt::RayScene scene;
  scene.boxes.push_back({{1.0, 15.0, -0.3}, {5.0, 15.5, 2.0}});  // far boat
  scene.boxes.push_back({{1.4, 5.2, -0.3}, {2.0, 5.6, 0.8}});    // buoy beside where its patch lands
  scene.false_patches.push_back(tt::reflection_patch(scene, cam, 0));
  const tidewatch::PointCloud cloud = ray_cloud(scene, cam);
  const tt::Rect buoy_truth = tt::ground_truth_box(scene, cam, scene.boxes[1]);
  for (double slice : {0.0, 0.2}) {
    ts::SurfaceConfig config;
    config.objects.max_see_through = 1.0;
    config.objects.rise_slice_m = slice;
    auto detector = make_detector(cam, config);
    const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{});
    const double best = best_kept_iou(r, buoy_truth);
    if (slice == 0.0) {
      EXPECT_LT(best, 0.5) << "whole components: the buoy's box takes in the patch";
      EXPECT_EQ(r.slope_slices, 0);
    } else {
      EXPECT_GE(best, 0.5) << "slices: the patch is peeled off";
      EXPECT_GT(r.slope_slices, 0);
    }
  }
}

// see_through() against a direct count over the same points written here (rays by angle).
TEST(DetectorCloud, SeeThroughCountsMatchReference) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> ux(-6, 6), uy(1, 20), uz(-0.1f, 1.0f);
  std::vector<Eigen::Vector3f> pts(20000);
  for (auto& p : pts) p = {ux(rng), uy(rng), uz(rng)};
  const double hc = 0.7, t0 = -0.1, t1 = 0.05, far = 8.0, low = 0.2, beyond = 0.5;
  int rays = 0, behind = 0;
  for (const auto& p : pts) {
    const double bearing = std::atan2(p.x(), p.y());
    if (bearing < std::atan(t0) || bearing > std::atan(t1)) continue;
    // Depression angle of the ray below the horizontal; it crosses forward = far at hc - far tan(angle).
    const double depression = std::atan2(hc - p.z(), p.y());
    const double z_at_far = hc - far * std::tan(depression);
    if (z_at_far < 0 || z_at_far > low) continue;
    ++rays;
    behind += p.y() > far + beyond ? 1 : 0;
  }
  const ts::SeeThrough st = ts::see_through(t0, t1, far, low, pts, hc, beyond);
  EXPECT_GT(rays, 20);
  EXPECT_NEAR(st.rays, rays, 2);  // float rounding at the window edges
  EXPECT_NEAR(st.beyond, behind, 2);
}

// bin_support_sample: the binned points are a permutation of the input; every bin holds exactly the
// points whose bin_of is that bin; and for random tangent windows, the bins bin_of(t0)..bin_of(t1) hold
// every point whose tangent lies in [t0, t1] (the property the support test relies on), checked against
// a scan of all points. Runs of equal tangents (as neighbouring pixels give) and a single bin included.
TEST(DetectorCloud, SupportBinsHoldEveryPointOfATangentWindow) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> ux(-8, 8), uy(0.1f, 20), uz(-0.2f, 0.5f);
  for (std::size_t bins : {1u, 7u, 256u}) {
    std::vector<Eigen::Vector3f> pts;
    std::vector<float> tangents;
    while (pts.size() < 5000) {
      const Eigen::Vector3f p(ux(rng), uy(rng), uz(rng));
      for (int k = 0; k < 1 + static_cast<int>(rng() % 6); ++k) {  // short runs of one point
        pts.push_back(p);
        tangents.push_back(p.x() / p.y());
      }
    }
    ts::SupportInput support;
    std::vector<Eigen::Vector3f> binned;
    std::vector<std::uint8_t> scratch;
    ts::bin_support_sample(pts, tangents, bins, support, binned, scratch);
    ASSERT_EQ(support.bin_start.size(), bins + 1);
    ASSERT_EQ(support.bin_start.back(), pts.size());
    ASSERT_EQ(binned.size(), pts.size());
    const auto key = [](const Eigen::Vector3f& p) { return std::make_tuple(p.x(), p.y(), p.z()); };
    std::vector<std::tuple<float, float, float>> a, b;
    for (const auto& p : pts) a.push_back(key(p));
    for (const auto& p : binned) b.push_back(key(p));
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b) << "bins " << bins;
    for (std::size_t bin = 0; bin < bins; ++bin)
      for (std::uint32_t i = support.bin_start[bin]; i < support.bin_start[bin + 1]; ++i) {
        ASSERT_EQ(support.bin_of(binned[i].x() / binned[i].y()), bin) << "bins " << bins;
      }
    std::uniform_real_distribution<float> ut(-80, 80);
    for (int trial = 0; trial < 200; ++trial) {
      float t0 = ut(rng), t1 = ut(rng);
      if (t0 > t1) std::swap(t0, t1);
      std::size_t inside = 0, found = 0;
      for (float t : tangents) inside += t >= t0 && t <= t1;
      for (std::uint32_t i = support.bin_start[support.bin_of(t0)]; i < support.bin_start[support.bin_of(t1) + 1]; ++i) {
        const float t = binned[i].x() / binned[i].y();
        found += t >= t0 && t <= t1;
      }
      ASSERT_EQ(found, inside) << "bins " << bins << " window " << t0 << " " << t1;
    }
  }
  ts::SupportInput empty;
  std::vector<Eigen::Vector3f> none;
  std::vector<std::uint8_t> scratch;
  ts::bin_support_sample({}, {}, 16, empty, none, scratch);
  EXPECT_EQ(empty.bin_start, std::vector<std::uint32_t>(17, 0));
  EXPECT_THROW(ts::bin_support_sample({}, {}, 0, empty, none, scratch), std::invalid_argument);
  EXPECT_THROW(ts::bin_support_sample({}, {}, 257, empty, none, scratch), std::invalid_argument);
}

// Algorithm 1 step 7 (the blocked, vectorised pass; without the local water level) against a plain loop
// in double precision: the points within the range limits and higher than epsilon above the fitted
// plane, in cloud order; the in-range count. With the thinning (above.thin_face_points), a point at range Z
// is kept when Z^2 >= Z0^2 u(i), u(i) the golden-ratio sequence of its cloud index i in 24-bit fixed point
// and Z0 = f s / sqrt(face points). Points within 1e-4 m of a limit (or 1e-3 m^2 of the thinning's bound)
// may go either way (float against double) and are not compared.
TEST(DetectorCloud, AboveSurfaceMatchesPlainFilter) {
  const auto cam = tt::vga_camera();
  const tt::RayScene scene = random_scene(21, cam);
  tidewatch::PointCloud cloud;
  cloud.points = tt::ray_cast(scene, cam, {}).points;
  // Add scattered points (near, far, high) so that every test of the pass is exercised, over many blocks.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-25.0f, 25.0f), z(0.2f, 30.0f);
  for (int i = 0; i < 30000; ++i) cloud.points.emplace_back(u(rng) * 0.5f, u(rng) * 0.1f, z(rng));
  std::size_t thinned_out_at_500 = 0;
  for (const double face_points : {0.0, 500.0}) {
    ts::SurfaceConfig config;
    config.level.enabled = false;  // the cut with the local water level: test_water_level.cpp
    config.above.near_epsilon_m = config.above.epsilon_m;  // one epsilon; the falling one: test_water_level.cpp
    config.above.thin_face_points = face_points;
    auto detector = make_detector(cam, config);
    const auto r = detector.detect_cloud(cloud, ts::ImuAttitude{scene.roll_rad, scene.pitch_rad, 0.0});
    const Eigen::Vector3d n = r.plane.normal();
    const double d = r.plane.offset(), eps = ts::SurfaceConfig{}.above.epsilon_m;
    const double rmin = ts::SurfaceConfig{}.range.min_range_m, rmax = ts::SurfaceConfig{}.range.max_range_m;
    const double z0 = face_points > 0.0 ? cam.f * config.density.min_obstacle_size_m / std::sqrt(face_points) : 0.0;
    std::vector<tidewatch::Point3f> expected, ambiguous;
    long in_range = 0, ambiguous_range = 0;
    std::size_t thinned_out = 0;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const tidewatch::Point3f& p = cloud.points[i];
      const Eigen::Vector3d q = p.cast<double>();
      const double range = q.norm(), h = n.dot(q) + d;
      const bool range_edge = std::abs(range - rmin) < 1e-4 || std::abs(range - rmax) < 1e-4;
      ambiguous_range += range_edge;
      const bool inside = range >= rmin && range <= rmax;
      in_range += inside;
      const double u24 = static_cast<double>((static_cast<std::uint32_t>(i) * 2654435769u) >> 8) / 16777216.0;
      const double thin_bound = z0 * z0 * u24;
      const bool thin_edge = std::abs(range * range - thin_bound) < 1e-3;
      const bool thin_keeps = range * range >= thin_bound;
      if (range_edge || (inside && (std::abs(h - eps) < 1e-4 || thin_edge))) {
        ambiguous.push_back(p);
      } else if (inside && h > eps) {
        if (thin_keeps) {
          expected.push_back(p);
        } else {
          ++thinned_out;
        }
      }
    }
    ASSERT_GT(expected.size(), 1000u);
    if (face_points == 0.0) {
      EXPECT_EQ(thinned_out, 0u);
    } else {
      thinned_out_at_500 = thinned_out;
    }
    EXPECT_NEAR(static_cast<double>(r.cloud_points), static_cast<double>(in_range), static_cast<double>(ambiguous_range));
    // Remove the ambiguous points from the result, then it must equal the expected list, in order.
    std::vector<tidewatch::Point3f> got;
    for (const auto& p : r.above_water.points) {
      bool amb = false;
      for (const auto& a : ambiguous) amb |= a == p;
      if (!amb) got.push_back(p);
    }
    ASSERT_EQ(got.size(), expected.size()) << "face points " << face_points;
    for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expected[i]) << "point " << i;
  }
  // The thinning took out a good share of the near points above the water.
  EXPECT_GT(thinned_out_at_500, 200u);
}
