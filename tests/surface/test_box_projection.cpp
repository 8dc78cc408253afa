// Cuboid projection and the section-4 box filter against an independent projection (cv::projectPoints).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "tidewatch/surface/box_projection.hpp"

namespace ts = tidewatch::surface;

TEST(ProjectCuboid, MatchesOpenCvProjection) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-4, 4), y(-1.5, 0.6), z(2, 18), s(0.1, 2.0);
  const double f = 640, cx = 639, cy = 479;
  Eigen::Matrix<double, 3, 4> p1;
  p1 << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0;
  const cv::Matx33d k(f, 0, cx, 0, f, cy, 0, 0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<Eigen::Vector3d, 8> corners;
    std::vector<cv::Point3d> cv_corners;
    const Eigen::Vector3d c(x(rng), y(rng), z(rng));
    const Eigen::Vector3d half(s(rng), s(rng), s(rng));
    for (int i = 0; i < 8; ++i) {
      corners[static_cast<std::size_t>(i)] =
          c + Eigen::Vector3d((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(), (i & 4) ? half.z() : -half.z());
      const auto& p = corners[static_cast<std::size_t>(i)];
      cv_corners.emplace_back(p.x(), p.y(), p.z());
    }
    std::vector<cv::Point2d> img;
    cv::projectPoints(cv_corners, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, cv::noArray(), img);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& q : img) {
      x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
    }
    x0 = std::clamp(x0, 0.0, 1278.0), x1 = std::clamp(x1, 0.0, 1278.0);
    y0 = std::clamp(y0, 0.0, 958.0), y1 = std::clamp(y1, 0.0, 958.0);
    const ts::ImageBox b = ts::project_cuboid(corners, p1, 1278, 958, 0.1);
    EXPECT_NEAR(b.x, x0, 1e-6);
    EXPECT_NEAR(b.y, y0, 1e-6);
    EXPECT_NEAR(b.width, x1 - x0, 1e-6);
    EXPECT_NEAR(b.height, y1 - y0, 1e-6);
  }
}

namespace {
ts::Obstacle make_obstacle(Eigen::Vector3d lo, Eigen::Vector3d hi, int points) {
  ts::Obstacle o;
  o.min_plane = o.min_view = lo;  // bearing 0: the view frame is the plane frame
  o.max_plane = o.max_view = hi;
  o.point_count = points;
  return o;
}
}  // namespace

TEST(ProjectObstacles, ExtendToWaterAndFilters) {
  Eigen::Vector4d plane(0, -1, 0, 0.7);
  const auto frame = ts::make_plane_frame(plane);
  Eigen::Matrix<double, 3, 4> p1;
  p1 << 500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0;
  std::vector<ts::Obstacle> obs;
  obs.push_back(make_obstacle({-0.5, 8, 0.2}, {0.5, 8.5, 1.2}, 500));     // 0: big
  obs.push_back(make_obstacle({-0.3, 8.2, 0.3}, {0.3, 8.4, 0.9}, 100));   // 1: inside 0 -> overlap
  obs.push_back(make_obstacle({3, 15, 0.2}, {3.05, 15.05, 0.25}, 50));    // 2: tiny -> small
  obs.push_back(make_obstacle({-4, 10, 0.2}, {-3, 10.5, 1.0}, 80));       // 3: separate, kept
  ts::BoxOptions o;
  o.min_area_px2 = 25;
  const auto r = ts::project_obstacles(obs, frame, p1, 640, 480, o);
  ASSERT_EQ(r.boxes.size(), 4u);
  EXPECT_TRUE(r.kept[0]);
  EXPECT_FALSE(r.kept[1]);
  EXPECT_FALSE(r.kept[2]);
  EXPECT_TRUE(r.kept[3]);
  EXPECT_EQ(r.dropped_overlap, 1);
  EXPECT_EQ(r.dropped_small, 1);
  // Level camera 0.7 m above the water: the bottom of obstacle 0 at the water line (height 0), nearest
  // face at forward 8 m, projects to row 240 + 500 * 0.7 / 8.
  EXPECT_NEAR(r.boxes[0].y + r.boxes[0].height, 240 + 500 * 0.7 / 8.0, 1e-9);
  // Its top (height 1.2) at 8 m: row 240 + 500 * (0.7 - 1.2) / 8.
  EXPECT_NEAR(r.boxes[0].y, 240 + 500 * (0.7 - 1.2) / 8.0, 1e-9);
  o.extend_to_water = false;
  const auto r2 = ts::project_obstacles(obs, frame, p1, 640, 480, o);
  EXPECT_NEAR(r2.boxes[0].y + r2.boxes[0].height, 240 + 500 * (0.7 - 0.2) / 8.0, 1e-9);
}

// The overlap filter drops duplicates, not obstacles in front of a larger one: a buoy 4 m before a wall
// whose box covers the buoy's in the image is kept unless the filter is image-only (negative margin).
TEST(ProjectObstacles, OverlapNeedsFootprintsToMeet) {
  Eigen::Vector4d plane(0, -1, 0, 0.7);
  const auto frame = ts::make_plane_frame(plane);
  Eigen::Matrix<double, 3, 4> p1;
  p1 << 500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0;
  std::vector<ts::Obstacle> obs;
  obs.push_back(make_obstacle({-6, 12, 0.2}, {6, 13, 3.0}, 5000));  // wall across the view
  obs.push_back(make_obstacle({-0.3, 8, 0.2}, {0.3, 8.4, 0.8}, 300));  // buoy in front
  ts::BoxOptions o;
  const auto r = ts::project_obstacles(obs, frame, p1, 640, 480, o);
  // The buoy's box lies inside the wall's in the image.
  const auto& w = r.boxes[0];
  const auto& b = r.boxes[1];
  ASSERT_GE(b.x, w.x);
  ASSERT_LE(b.x + b.width, w.x + w.width);
  EXPECT_TRUE(r.kept[0]);
  EXPECT_TRUE(r.kept[1]);
  o.overlap_3d_margin_m = 5.0;  // footprints grown until they meet: a duplicate
  EXPECT_FALSE(ts::project_obstacles(obs, frame, p1, 640, 480, o).kept[1]);
  o.overlap_3d_margin_m = -1.0;  // image-only (the filter as section 4 describes it)
  EXPECT_FALSE(ts::project_obstacles(obs, frame, p1, 640, 480, o).kept[1]);
}

// obstacle_footprint against a direct computation: sort every sampled member's lateral and forward and
// take the ranks; min/max extents for percentile 0 or no members.
TEST(ObstacleFootprint, MatchesSortedPercentilesOfTheSampledMembers) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.02, -0.999, 0.03).normalized();  // a tilted camera
  const auto frame = ts::make_plane_frame(Eigen::Vector4d(up.x(), up.y(), up.z(), 0.7));
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (const int n : {1, 7, 512, 513, 3000}) {
    ts::Obstacle o;
    o.min_plane = Eigen::Vector3d(-9, -9, 0);
    o.max_plane = Eigen::Vector3d(9, 9, 1);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d q(0.5 * noise(rng), 12.0 + 0.8 * noise(rng), 0.4);
      o.member_points.push_back(frame.to_camera(q).cast<float>());
    }
    for (const double p : {1.0, 2.0, 10.0, 49.0}) {
      // Reference: the members the rule samples, every ceil(n / 512)-th from the first.
      const std::size_t step = (static_cast<std::size_t>(n) + 511) / 512;
      std::vector<double> xs, ys;
      for (std::size_t i = 0; i < o.member_points.size(); i += step) {
        const Eigen::Vector3d q = frame.to_plane(o.member_points[i].cast<double>());
        xs.push_back(q.x());
        ys.push_back(q.y());
      }
      std::sort(xs.begin(), xs.end());
      std::sort(ys.begin(), ys.end());
      const std::size_t m = xs.size(), lo = static_cast<std::size_t>(p / 100.0 * static_cast<double>(m - 1));
      const ts::Footprint f = ts::obstacle_footprint(o, frame, p);
      EXPECT_DOUBLE_EQ(f.lo.x(), xs[lo]) << n << " " << p;
      EXPECT_DOUBLE_EQ(f.hi.x(), xs[m - 1 - lo]) << n << " " << p;
      EXPECT_DOUBLE_EQ(f.lo.y(), ys[lo]) << n << " " << p;
      EXPECT_DOUBLE_EQ(f.hi.y(), ys[m - 1 - lo]) << n << " " << p;
    }
    const ts::Footprint whole = ts::obstacle_footprint(o, frame, 0.0);
    EXPECT_EQ(whole.lo, Eigen::Vector2d(-9, -9));
    EXPECT_EQ(whole.hi, Eigen::Vector2d(9, 9));
  }
  EXPECT_EQ(ts::obstacle_footprint(ts::Obstacle{}, frame, 2.0).hi, Eigen::Vector2d::Zero());
}

// A far boat whose members have a tail stretched 2 m towards the camera (stereo depth noise) and a buoy
// in front of it, inside its image box: min/max footprints meet (the buoy is dropped as a duplicate),
// the 2nd-98th percentile footprints do not.
TEST(ProjectObstacles, RobustFootprintKeepsAnObstacleInFrontOfANoisyFarOne) {
  const auto frame = ts::make_plane_frame(Eigen::Vector4d(0, -1, 0, 0.7));
  Eigen::Matrix<double, 3, 4> p1;
  p1 << 500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0;
  std::vector<ts::Obstacle> obs;
  ts::Obstacle boat = make_obstacle({-2, 13.0, 0.2}, {2, 16, 2.5}, 3000);
  for (int i = 0; i < 3000; ++i) {
    // 1 % of the members on the tail (forward 11-13 m), the rest on the hull (15-16 m).
    const double forward = (i % 100 == 0) ? 11.0 + 2.0 * (i / 3000.0) : 15.0 + (i % 7) / 7.0;
    boat.member_points.push_back(frame.to_camera(Eigen::Vector3d(-2.0 + 4.0 * (i % 13) / 13.0, forward, 1.0)).cast<float>());
  }
  boat.min_plane.y() = boat.min_view.y() = 11.0;
  obs.push_back(boat);
  obs.push_back(make_obstacle({-0.3, 9.8, 0.2}, {0.3, 10.2, 0.9}, 300));  // the buoy, 10 m
  ts::BoxOptions o;
  const auto& b = ts::project_obstacles(obs, frame, p1, 640, 480, o).boxes;
  ASSERT_GE(b[1].x, b[0].x);  // the buoy's box lies within the boat's columns
  ASSERT_LE(b[1].x + b[1].width, b[0].x + b[0].width);
  EXPECT_TRUE(ts::project_obstacles(obs, frame, p1, 640, 480, o).kept[1]);
  o.footprint_percentile = 0.0;
  EXPECT_FALSE(ts::project_obstacles(obs, frame, p1, 640, 480, o).kept[1]);
  o.footprint_percentile = 50.0;
  EXPECT_THROW(ts::project_obstacles(obs, frame, p1, 640, 480, o), std::invalid_argument);
}

TEST(BoxResult, KeptRectsAreTheKeptBoxesInOrder) {
  ts::BoxResult r;
  r.boxes = {{1, 2, 3, 4}, {5, 6, 7, 8}, {9, 10, 11, 12}};
  r.kept = {true, false, true};
  const auto rects = r.kept_rects();
  ASSERT_EQ(rects.size(), 2u);
  EXPECT_EQ(rects[0], cv::Rect2d(1, 2, 3, 4));
  EXPECT_EQ(rects[1], cv::Rect2d(9, 10, 11, 12));
  EXPECT_TRUE(ts::BoxResult{}.kept_rects().empty());
}

// boxes.top_from_members: a hull seen obliquely, turned 40 degrees, with its cabin (the highest part)
// on its far half. The cuboid's top is its near top corner, higher in the image than any point of the
// hull; with the option the top edge is the highest member's row, computed here by hand, and the other
// edges stay.
TEST(ObstacleBox, TopFromMembersIsTheHighestMemberRow) {
  const Eigen::Vector4d plane(0, -1, 0, 0.7);
  const auto frame = ts::make_plane_frame(plane);
  Eigen::Matrix<double, 3, 4> p1;
  p1 << 500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0;
  ts::Obstacle o;
  const double turn = 40.0 * 3.14159265358979 / 180.0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  double top_reference = 1e9;
  for (double along = -2.0; along <= 2.0; along += 0.05) {      // 4 m long
    for (double across = -0.8; across <= 0.8 + 1e-9; across += 0.1) {  // 1.6 m wide
      // Deck 0.5 m up; a cabin 1.3 m up over the far half (along > 0).
      for (double h = 0.25; h <= (along > 0.0 ? 1.3 : 0.5) + 1e-9; h += 0.05) {
        const Eigen::Vector3d q(std::cos(turn) * across + std::sin(turn) * along,
                                6.0 - std::sin(turn) * across + std::cos(turn) * along, h);  // lateral, forward, height
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
        const Eigen::Vector3d c = frame.to_camera(q);
        o.member_points.push_back(c.cast<float>());
        top_reference = std::min(top_reference, 240.0 + 500.0 * c.y() / c.z());
      }
    }
  }
  o.min_plane = o.min_view = lo;  // bearing 0: the view frame is the plane frame
  o.max_plane = o.max_view = hi;
  o.point_count = static_cast<int>(o.member_points.size());
  ts::BoxOptions options;
  EXPECT_TRUE(options.top_from_members) << "on by default";
  options.top_from_members = false;
  const ts::ImageBox cuboid = ts::obstacle_box(o, frame, p1, 640, 480, options);
  options.top_from_members = true;
  const ts::ImageBox tight = ts::obstacle_box(o, frame, p1, 640, 480, options);
  EXPECT_NEAR(ts::highest_member_row(o, p1), top_reference, 1e-3);
  EXPECT_GT(top_reference, cuboid.y + 20.0) << "the cuboid's near top corner stands well above the hull";
  EXPECT_NEAR(tight.y, top_reference, 1e-3);
  EXPECT_NEAR(tight.y + tight.height, cuboid.y + cuboid.height, 1e-9);
  EXPECT_EQ(tight.x, cuboid.x);
  EXPECT_EQ(tight.width, cuboid.width);
  // Members above the cuboid's top (not possible for its own members) or none: the cuboid's top stays.
  ts::Obstacle empty = o;
  empty.member_points.clear();
  EXPECT_EQ(ts::obstacle_box(empty, frame, p1, 640, 480, options).y, cuboid.y);
  EXPECT_TRUE(std::isinf(ts::highest_member_row(empty, p1)));
}

// boxes.bottom_at_water_level: the bottom edge is the row of the near face at the measured local water
// level (0.1 m above the plane here), by hand: 240 + 500 (0.7 - 0.1) / 8 px; without a level, or with
// the option off, at the plane (240 + 500 x 0.7 / 8). A lowest member below the level stays the bottom.
TEST(ObstacleBox, BottomAtTheLocalWaterLevel) {
  const auto frame = ts::make_plane_frame(Eigen::Vector4d(0, -1, 0, 0.7));
  Eigen::Matrix<double, 3, 4> p1;
  p1 << 500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0;
  const ts::Obstacle o = make_obstacle({-0.3, 8.0, 0.3}, {0.3, 8.5, 0.6}, 100);
  ts::WaterLevelResult level;
  level.applied = true;
  level.c0 = 0.1;
  level.forward_hi = 20.0;
  level.max_level_m = 0.25;
  ts::BoxOptions options;
  EXPECT_TRUE(options.bottom_at_water_level) << "on by default";
  const auto bottom = [&](const ts::Obstacle& ob, const ts::WaterLevelResult* l) {
    const ts::ImageBox b = ts::obstacle_box(ob, frame, p1, 640, 480, options, l);
    return b.y + b.height;
  };
  EXPECT_NEAR(bottom(o, &level), 240.0 + 500.0 * 0.6 / 8.0, 1e-9);
  EXPECT_NEAR(bottom(o, nullptr), 240.0 + 500.0 * 0.7 / 8.0, 1e-9);
  // An object kept over a hidden base (its base set on the water, 0): at the level too.
  ts::Obstacle hidden = o;
  hidden.min_plane.z() = hidden.min_view.z() = 0.0;
  hidden.base_hidden = true;
  EXPECT_NEAR(bottom(hidden, &level), 240.0 + 500.0 * 0.6 / 8.0, 1e-9);
  ts::Obstacle low = o;
  low.min_plane.z() = low.min_view.z() = 0.05;
  EXPECT_NEAR(bottom(low, &level), 240.0 + 500.0 * 0.65 / 8.0, 1e-9);
  options.bottom_at_water_level = false;
  EXPECT_NEAR(bottom(o, &level), 240.0 + 500.0 * 0.7 / 8.0, 1e-9);
  options.bottom_at_water_level = true;
  options.extend_to_water = false;
  EXPECT_NEAR(bottom(o, &level), 240.0 + 500.0 * 0.4 / 8.0, 1e-9) << "the lowest member (0.3 m up)";
}

// Wave crests: a kept box is dropped when its obstacle's top is under epsilon (0.2 m) and the box is more
// than crest_min_aspect (3) times wider than tall; by hand for each case below.
TEST(DropWaveCrests, DropsLowWideBoxesOnly) {
  struct Case {
    double top_m, width_px, height_px;
    bool kept_before, dropped;
  };
  const std::vector<Case> cases = {
      {0.15, 100, 20, true, true},    // a crest: low and 5 times wider than tall
      {0.15, 61, 20, true, true},     // just over 3
      {0.15, 60, 20, true, false},    // exactly 3: kept
      {0.15, 30, 22, true, false},    // a swimmer's head: low but compact
      {0.25, 100, 20, true, false},   // as wide, but standing above epsilon
      {0.199, 200, 20, false, false}, // already dropped: untouched, not counted
  };
  std::vector<ts::Obstacle> obstacles;
  ts::BoxResult boxes;
  for (const Case& c : cases) {
    obstacles.push_back(make_obstacle({-0.5, 9.0, 0.05}, {0.5, 9.3, c.top_m}, 50));
    ts::ImageBox b;
    b.x = 100;
    b.y = 300;
    b.width = c.width_px;
    b.height = c.height_px;
    boxes.boxes.push_back(b);
    boxes.kept.push_back(c.kept_before);
  }
  ts::BoxOptions options;
  EXPECT_EQ(options.crest_min_aspect, 3.0) << "the default";
  ts::BoxResult off = boxes;
  ts::BoxOptions no_crests;
  no_crests.crest_min_aspect = 0.0;
  EXPECT_EQ(ts::drop_wave_crests(obstacles, 0.2, no_crests, off), 0);
  EXPECT_EQ(off.kept, boxes.kept);
  EXPECT_EQ(ts::drop_wave_crests(obstacles, 0.2, options, boxes), 2);
  EXPECT_EQ(boxes.dropped_crest, 2);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(boxes.kept[i], cases[i].kept_before && !cases[i].dropped) << "case " << i;
  }
  // The height test is against the epsilon given: with 0.3 m the fifth box is low too.
  ts::BoxResult again = off;
  EXPECT_EQ(ts::drop_wave_crests(obstacles, 0.3, options, again), 3);
  EXPECT_FALSE(again.kept[4]);
  // Bad input.
  ts::BoxOptions bad;
  bad.crest_min_aspect = -1.0;
  EXPECT_THROW(ts::drop_wave_crests(obstacles, 0.2, bad, off), std::invalid_argument);
  ts::BoxResult short_boxes = off;
  short_boxes.boxes.pop_back();
  EXPECT_THROW(ts::drop_wave_crests(obstacles, 0.2, options, short_boxes), std::invalid_argument);
}
