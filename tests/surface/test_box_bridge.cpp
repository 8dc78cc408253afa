// Bridging a gap (surface/box_bridge.hpp): two boxes at one depth, split by a nearer obstacle in front of
// the gap between them, become one; two obstacles with the water between them do not.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

#include "support/expect_error.hpp"
#include "tidewatch/surface/box_bridge.hpp"
#include "tidewatch/surface/config.hpp"

namespace ts = tidewatch::surface;

namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr double kFocal = 933.0, kFocalBaseline = kFocal * 0.2;
constexpr double kSpread = 0.5 / kFocalBaseline;
constexpr double kTolerance = 0.1;
constexpr int kFirstColumn = 134;

short disparity16_at(double depth_m) { return static_cast<short>(std::lround(16.0 * kFocalBaseline / depth_m)); }

// Far water (40 m) everywhere; callers paint bodies, gaps and unmatched pixels (-16).
struct Scene {
  cv::Mat disparity16 = cv::Mat(kHeight, kWidth, CV_16S, cv::Scalar(disparity16_at(40.0)));
  ts::MatchedMask mask() const {
    Eigen::Matrix<double, 3, 4> p1 = Eigen::Matrix<double, 3, 4>::Zero();
    p1(0, 0) = kFocal;
    ts::MatchedMask m = ts::matched_mask(disparity16, 0, 128, 15, p1, kFocalBaseline);
    EXPECT_EQ(m.first_column, kFirstColumn);
    return m;
  }
};

// An obstacle at forward distances [near_m, far_m] (plane frame and camera z alike, for these tests).
ts::Obstacle obstacle(double near_m, double far_m, int points) {
  ts::Obstacle o;
  o.range_m = near_m;
  o.point_count = points;
  o.min_plane = Eigen::Vector3d(0.0, near_m, 0.2);
  o.max_plane = Eigen::Vector3d(1.0, far_m, 1.5);
  o.min_camera = Eigen::Vector3d(0.0, 0.0, near_m);
  o.max_camera = Eigen::Vector3d(1.0, 0.5, far_m);
  return o;
}

ts::ImageBox box_of(const cv::Rect& r) { return {double(r.x), double(r.y), double(r.width), double(r.height)}; }

struct Case {
  std::vector<ts::Obstacle> obstacles;
  ts::BoxResult boxes;
};

// Obstacle 0: a boat's body at 16.4-19 m, box `body`; obstacle 1: a sliver at 17.3-18.6 m, box `sliver`.
Case body_and_sliver(const cv::Rect& body, const cv::Rect& sliver) {
  Case c;
  c.obstacles = {obstacle(16.4, 19.0, 6500), obstacle(17.3, 18.6, 130)};
  c.boxes.boxes = {box_of(body), box_of(sliver)};
  c.boxes.kept = {true, true};
  return c;
}

const cv::Rect kBody(355, 300, 150, 95), kSliver(270, 350, 14, 44), kGap(284, 350, 71, 44);

ts::BridgeResult run(Case& c, const Scene& s, const ts::BridgeOptions& options = {}) {
  return ts::bridge_occluded_gaps(c.obstacles, s.mask(), kSpread, kTolerance, options, c.boxes);
}

// The body at 17 m and the sliver at 18 m; the gap matched on the boat (17 m) except `unmatched` of its
// columns (from the left) and `farther` of them on the far water.
Scene split_hull(double unmatched, double farther) {
  Scene s;
  s.disparity16(kBody).setTo(disparity16_at(17.0));
  s.disparity16(kSliver).setTo(disparity16_at(18.0));
  const int nu = static_cast<int>(std::lround(unmatched * kGap.width));
  const int nf = static_cast<int>(std::lround(farther * kGap.width));
  s.disparity16(kGap).setTo(disparity16_at(17.0));
  s.disparity16(cv::Rect(kGap.x, kGap.y, nu, kGap.height)).setTo(-16);
  s.disparity16(cv::Rect(kGap.x + nu, kGap.y, nf, kGap.height)).setTo(disparity16_at(40.0));
  return s;
}

// A gap whose first `nearer` share of columns is a buoy at 9 m in front, the rest matched on the boat.
Scene occluded_hull(double nearer) {
  Scene s = split_hull(0.0, 0.0);
  const int nn = static_cast<int>(std::lround(nearer * kGap.width));
  s.disparity16(cv::Rect(kGap.x, kGap.y, nn, kGap.height)).setTo(disparity16_at(9.0));
  return s;
}

}  // namespace

TEST(BoxBridge, WaterSeenBetweenThemKeepsTwoBoxes) {
  // 60 % of the gap in front, 30 % on the far water: seen through, two obstacles.
  Scene s = occluded_hull(0.6);
  s.disparity16(cv::Rect(kGap.x + 50, kGap.y, 21, kGap.height)).setTo(disparity16_at(40.0));
  Case c = body_and_sliver(kBody, kSliver);
  EXPECT_EQ(run(c, s).joined, 0);
  EXPECT_TRUE(c.boxes.kept[1]);
  // The same share of water is bridged when more of it is allowed.
  ts::BridgeOptions loose;
  loose.max_farther_share = 0.35;
  Case d = body_and_sliver(kBody, kSliver);
  EXPECT_EQ(run(d, s, loose).joined, 1);
}

TEST(BoxBridge, NeedsOneDepthSharedRowsAndANarrowGapRightOfTheBlindBand) {
  const Scene s = occluded_hull(0.8);
  {
    Case c = body_and_sliver(kBody, kSliver);
    c.obstacles[1] = obstacle(12.0, 13.0, 130);  // 3.4 m in front of the body's near side
    EXPECT_EQ(run(c, s).joined, 0);
  }
  {
    Case c = body_and_sliver(kBody, cv::Rect(270, 395, 14, 44));  // below the body's box: no shared rows
    EXPECT_EQ(run(c, s).joined, 0);
  }
  {
    ts::BridgeOptions narrow;
    narrow.max_gap_m = 1.0;  // 71 px at 16.4 m is 1.25 m
    Case c = body_and_sliver(kBody, kSliver);
    EXPECT_EQ(run(c, s, narrow).joined, 0);
    narrow.max_gap_m = 1.3;
    Case d = body_and_sliver(kBody, kSliver);
    EXPECT_EQ(run(d, s, narrow).joined, 1);
  }
  {
    // The same pair further left, the gap in the columns the matcher never matches.
    Scene t;
    const cv::Rect body(200, 300, 150, 95), sliver(100, 350, 14, 44);
    t.disparity16(body).setTo(disparity16_at(17.0));
    t.disparity16(sliver).setTo(disparity16_at(18.0));
    t.disparity16(cv::Rect(114, 350, 86, 44)).setTo(disparity16_at(9.0));
    Case c = body_and_sliver(body, sliver);
    EXPECT_EQ(run(c, t).joined, 0);
  }
  {
    Case c = body_and_sliver(kBody, kSliver);
    c.obstacles[0].point_count = 100;  // the body with fewer points than the sliver takes nothing ...
    const auto r = run(c, s);
    EXPECT_EQ(r.joined, 1);  // ... the sliver takes the body's box instead
    EXPECT_EQ(r.joined_into[0], 1);
  }
}

TEST(BoxBridge, OverlappingOrDroppedBoxesAreLeftAlone) {
  const Scene s = occluded_hull(0.8);
  {
    Case c = body_and_sliver(kBody, cv::Rect(350, 350, 14, 44));  // overlapping the body: no gap
    EXPECT_EQ(run(c, s).joined, 0);
  }
  {
    Case c = body_and_sliver(kBody, kSliver);
    c.boxes.kept[1] = false;
    EXPECT_EQ(run(c, s).joined, 0);
    EXPECT_DOUBLE_EQ(c.boxes.boxes[0].x, 355.0);
  }
}

TEST(BoxBridge, GapHiddenByANearerObstacleIsJoinedByDefault) {
  const ts::BridgeOptions defaults;
  ASSERT_TRUE(defaults.occluded_gaps);
  const Scene s = occluded_hull(0.8);
  Case c = body_and_sliver(kBody, kSliver);
  const auto r = run(c, s, defaults);
  EXPECT_EQ(r.joined, 1);
  EXPECT_EQ(r.joined_into[1], 0);
  EXPECT_FALSE(c.boxes.kept[1]);
  EXPECT_DOUBLE_EQ(c.boxes.boxes[0].x, 270.0);
  EXPECT_NEAR(r.gap_nearer[1], 57.0 / 71.0, 1e-9);  // lround(0.8 x 71) = 57 columns
  EXPECT_DOUBLE_EQ(r.gap_farther[1], 0.0);
  // Off: two boxes.
  ts::BridgeOptions off = defaults;
  off.occluded_gaps = false;
  Case d = body_and_sliver(kBody, kSliver);
  EXPECT_EQ(run(d, s, off).joined, 0);
  EXPECT_TRUE(d.boxes.kept[1]);
}

TEST(BoxBridge, GapPartlyInFrontOrSeenThroughKeepsTwoBoxes) {
  const ts::BridgeOptions defaults;
  // 40 % in front, the rest matched on the boat: under min_occluded_share.
  Case c = body_and_sliver(kBody, kSliver);
  EXPECT_EQ(run(c, occluded_hull(0.4), defaults).joined, 0);
  ts::BridgeOptions loose = defaults;
  loose.min_occluded_share = 0.35;
  Case d = body_and_sliver(kBody, kSliver);
  EXPECT_EQ(run(d, occluded_hull(0.4), loose).joined, 1);
  // 60 % in front but the rest the water behind (40 %, over max_farther_share): seen through.
  Scene s = occluded_hull(0.6);
  s.disparity16(cv::Rect(kGap.x + 43, kGap.y, kGap.width - 43, kGap.height)).setTo(disparity16_at(40.0));
  Case e = body_and_sliver(kBody, kSliver);
  EXPECT_EQ(run(e, s, defaults).joined, 0);
  // Something in front at the boat's own depth is not nearer (within the margin): not joined.
  Scene t = split_hull(0.0, 0.0);
  t.disparity16(kGap).setTo(disparity16_at(16.3));
  Case f = body_and_sliver(kBody, kSliver);
  EXPECT_EQ(run(f, t, defaults).joined, 0);
}

// Obstacle 2: a buoy at 9 m in front of the gap, box `buoy_box` (rows of the whole gap). The matcher
// left the gap unmatched where the buoy's plain body is (`unmatched` of its columns, from the left), the
// rest matched on the boat.
Case with_buoy(const cv::Rect& buoy_box) {
  Case c = body_and_sliver(kBody, kSliver);
  c.obstacles.push_back(obstacle(9.0, 9.4, 2000));
  c.boxes.boxes.push_back(box_of(buoy_box));
  c.boxes.kept.push_back(true);
  return c;
}

TEST(BoxBridge, AnUnmatchedGapInsideANearerObstaclesBoxIsHidden) {
  const ts::BridgeOptions defaults;
  ASSERT_TRUE(defaults.occluder_boxes);
  // The whole gap unmatched: no pixel is matched nearer, but all lie in the buoy's box.
  const Scene s = split_hull(1.0, 0.0);
  const cv::Rect buoy(kGap.x - 5, kGap.y - 60, kGap.width + 10, kGap.height + 80);
  Case c = with_buoy(buoy);
  const auto r = run(c, s, defaults);
  EXPECT_EQ(r.joined, 1);
  EXPECT_EQ(r.joined_into[1], 0);
  EXPECT_NEAR(r.gap_nearer[1], 1.0, 1e-9);
  EXPECT_TRUE(c.boxes.kept[2]);  // the buoy keeps its own box
  // Without the rule, or with the buoy dropped (not kept), or farther than both: two boxes.
  ts::BridgeOptions off = defaults;
  off.occluder_boxes = false;
  Case d = with_buoy(buoy);
  EXPECT_EQ(run(d, s, off).joined, 0);
  Case e = with_buoy(buoy);
  e.boxes.kept[2] = false;
  EXPECT_EQ(run(e, s, defaults).joined, 0);
  Case f = with_buoy(buoy);
  f.obstacles[2] = obstacle(25.0, 25.5, 2000);
  EXPECT_EQ(run(f, s, defaults).joined, 0);
}

TEST(BoxBridge, AnOccluderCoveringHalfTheGapDoesNotHideIt) {
  // The buoy's box covers the gap's first 36 of 71 columns (half); the rest of the gap is unmatched
  // too, and not inside any box: under min_occluder_cover (0.8), nothing is counted as hidden.
  const Scene s = split_hull(1.0, 0.0);
  const cv::Rect half(kGap.x, kGap.y - 60, 36, kGap.height + 80);
  Case c = with_buoy(half);
  const auto r = run(c, s, ts::BridgeOptions{});
  EXPECT_EQ(r.joined, 0);
  ts::BridgeOptions loose;
  loose.min_occluder_cover = 0.5;
  Case d = with_buoy(half);
  EXPECT_EQ(run(d, s, loose).joined, 1);  // 36 / 71 hidden: at least min_occluded_share
}

TEST(BoxBridge, AnOccluderBoxedBeyondTheTwoIsNotBetweenThem) {
  // A nearer obstacle boxed across the image (a pier's near end) covers the gap but reaches beyond the
  // columns the two boxes span (270-505): not counted as standing between them.
  const Scene s = split_hull(1.0, 0.0);
  Case c = with_buoy(cv::Rect(200, kGap.y - 60, 400, kGap.height + 80));
  EXPECT_EQ(run(c, s, ts::BridgeOptions{}).joined, 0);
  // Within the span: counted.
  Case d = with_buoy(cv::Rect(kSliver.x, kGap.y - 60, kBody.x + kBody.width - kSliver.x, kGap.height + 80));
  EXPECT_EQ(run(d, s, ts::BridgeOptions{}).joined, 1);
}

TEST(BoxBridge, BadOptionsAndSizesAreErrors) {
  using tidewatch::testing::expect_error_naming;
  ts::BridgeOptions o;
  o.max_gap_m = 0.0;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "bridge.max_gap_m");
  o = {};
  o.min_occluder_cover = 0.0;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "bridge.min_occluder_cover");
  o = {};
  o.max_farther_share = 1.0;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "bridge.max_farther_share");
  o = {};
  o.min_occluded_share = 0.0;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "bridge.min_occluded_share");
  o = {};
  o.min_row_overlap = 0.0;
  expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, "bridge.min_row_overlap");
  ts::SurfaceConfig config;
  config.bridge.forward_margin_m = -1.0;
  expect_error_naming<tidewatch::ConfigError>([&] { config.validate(); }, "bridge.forward_margin_m");
  const Scene s = occluded_hull(0.8);
  Case c = body_and_sliver(kBody, kSliver);
  c.boxes.boxes.pop_back();
  expect_error_naming<std::invalid_argument>([&] { run(c, s); }, "one box per obstacle");
}
