// The matched mask, the window below an object and the hidden-base rule (surface/unseen_base.hpp) against
// direct per-pixel references.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <optional>
#include <random>

#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/unseen_base.hpp"

namespace ts = tidewatch::surface;

namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr double kFocal = 500.0, kCx = 320.0, kCy = 240.0;

Eigen::Matrix<double, 3, 4> projection() {
  Eigen::Matrix<double, 3, 4> p = Eigen::Matrix<double, 3, 4>::Zero();
  p << kFocal, 0, kCx, 0, 0, kFocal, kCy, 0, 0, 0, 1, 0;
  return p;
}

// Camera 0.7 m above level water (camera y points down), optionally rolled about the optical axis.
ts::PlaneFrame water_frame(double roll_rad = 0.0) {
  Eigen::Vector3d n(std::sin(roll_rad), -std::cos(roll_rad), 0.0);
  Eigen::Vector4d plane;
  plane << n, 0.7;
  return ts::make_plane_frame(plane);
}

ts::MatchedMask mask_of(const cv::Mat& matched, int first_column = 0) {
  ts::MatchedMask m;
  m.matched = matched;
  m.p1 = projection();
  m.first_column = first_column;
  return m;
}

// The plane-frame point at forward distance forward_m on the ray of pixel (u, v), computed by hand.
std::optional<Eigen::Vector3d> on_ray(double u, double v, double forward_m, const ts::PlaneFrame& frame) {
  const Eigen::Vector3d dir_camera((u - kCx) / kFocal, (v - kCy) / kFocal, 1.0);
  const Eigen::Vector3d origin = frame.to_plane(Eigen::Vector3d::Zero());
  const Eigen::Vector3d dir = frame.rotation * dir_camera;
  if (dir.y() <= 0) return std::nullopt;
  return origin + dir * ((forward_m - origin.y()) / dir.y());
}

}  // namespace

TEST(MatchedMask, MarksValidDisparitiesAndTheUnmatchableBand) {
  cv::Mat disparity(4, 200, CV_16S);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> d(-3 * 16, 40 * 16);
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x) disparity.at<short>(y, x) = static_cast<short>(d(rng));
  for (const int min_disparity : {0, 2}) {
    const ts::MatchedMask m = ts::matched_mask(disparity, min_disparity, 64, 15, projection());
    for (int y = 0; y < disparity.rows; ++y)
      for (int x = 0; x < disparity.cols; ++x)
        EXPECT_EQ(m.matched.at<std::uint8_t>(y, x) != 0, disparity.at<short>(y, x) >= min_disparity * 16);
    EXPECT_EQ(m.first_column, min_disparity + 64 - 1 + 7);
  }
  EXPECT_EQ(ts::matched_mask(disparity, 0, 512, 15, projection()).first_column, 200);  // clamped
  EXPECT_THROW(ts::matched_mask(cv::Mat(4, 4, CV_32F), 0, 16, 5, projection()), std::invalid_argument);
}

// Level camera: the window is a fronto-parallel rectangle, so its pixels are exactly those whose ray
// meets it.
TEST(BaseWindow, LevelCameraMatchesPerPixelRayTest) {
  const ts::PlaneFrame frame = water_frame();
  cv::Mat matched(kHeight, kWidth, CV_8U);
  cv::randu(matched, 0, 2);
  const ts::MatchedMask mask = mask_of(matched, 70);
  struct Case {
    double lo, hi, near, base;
  };
  for (const Case& c : {Case{-1.03, 0.77, 6.1, 0.53}, Case{-5.1, -1.3, 4.3, 0.41}, Case{0.21, 30.0, 3.3, 0.9}}) {
    const ts::BaseWindow w = ts::base_window(c.lo, c.hi, c.near, c.base, frame, mask);
    long pixels = 0, hits = 0;
    int x0 = kWidth, x1 = -1, y0 = kHeight, y1 = -1;
    for (int v = 0; v < kHeight; ++v) {
      for (int u = mask.first_column; u < kWidth; ++u) {
        const auto q = on_ray(u, v, c.near, frame);
        if (!q || q->x() < c.lo || q->x() > c.hi || q->z() < 0.0 || q->z() > c.base) continue;
        ++pixels;
        hits += matched.at<std::uint8_t>(v, u) ? 1 : 0;
        x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
      }
    }
    ASSERT_GT(pixels, 0);
    EXPECT_EQ(w.rect, cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1));
    EXPECT_EQ(w.pixels, pixels);
    EXPECT_EQ(w.matched, hits);
    EXPECT_NEAR(w.seen_fraction(), static_cast<double>(hits) / static_cast<double>(pixels), 1e-12);
  }
}

TEST(BaseWindow, RolledCameraContainsTheWindowAndEmptyCases) {
  const ts::PlaneFrame frame = water_frame(0.08);
  const ts::MatchedMask mask = mask_of(cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(1)));
  const ts::BaseWindow w = ts::base_window(-0.5, 0.8, 5.0, 0.6, frame, mask);
  ASSERT_GT(w.pixels, 0);
  EXPECT_EQ(w.matched, w.pixels);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const auto q = on_ray(u, v, 5.0, frame);
      if (q && q->x() >= -0.5 && q->x() <= 0.8 && q->z() >= 0.0 && q->z() <= 0.6) {
        EXPECT_TRUE(w.rect.contains({u, v})) << u << "," << v;
      }
    }
  EXPECT_EQ(ts::base_window(-0.5, 0.8, 5.0, 0.0, frame, mask).pixels, 0);   // no height
  EXPECT_EQ(ts::base_window(0.8, -0.5, 5.0, 0.6, frame, mask).pixels, 0);   // empty interval
  EXPECT_EQ(ts::base_window(-0.5, 0.8, -3.0, 0.6, frame, mask).pixels, 0);  // behind the camera
  EXPECT_EQ(ts::base_window(60, 80, 5.0, 0.6, frame, mask).pixels, 0);      // off the image
  EXPECT_DOUBLE_EQ(ts::BaseWindow{}.seen_fraction(), 1.0);                  // nothing to go by: seen
}

class UnmatchedSpan : public ::testing::TestWithParam<int> {};
namespace {
// Two clumps standing on the water (lowest points ~0.16 m; plane frame) and one floating 0.8-1.3 m above
// it, as a stereo camera sees a buoy behind a boat, or a false match.
struct Scene {
  ts::PlaneFrame frame = water_frame();
  std::vector<tidewatch::Point3f> points;
  ts::VoxelGrid grid;
  ts::DensityResult density;
};

Scene floating_scene() {
  Scene s;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> box(-0.3, 0.3);
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(-2.0, 6.0, 0.4), Eigen::Vector3d(2.5, 9.0, 0.4),
                                  Eigen::Vector3d(0.0, 7.0, 1.05)}) {
    for (int i = 0; i < 500; ++i)
      s.points.push_back(
          s.frame.to_camera(c + Eigen::Vector3d(box(rng), box(rng), box(rng) * 0.8)).cast<float>());
  }
  ts::DensityOptions d;
  d.voxel_size_m = 0.1;
  d.focal_px = 60;
  d.min_required_points = 5;
  ts::voxelise(s.points, s.frame, d, s.grid);
  std::vector<std::uint16_t> tmp;
  ts::threshold_density(s.grid, s.frame, d, 1.0, s.density, tmp);
  return s;
}

// extract_obstacles on the scene, with the support input (the matcher's mask, the depth spread).
ts::ObstacleResult extract(const Scene& s, const ts::ObstacleOptions& o, const ts::SupportInput& support) {
  return ts::extract_obstacles(s.points, s.grid, s.density, s.frame, o, nullptr, &support);
}

// The floating object dropped as a false match and the two on the water kept; no base rule kept anything.
void expect_dropped_as_floating(const ts::ObstacleResult& r) {
  EXPECT_EQ(r.obstacles.size(), 2u);
  EXPECT_EQ(r.rejected_floating, 1);
  EXPECT_EQ(r.kept_hidden_base, 0);
}
}  // namespace

TEST(ExtractObstacles, FloatingObjectIsDroppedWhateverIsSeenBelowIt) {
  Scene s = floating_scene();
  ts::ObstacleOptions o;
  o.min_points = 50;
  // No mask (a LIDAR cloud): the floating-object rule alone.
  const auto plain = ts::extract_obstacles(s.points, s.grid, s.density, s.frame, o);
  ASSERT_EQ(plain.obstacles.size(), 2u);
  EXPECT_EQ(plain.rejected_floating, 1);
  // The window below it matched on the far water, or not matched at all: dropped.
  ts::MatchedMask seen = mask_of(cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(1)));
  ts::SupportInput support;
  support.matched = &seen;
  expect_dropped_as_floating(extract(s, o, support));
  ts::MatchedMask unmatched = mask_of(cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(0)));
  support.matched = &unmatched;
  expect_dropped_as_floating(extract(s, o, support));
}

TEST(NearerPixels, CountsMatchedPixelsNearerThanADepth) {
  // Random disparities (some invalid) against a per-pixel depth test, Z = f b / d.
  constexpr double kFb = 100.0;  // f b, px m
  cv::Mat disparity(60, 80, CV_16S);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> d(-16, 60 * 16);
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x) disparity.at<short>(y, x) = static_cast<short>(d(rng));
  ts::MatchedMask m = ts::matched_mask(disparity, 0, 64, 5, projection(), kFb);
  ts::BaseWindow w;
  w.rect = cv::Rect(10, 5, 50, 40);
  w.pixels = w.rect.area();
  for (const double depth : {2.0, 5.0, 12.0, 40.0}) {
    long expected = 0;
    for (int y = w.rect.y; y < w.rect.y + w.rect.height; ++y)
      for (int x = w.rect.x; x < w.rect.x + w.rect.width; ++x) {
        const short v = disparity.at<short>(y, x);
        if (v > 0 && kFb / (v / 16.0) < depth) ++expected;
      }
    EXPECT_EQ(ts::nearer_pixels(w, m, depth), expected) << depth;
    EXPECT_GT(expected, 0) << depth;
  }
  // No f b, no depth or an empty window: no pixel.
  EXPECT_EQ(ts::nearer_pixels(w, m, 0.0), 0);
  EXPECT_EQ(ts::nearer_pixels(ts::BaseWindow{}, m, 5.0), 0);
  m.focal_baseline_px_m = 0.0;
  EXPECT_EQ(ts::nearer_pixels(w, m, 5.0), 0);
}

TEST(ExtractObstacles, FloatingObjectKeptOverANearerObjectThatHidesItsBase) {
  Scene s = floating_scene();
  ts::ObstacleOptions o;
  o.min_points = 50;
  constexpr double kFb = 100.0;
  const auto disparity_at = [&](double depth_m) { return cv::Scalar(16.0 * kFb / depth_m); };
  // Water 20 m away below the floating object (the far water a false match floats in front of): dropped.
  cv::Mat disparity(kHeight, kWidth, CV_16S, disparity_at(20.0));
  ts::MatchedMask water = ts::matched_mask(disparity, 0, 16, 5, projection(), kFb);
  ts::SupportInput support;
  support.matched = &water;
  expect_dropped_as_floating(extract(s, o, support));
  // A nearer body (3 m) over the whole window below it: kept, its base on the water.
  const ts::BaseWindow window = ts::base_window(-0.3, 0.3, 6.7, 0.75, s.frame, water);
  ASSERT_GT(window.pixels, o.min_window_px);
  cv::Mat occluded = disparity.clone();
  occluded(window.rect).setTo(disparity_at(3.0));
  ts::MatchedMask hidden = ts::matched_mask(occluded, 0, 16, 5, projection(), kFb);
  support.matched = &hidden;
  const auto kept = extract(s, o, support);
  ASSERT_EQ(kept.obstacles.size(), 3u);
  EXPECT_EQ(kept.rejected_floating, 0);
  EXPECT_EQ(kept.kept_hidden_base, 1);
  int flagged = 0;
  for (const auto& ob : kept.obstacles) {
    if (!ob.base_hidden) continue;
    ++flagged;
    EXPECT_EQ(ob.min_plane.z(), 0.0);
    EXPECT_EQ(ob.min_view.z(), 0.0);
    EXPECT_NEAR(ob.centre.norm(), (s.frame.to_camera({0.0, 7.0, 1.05})).norm(), 0.1);
  }
  EXPECT_EQ(flagged, 1);
  // The nearer body over only the window's upper third (less than min_hidden_below = 0.5): dropped.
  cv::Mat partly = disparity.clone();
  partly(cv::Rect(window.rect.x, window.rect.y, window.rect.width, window.rect.height / 3)).setTo(disparity_at(3.0));
  ts::MatchedMask third = ts::matched_mask(partly, 0, 16, 5, projection(), kFb);
  support.matched = &third;
  EXPECT_EQ(extract(s, o, support).rejected_floating, 1);
  // Nearer than the object by less than the margin (tolerance 0.1 m + 3 dz, dz = 0.01 Z^2 here): dropped.
  support.matched = &hidden;
  support.depth_spread_per_m2 = 0.01;  // 3 dz = 1.3-1.4 m at 6.7 m: the body at 3 m is still nearer
  EXPECT_EQ(extract(s, o, support).kept_hidden_base, 1);
  support.depth_spread_per_m2 = 0.1;  // 3 dz > 13 m: nothing counts as nearer
  EXPECT_EQ(extract(s, o, support).rejected_floating, 1);
  support.depth_spread_per_m2 = 0.0;
  // Off: dropped as floating.
  o.min_hidden_below = 0.0;
  EXPECT_EQ(extract(s, o, support).rejected_floating, 1);
  o.min_hidden_below = 1.5;
  EXPECT_THROW(extract(s, o, support), std::invalid_argument);
}

