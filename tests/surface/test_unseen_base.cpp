// The unseen-base and hidden-base rules and the widening over unmatched bodies (surface/unseen_base.hpp,
// surface/unseen_growth.hpp) against direct per-pixel references.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <optional>
#include <random>

#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/unseen_base.hpp"
#include "tidewatch/surface/unseen_growth.hpp"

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

// unmatched_span written out directly: each stop test counts the matched pixels of the run afresh.
std::pair<int, int> reference_span(const cv::Rect& r, const cv::Mat& matched, int first_column, int max_walk,
                                   const std::vector<cv::Rect>& blocked, int run) {
  auto is_blocked = [&](int x, int y) {
    for (const auto& b : blocked)
      if (b.contains({x, y})) return true;
    return false;
  };
  std::vector<int> lefts, rights;
  for (int y = r.y; y < r.y + r.height; ++y) {
    for (int side : {-1, +1}) {
      const int start = side < 0 ? r.x - 1 : r.x + r.width;
      std::optional<int> bound;  // the unmatched part's end (exclusive on the right, inclusive on the left)
      bool gave_up = false;
      for (int k = 0;; ++k) {
        const int x = start + side * k;
        const bool past_limit = side < 0 ? x < first_column : x >= matched.cols;
        if (past_limit) {
          if (side > 0) bound = matched.cols;
          else if (first_column == 0) bound = 0;
          break;
        }
        if (k >= max_walk) {
          gave_up = true;
          break;
        }
        if (is_blocked(x, y)) {
          bound = side < 0 ? x + 1 : x;
          break;
        }
        if (!matched.at<std::uint8_t>(y, x)) continue;
        const int j0 = std::max(0, k - run + 1);
        int count = 0, first_j = -1;
        for (int j = j0; j <= k; ++j) {
          if (matched.at<std::uint8_t>(y, start + side * j)) {
            ++count;
            if (first_j < 0) first_j = j;
          }
        }
        if (2 * count >= k - j0 + 1) {
          const int col = start + side * first_j;
          bound = side < 0 ? col + 1 : col;
          break;
        }
      }
      if (bound && !gave_up) (side < 0 ? lefts : rights).push_back(*bound);
    }
  }
  auto median = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const std::size_t enough = static_cast<std::size_t>(r.height + 1) / 2;
  const int left = lefts.size() >= enough ? std::min(median(lefts), r.x) : r.x;
  const int right = rights.size() >= enough ? std::max(median(rights), r.x + r.width) : r.x + r.width;
  return {left, right};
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

TEST(PixelRay, PassesThroughThePixel) {
  const ts::PlaneFrame frame = water_frame(0.05);
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{10, 400}, {320, 240}, {600.5, 300.25}}) {
    const ts::PixelRay ray = ts::pixel_ray(u, v, frame, projection());
    const Eigen::Vector3d p = frame.to_camera(ray.origin + 7.0 * ray.direction);
    EXPECT_NEAR(kFocal * p.x() / p.z() + kCx, u, 1e-9);
    EXPECT_NEAR(kFocal * p.y() / p.z() + kCy, v, 1e-9);
  }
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

TEST_P(UnmatchedSpan, MatchesDirectWalk) {
  std::mt19937 rng(static_cast<unsigned>(GetParam()));
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> col(0, 199), len(1, 60);
  for (int trial = 0; trial < 40; ++trial) {
    // Rows: matched noise, with an unmatched run around the window of random width on each side.
    cv::Mat matched(12, 200, CV_8U);
    const double density = u(rng);
    const int wx = 40 + col(rng) / 2, ww = 1 + len(rng) / 3;
    const int gap_left = len(rng), gap_right = len(rng);
    for (int y = 0; y < matched.rows; ++y)
      for (int x = 0; x < matched.cols; ++x) {
        const bool in_gap = x >= wx - gap_left + (y % 3) && x < wx + ww + gap_right - (y % 2);
        matched.at<std::uint8_t>(y, x) = !in_gap && u(rng) < density ? 1 : 0;
      }
    const int first_column = trial % 3 == 0 ? 0 : col(rng) / 6;
    ts::BaseWindow w;
    w.rect = cv::Rect(std::max(wx, first_column), 2 + trial % 4, ww, 3 + trial % 7);
    std::vector<cv::Rect> blocked;
    if (trial % 2) blocked.emplace_back(col(rng), col(rng) % 12, len(rng), 1 + len(rng) % 10);
    const int max_walk = trial % 5 == 0 ? 15 : 1000, run = 1 + trial % 9;
    const ts::MatchedMask mask = mask_of(matched, first_column);
    EXPECT_EQ(ts::unmatched_span(w, mask, max_walk, blocked, run),
              reference_span(w.rect, matched, first_column, max_walk, blocked, run))
        << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, UnmatchedSpan, ::testing::Values(1, 2, 3, 4));

TEST(UnmatchedSpanCases, StopsAtWaterGivesUpOrIsBlocked) {
  cv::Mat matched(10, 300, CV_8U, cv::Scalar(1));
  matched(cv::Rect(100, 0, 120, 10)).setTo(0);  // the body: columns 100..219 unmatched
  ts::BaseWindow w;
  w.rect = cv::Rect(150, 2, 20, 6);
  const ts::MatchedMask mask = mask_of(matched, 30);
  EXPECT_EQ(ts::unmatched_span(w, mask, 1000), std::make_pair(100, 220));
  // Walks of 40 px reach the water on neither side (50 px away each): no growth.
  EXPECT_EQ(ts::unmatched_span(w, mask, 40), std::make_pair(150, 170));
  EXPECT_EQ(ts::unmatched_span(w, mask, 60), std::make_pair(100, 220));
  // A nearer object's box over columns 120..129 stops the left walk there.
  EXPECT_EQ(ts::unmatched_span(w, mask, 1000, {cv::Rect(120, 0, 10, 10)}), std::make_pair(130, 220));
  // The body runs into the unmatchable band on the left: its end is unknown there.
  cv::Mat open_left = matched.clone();
  open_left(cv::Rect(0, 0, 100, 10)).setTo(0);
  EXPECT_EQ(ts::unmatched_span(w, mask_of(open_left, 30), 1000), std::make_pair(150, 220));
  // ... but the image edge is an end (first_column 0), as it is on the right.
  EXPECT_EQ(ts::unmatched_span(w, mask_of(open_left, 0), 1000), std::make_pair(0, 220));
  EXPECT_THROW(ts::unmatched_span(w, mask, 10, {}, 0), std::invalid_argument);
}

namespace {
// Two clumps standing on the water (lowest points ~0.16 m; plane frame) and one floating 0.8-1.3 m above it, as a stereo camera sees a
// cabin over a hull it could not match.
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
  EXPECT_EQ(r.kept_unseen_base, 0);
  EXPECT_EQ(r.kept_hidden_base, 0);
}
}  // namespace

TEST(ExtractObstacles, FloatingObjectKeptOnlyOverAnUnmatchedWindow) {
  Scene s = floating_scene();
  ts::ObstacleOptions o;
  o.min_points = 50;
  // No mask (a LIDAR cloud): the floating-object rule alone.
  const auto plain = ts::extract_obstacles(s.points, s.grid, s.density, s.frame, o);
  ASSERT_EQ(plain.obstacles.size(), 2u);
  EXPECT_EQ(plain.rejected_floating, 1);
  // The window below it matched: a false match, dropped.
  ts::MatchedMask seen = mask_of(cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(1)));
  ts::SupportInput support;
  support.matched = &seen;
  expect_dropped_as_floating(extract(s, o, support));
  // Unmatched below it only: kept, its base on the water, the window recorded.
  cv::Mat hull(kHeight, kWidth, CV_8U, cv::Scalar(1));
  const ts::BaseWindow expected = ts::base_window(-0.3, 0.3, 6.7, 0.75, s.frame, seen);
  hull(cv::Rect(0, expected.rect.y, kWidth, expected.rect.height)).setTo(0);
  ts::MatchedMask unseen = mask_of(hull);
  support.matched = &unseen;
  const auto kept = extract(s, o, support);
  ASSERT_EQ(kept.obstacles.size(), 3u);
  EXPECT_EQ(kept.rejected_floating, 0);
  EXPECT_EQ(kept.kept_unseen_base, 1);
  int flagged = 0;
  for (const auto& ob : kept.obstacles) {
    if (!ob.base_unseen) continue;
    ++flagged;
    EXPECT_EQ(ob.min_plane.z(), 0.0);
    EXPECT_EQ(ob.min_view.z(), 0.0);
    EXPECT_NEAR(ob.centre.norm(), (s.frame.to_camera({0.0, 7.0, 1.05})).norm(), 0.1);
    // Its window, recomputed from its measured extents (before the base was set on the water).
    double lowest = 1e9;
    for (const auto& p : ob.member_points) lowest = std::min(lowest, s.frame.to_plane(p.cast<double>()).z());
    EXPECT_EQ(ob.unseen_window_px,
              ts::base_window(ob.min_plane.x(), ob.max_plane.x(), ob.min_plane.y(), lowest, s.frame, unseen).rect);
  }
  EXPECT_EQ(flagged, 1);
  // Off, or a window below min_window_px: dropped as before.
  o.max_seen_below = 0.0;
  EXPECT_EQ(extract(s, o, support).obstacles.size(), 2u);
  o.max_seen_below = 0.3;
  o.min_window_px = 1000000;
  EXPECT_EQ(extract(s, o, support).obstacles.size(), 2u);
  o.min_window_px = 200;
  o.max_seen_below = 1.5;
  EXPECT_THROW(extract(s, o, support), std::invalid_argument);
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
  o.max_seen_below = 0.0;  // the unseen-base rule off: the window is matched throughout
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
  EXPECT_EQ(kept.kept_unseen_base, 0);
  int flagged = 0;
  for (const auto& ob : kept.obstacles) {
    if (!ob.base_hidden) continue;
    ++flagged;
    EXPECT_FALSE(ob.base_unseen);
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

namespace {
// A kept cabin 8 m ahead (level camera, bearing 0: view frame = plane frame) over a window of rows.
ts::Obstacle cabin(const ts::PlaneFrame& frame, const ts::MatchedMask& mask) {
  ts::Obstacle o;
  o.base_unseen = true;
  o.min_plane = {0.0, 8.0, 0.0};
  o.max_plane = {1.0, 9.0, 1.5};
  o.min_view = o.min_plane;
  o.max_view = o.max_plane;
  o.unseen_window_px = ts::base_window(0.0, 1.0, 8.0, 0.6, frame, mask).rect;
  o.range_m = 8.0;
  return o;
}
}  // namespace

TEST(GrowUnseenBodies, WidensToTheUnmatchedRegionsEnds) {
  const ts::PlaneFrame frame = water_frame();
  const ts::MatchedMask probe = mask_of(cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(1)));
  const cv::Rect window = cabin(frame, probe).unseen_window_px;
  ASSERT_GT(window.area(), 0);
  // The hull: unmatched from column 200 to 449 in the window's rows.
  cv::Mat matched(kHeight, kWidth, CV_8U, cv::Scalar(1));
  matched(cv::Rect(200, 0, 250, kHeight)).setTo(0);
  const ts::MatchedMask mask = mask_of(matched);
  ASSERT_LT(200, window.x);
  ASSERT_GT(450, window.x + window.width);
  ts::BoxOptions boxes;
  std::vector<ts::Obstacle> obstacles{cabin(frame, mask)};
  EXPECT_EQ(ts::grow_unseen_bodies(obstacles, frame, mask, 6.0, boxes), 1);
  // The sides: the rays of columns 200 and 449 at the near side, 8 m ahead.
  EXPECT_NEAR(obstacles[0].min_plane.x(), (200 - kCx) / kFocal * 8.0, 1e-6);
  EXPECT_NEAR(obstacles[0].max_plane.x(), (449 - kCx) / kFocal * 8.0, 1e-6);
  EXPECT_NEAR(obstacles[0].min_view.x(), obstacles[0].min_plane.x(), 1e-6);
  EXPECT_NEAR(obstacles[0].max_view.x(), obstacles[0].max_plane.x(), 1e-6);
  EXPECT_EQ(obstacles[0].min_plane.y(), 8.0);  // forward and height untouched
  EXPECT_EQ(obstacles[0].max_view.z(), 1.5);
  // At most max_growth_m on each side: 0.5 m at 8 m is 31 px, and neither walk finds the water so near.
  obstacles = {cabin(frame, mask)};
  EXPECT_EQ(ts::grow_unseen_bodies(obstacles, frame, mask, 0.5, boxes), 0);
  EXPECT_EQ(obstacles[0].min_plane.x(), 0.0);
  EXPECT_EQ(obstacles[0].max_plane.x(), 1.0);
  // Off, and objects not kept by the rule, are left alone.
  obstacles = {cabin(frame, mask)};
  EXPECT_EQ(ts::grow_unseen_bodies(obstacles, frame, mask, 0.0, boxes), 0);
  obstacles[0].base_unseen = false;
  EXPECT_EQ(ts::grow_unseen_bodies(obstacles, frame, mask, 6.0, boxes), 0);
  EXPECT_EQ(obstacles[0].min_plane.x(), 0.0);
  // A nearer obstacle whose box covers the columns left of the window stops the walk at its box.
  ts::Obstacle nearer;
  nearer.min_plane = nearer.min_view = {-1.3, 4.0, 0.0};
  nearer.max_plane = nearer.max_view = {-0.6, 4.5, 1.5};
  nearer.range_m = 4.0;
  const ts::ImageBox nb = ts::project_cuboid(nearer.view_cuboid_corners(frame), mask.p1, kWidth, kHeight, 0.1);
  ASSERT_LT(nb.y, window.y);
  ASSERT_GT(nb.y + nb.height, window.y + window.height);
  ASSERT_GT(nb.x + nb.width, 200);
  obstacles = {nearer, cabin(frame, mask)};
  ts::grow_unseen_bodies(obstacles, frame, mask, 6.0, boxes);
  const int stop = static_cast<int>(std::ceil(nb.x + nb.width));
  EXPECT_NEAR(obstacles[1].min_plane.x(), (stop - kCx) / kFocal * 8.0, 1e-6);
  EXPECT_NEAR(obstacles[1].max_plane.x(), (449 - kCx) / kFocal * 8.0, 1e-6);
}
