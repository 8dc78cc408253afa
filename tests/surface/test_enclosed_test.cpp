// The enclosure test (surface/enclosed_test.hpp): a box inside a nearer obstacle's box, surrounded by
// that obstacle's surface, is a patch of wrong disparities; one seen past the nearer obstacle is kept.
// The ring counts are checked against a per-pixel loop.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

#include "support/expect_error.hpp"
#include "tidewatch/surface/config.hpp"
#include "tidewatch/surface/enclosed_test.hpp"

namespace ts = tidewatch::surface;

namespace {

constexpr int kWidth = 320, kHeight = 240;
constexpr double kFocalBaseline = 933.0 * 0.2;  // f b, px m
constexpr double kSpread = 0.5 / kFocalBaseline;  // sigma_d / (f b), 1/m
constexpr double kTolerance = 0.1;

short disparity16_at(double depth_m) { return static_cast<short>(std::lround(16.0 * kFocalBaseline / depth_m)); }

// A scene: far water (20 m) everywhere, a near body (3 m) in `body`, and a patch of points at
// `patch_depth_m` in `patch`; unmatched pixels (-16) in `unmatched` (drawn last).
struct Scene {
  cv::Mat disparity16 = cv::Mat(kHeight, kWidth, CV_16S, cv::Scalar(disparity16_at(20.0)));
  ts::MatchedMask mask() const {
    ts::MatchedMask m = ts::matched_mask(disparity16, 0, 64, 15, Eigen::Matrix<double, 3, 4>::Zero(), kFocalBaseline);
    m.first_column = 0;
    return m;
  }
};

Scene scene(const cv::Rect& body, const cv::Rect& patch, double patch_depth_m, const cv::Rect& unmatched = {}) {
  Scene s;
  s.disparity16(body).setTo(disparity16_at(3.0));
  s.disparity16(patch).setTo(disparity16_at(patch_depth_m));
  if (unmatched.area() > 0) s.disparity16(unmatched).setTo(-16);
  return s;
}

ts::Obstacle obstacle(double range_m, int points) {
  ts::Obstacle o;
  o.range_m = range_m;
  o.point_count = points;
  o.min_camera = Eigen::Vector3d(0.0, 0.0, range_m);
  return o;
}

ts::ImageBox box_of(const cv::Rect& r) { return {double(r.x), double(r.y), double(r.width), double(r.height)}; }

// Obstacle 0: the near body (3 m, many points); obstacle 1: the patch at patch_depth_m.
struct Case {
  std::vector<ts::Obstacle> obstacles;
  ts::BoxResult boxes;
};

Case two_boxes(const cv::Rect& body, const cv::Rect& patch, double patch_depth_m) {
  Case c;
  c.obstacles = {obstacle(3.0, 20000), obstacle(patch_depth_m, 200)};
  c.boxes.boxes = {box_of(body), box_of(patch)};
  c.boxes.kept = {true, true};
  return c;
}

// The ring around `inner` (grown by r, clipped) counted pixel by pixel.
struct Ring {
  long pixels = 0, matched = 0, nearer = 0;
};
Ring ring_by_loop(const cv::Mat& disparity16, const cv::Rect& inner, int r, double depth_m) {
  Ring ring;
  const double margin = kTolerance + 3.0 * depth_m * depth_m * kSpread;
  for (int y = inner.y - r; y < inner.y + inner.height + r; ++y) {
    for (int x = inner.x - r; x < inner.x + inner.width + r; ++x) {
      if (x < 0 || y < 0 || x >= kWidth || y >= kHeight || inner.contains(cv::Point(x, y))) continue;
      ++ring.pixels;
      const short d = disparity16.at<short>(y, x);
      if (d < 0) continue;
      ++ring.matched;
      if (kFocalBaseline * 16.0 / d < depth_m - margin) ++ring.nearer;
    }
  }
  return ring;
}

ts::EnclosedResult run(Case& c, const Scene& s, const ts::EnclosedOptions& options = {}) {
  return ts::drop_enclosed_fragments(c.obstacles, s.mask(), kSpread, kTolerance, options, c.boxes);
}

}  // namespace

TEST(EnclosedTest, PatchSurroundedByTheNearerBodyIsDropped) {
  const cv::Rect body(60, 60, 200, 120), patch(140, 100, 30, 20);
  const Scene s = scene(body, patch, 6.4);
  Case c = two_boxes(body, patch, 6.4);
  const auto r = run(c, s);
  ASSERT_EQ(r.checks.size(), 2u);
  EXPECT_FALSE(r.checks[0].checked);  // nothing nearer encloses the body
  ASSERT_TRUE(r.checks[1].checked);
  EXPECT_EQ(r.checks[1].enclosing, 0);
  const Ring ring = ring_by_loop(s.disparity16, patch, ts::EnclosedOptions{}.ring_px, 6.4);
  EXPECT_EQ(r.checks[1].ring_pixels, ring.pixels);
  EXPECT_EQ(r.checks[1].ring_matched, ring.matched);
  EXPECT_EQ(r.checks[1].ring_nearer, ring.nearer);
  EXPECT_EQ(ring.nearer, ring.pixels);  // the scene is what the test means: the ring is all body
  EXPECT_TRUE(r.checks[1].dropped);
  EXPECT_EQ(r.dropped, 1);
  EXPECT_TRUE(c.boxes.kept[0]);
  EXPECT_FALSE(c.boxes.kept[1]);
}

TEST(EnclosedTest, ObstacleSeenOverTheBodysTopIsKept) {
  // A buoy 13 m away behind the boat: its lower part hidden by the body, its top against the far water.
  const cv::Rect body(60, 60, 200, 120), buoy(140, 50, 30, 30);
  Scene s;
  s.disparity16(buoy).setTo(disparity16_at(13.0));
  s.disparity16(body).setTo(disparity16_at(3.0));
  // The boat's box reaches above the buoy (a cabin beside it), so the buoy's box lies inside it.
  const cv::Rect boat_box(60, 30, 200, 150);
  Case c = two_boxes(boat_box, buoy, 13.0);
  const auto r = run(c, s);
  ASSERT_TRUE(r.checks[1].checked);
  const Ring ring = ring_by_loop(s.disparity16, buoy, ts::EnclosedOptions{}.ring_px, 13.0);
  EXPECT_EQ(r.checks[1].ring_matched, ring.matched);
  EXPECT_EQ(r.checks[1].ring_nearer, ring.nearer);
  EXPECT_GT(ring.nearer, 0);                // the body beside and below it ...
  EXPECT_LT(ring.nearer, 0.7 * ring.matched);  // ... but water above and beside its top
  EXPECT_FALSE(r.checks[1].dropped);
  EXPECT_TRUE(c.boxes.kept[1]);
}

TEST(EnclosedTest, NeedsANearerEnclosingObstacleWithMorePoints) {
  const cv::Rect body(60, 60, 200, 120), patch(140, 100, 30, 20);
  const Scene s = scene(body, patch, 6.4);
  {
    Case c = two_boxes(body, patch, 6.4);
    c.obstacles[0].point_count = 100;  // fewer points than the patch
    EXPECT_FALSE(run(c, s).checks[1].checked);
  }
  {
    Case c = two_boxes(body, patch, 6.4);
    c.obstacles[0].range_m = 8.0;  // not nearer
    EXPECT_FALSE(run(c, s).checks[1].checked);
  }
  {
    Case c = two_boxes(body, cv::Rect(250, 100, 30, 20), 6.4);  // two thirds outside the body's box
    EXPECT_FALSE(run(c, s).checks[1].checked);
  }
  {
    Case c = two_boxes(body, patch, 6.4);
    c.boxes.kept[0] = false;  // the enclosing box was dropped before
    EXPECT_FALSE(run(c, s).checks[1].checked);
  }
}

TEST(EnclosedTest, UnmatchedRingIsInconclusive) {
  // A plain hull: the body unmatched, the patch of wrong disparities on it.
  const cv::Rect body(60, 60, 200, 120), patch(140, 100, 30, 20);
  Scene t;
  t.disparity16(body).setTo(-16);
  t.disparity16(patch).setTo(disparity16_at(6.4));
  Case c = two_boxes(body, patch, 6.4);
  const auto r = run(c, t);
  ASSERT_TRUE(r.checks[1].checked);
  EXPECT_EQ(r.checks[1].ring_matched, 0);
  EXPECT_FALSE(r.checks[1].dropped);
  // With a share of the ring matched (on the body: two rows above the patch) it is decided and dropped.
  t.disparity16(cv::Rect(136, 96, 38, 2)).setTo(disparity16_at(3.0));
  Case d = two_boxes(body, patch, 6.4);
  const auto r2 = run(d, t);
  const Ring ring = ring_by_loop(t.disparity16, patch, 4, 6.4);
  EXPECT_EQ(r2.checks[1].ring_matched, ring.matched);
  EXPECT_EQ(ring.matched, 76);
  EXPECT_TRUE(r2.checks[1].dropped);
  // ... but not when more of the ring must be matched.
  ts::EnclosedOptions strict;
  strict.min_ring_matched = 0.5;
  Case e = two_boxes(body, patch, 6.4);
  EXPECT_FALSE(run(e, t, strict).checks[1].dropped);
}

TEST(EnclosedTest, PatchWithinTheDepthMarginIsKept) {
  // A patch only just behind the body (within tolerance + 3 dz) is not "seen through" it.
  const cv::Rect body(60, 60, 200, 120), patch(140, 100, 30, 20);
  const double depth = 3.0 + 0.5 * (kTolerance + 3.0 * 9.0 * kSpread);
  const Scene s = scene(body, patch, depth);
  Case c = two_boxes(body, patch, depth);
  c.obstacles[0].range_m = 2.9;
  const auto r = run(c, s);
  ASSERT_TRUE(r.checks[1].checked);
  EXPECT_EQ(r.checks[1].ring_nearer, 0);
  EXPECT_FALSE(r.checks[1].dropped);
}

TEST(EnclosedTest, RingClippedAtTheImageEdge) {
  const cv::Rect body(0, 0, 200, 120), patch(0, 0, 30, 20);
  const Scene s = scene(body, patch, 6.4);
  Case c = two_boxes(body, patch, 6.4);
  const auto r = run(c, s);
  ASSERT_TRUE(r.checks[1].checked);
  const Ring ring = ring_by_loop(s.disparity16, patch, 4, 6.4);
  EXPECT_EQ(r.checks[1].ring_pixels, ring.pixels);
  EXPECT_EQ(ring.pixels, 34 * 24 - 30 * 20);
  EXPECT_TRUE(r.checks[1].dropped);
}

TEST(EnclosedTest, DisabledOrNoDisparityLeavesBoxesAlone) {
  const cv::Rect body(60, 60, 200, 120), patch(140, 100, 30, 20);
  const Scene s = scene(body, patch, 6.4);
  ts::EnclosedOptions off;
  off.enabled = false;
  Case c = two_boxes(body, patch, 6.4);
  EXPECT_EQ(run(c, s, off).dropped, 0);
  EXPECT_TRUE(c.boxes.kept[1]);
  ts::MatchedMask no_depth = s.mask();
  no_depth.focal_baseline_px_m = 0.0;
  Case d = two_boxes(body, patch, 6.4);
  EXPECT_EQ(ts::drop_enclosed_fragments(d.obstacles, no_depth, kSpread, kTolerance, {}, d.boxes).dropped, 0);
}

TEST(EnclosedTest, BadOptionsAndSizesAreErrors) {
  using tidewatch::testing::expect_error_naming;
  ts::EnclosedOptions o;
  o.min_cover = 0.0;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "enclosed.min_cover");
  o = {};
  o.ring_px = 0;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "enclosed.ring_px");
  o = {};
  o.min_nearer_share = std::nan("");
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "enclosed.min_nearer_share");
  o = {};
  o.min_ring_matched = 1.5;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "enclosed.min_ring_matched");
  ts::SurfaceConfig config;
  config.enclosed.min_nearer_share = -1.0;
  expect_error_naming<tidewatch::ConfigError>([&] { config.validate(); }, "enclosed.min_nearer_share");
  const Scene s = scene(cv::Rect(60, 60, 200, 120), cv::Rect(140, 100, 30, 20), 6.4);
  Case c = two_boxes(cv::Rect(60, 60, 200, 120), cv::Rect(140, 100, 30, 20), 6.4);
  c.boxes.kept.pop_back();
  expect_error_naming<std::invalid_argument>([&] { run(c, s); }, "one box per obstacle");
}
