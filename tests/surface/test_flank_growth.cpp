// Widening obstacles over their flanks below the cut (surface/flank_growth.hpp), on disparity images
// drawn from a known scene: level water seen from 0.7 m and upright faces.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "../support/expect_error.hpp"
#include "surface/drawn_disparity.hpp"
#include "tidewatch/surface/flank_growth.hpp"

namespace ts = tidewatch::surface;

namespace {

using namespace tidewatch::surface::testing;  // the drawn scene: kWidth, kFocal, ..., Face, draw_disparity

Eigen::Matrix<double, 3, 4> projection() {
  Eigen::Matrix<double, 3, 4> p = Eigen::Matrix<double, 3, 4>::Zero();
  p << kFocal, 0, kCx, 0, 0, kFocal, kCy, 0, 0, 0, 1, 0;
  return p;
}

ts::PlaneFrame water_frame() {
  Eigen::Vector4d plane;
  plane << 0.0, -1.0, 0.0, kCameraHeight;
  return ts::make_plane_frame(plane);
}

// The drawn disparities and their matched mask.
ts::MatchedMask draw(const std::vector<Face>& faces) {
  const cv::Mat d = draw_disparity(faces);
  ts::MatchedMask m;
  m.disparity16 = d;
  m.matched = d > 0;
  m.p1 = projection();
  m.focal_baseline_px_m = kFocal * kBaseline;
  return m;
}

// The obstacle step 7 finds of a head-like face (6 m ahead, 0.3 m wide, 0.2 m tall): its top, above the
// cut at 0.12 m, and only the middle third of its width (a sphere's cap).
ts::Obstacle cap() {
  ts::Obstacle o;
  o.min_plane = {-0.05, 6.0, 0.12};
  o.max_plane = {0.05, 6.05, 0.2};
  o.min_view = o.min_plane;
  o.max_view = o.max_plane;
  o.range_m = 6.0;
  return o;
}

ts::FlankInput input_for(const ts::MatchedMask& mask, int fattening_px = 0) {
  ts::FlankInput in;
  in.mask = &mask;
  in.cut = ts::WaterLevelCut::of(ts::WaterLevelResult{}, 0.2, 0.12, 15.0);
  in.height_spread_per_m = kCameraHeight * 0.5 / (kFocal * kBaseline);  // h sigma_d / (f b), sigma_d 0.5 px
  in.depth_spread_per_m2 = 0.5 / (kFocal * kBaseline);
  in.fattening_px = fattening_px;
  return in;
}

// The lateral of column u at 6 m (the face's depth).
double lateral_of(double u) { return (u - kCx) * 6.0 / kFocal; }

}  // namespace

TEST(FlankGrowth, WidensACapToItsFaceBelowTheCut) {
  const ts::MatchedMask mask = draw({{6.0, -0.15, 0.15, 0.0, 0.2}});
  const ts::PlaneFrame frame = water_frame();
  const ts::BoxOptions boxes;
  std::vector<ts::Obstacle> obstacles{cap()};
  EXPECT_EQ(ts::grow_flanks(obstacles, frame, input_for(mask), ts::FlankOptions{}, boxes), 1);
  // The face's columns: lateral -0.15 .. 0.15 at 6 m, within a pixel (0.012 m).
  EXPECT_NEAR(obstacles[0].min_plane.x(), -0.15, 0.013);
  EXPECT_NEAR(obstacles[0].max_plane.x(), 0.15, 0.013);
  EXPECT_NEAR(obstacles[0].min_view.x(), obstacles[0].min_plane.x(), 1e-6);  // bearing 0: view = plane frame
  EXPECT_EQ(obstacles[0].min_plane.y(), 6.0);  // forward and heights untouched
  EXPECT_EQ(obstacles[0].max_plane.z(), 0.2);
  // Taken fattening_px inside the last flank column (the matcher's fattening): 3 columns = 0.036 m.
  obstacles = {cap()};
  ts::grow_flanks(obstacles, frame, input_for(mask, 3), ts::FlankOptions{}, boxes);
  EXPECT_NEAR(obstacles[0].min_plane.x(), -0.15 + 3 * 6.0 / kFocal, 0.013);
  EXPECT_NEAR(obstacles[0].max_plane.x(), 0.15 - 3 * 6.0 / kFocal, 0.013);
  // At most max_growth_m on each side.
  ts::FlankOptions short_walk;
  short_walk.max_growth_m = 0.05;
  obstacles = {cap()};
  ts::grow_flanks(obstacles, frame, input_for(mask), short_walk, boxes);
  EXPECT_GE(obstacles[0].min_plane.x(), -0.05 - 0.05 - 0.013);
  EXPECT_LE(obstacles[0].max_plane.x(), 0.05 + 0.05 + 0.013);
  EXPECT_LT(obstacles[0].max_plane.x(), 0.13);
  // Off or without a mask: nothing changes.
  ts::FlankOptions off;
  off.enabled = false;
  obstacles = {cap()};
  EXPECT_EQ(ts::grow_flanks(obstacles, frame, input_for(mask), off, boxes), 0);
  ts::FlankInput no_mask = input_for(mask);
  no_mask.mask = nullptr;
  EXPECT_EQ(ts::grow_flanks(obstacles, frame, no_mask, ts::FlankOptions{}, boxes), 0);
  EXPECT_EQ(obstacles[0].min_plane.x(), -0.05);
}

// What is not a flank: the water beside the cap, a face at another depth, and a patch at the cap's depth
// that stands only above the cut (from 0.13 m: a false match reconstructed high, with the water below).
TEST(FlankGrowth, OnlyTheObstaclesOwnFaceBelowTheCut) {
  const ts::PlaneFrame frame = water_frame();
  const ts::BoxOptions boxes;
  // The cap alone (its face only 0.1 m wide): no column beside it is a flank.
  {
    const ts::MatchedMask mask = draw({{6.0, -0.05, 0.05, 0.0, 0.2}});
    std::vector<ts::Obstacle> obstacles{cap()};
    EXPECT_EQ(ts::grow_flanks(obstacles, frame, input_for(mask), ts::FlankOptions{}, boxes), 0);
    EXPECT_EQ(obstacles[0].max_plane.x(), 0.05);
  }
  // Beside it, a low face 2 m farther and a floating patch at its depth from 0.13 m up (the cut: 0.12 m).
  {
    const ts::MatchedMask mask = draw({{6.0, -0.05, 0.05, 0.0, 0.2}, {8.0, 0.05, 0.6, 0.0, 0.15}, {6.0, -0.6, -0.05, 0.13, 0.6}});
    std::vector<ts::Obstacle> obstacles{cap()};
    EXPECT_EQ(ts::grow_flanks(obstacles, frame, input_for(mask), ts::FlankOptions{}, boxes), 0);
    EXPECT_EQ(obstacles[0].min_plane.x(), -0.05);
    EXPECT_EQ(obstacles[0].max_plane.x(), 0.05);
  }
}

// A nearer obstacle's image box stops the walk (what lies behind it is hidden).
TEST(FlankGrowth, StopsAtANearerObstaclesBox) {
  const ts::MatchedMask mask = draw({{6.0, -0.15, 0.15, 0.0, 0.2}});
  const ts::PlaneFrame frame = water_frame();
  const ts::BoxOptions boxes;
  ts::Obstacle nearer;
  nearer.min_plane = nearer.min_view = {-0.9, 4.0, 0.0};
  nearer.max_plane = nearer.max_view = {-0.06, 4.2, 0.5};  // its box ends just right of lateral -0.09 at 6 m
  nearer.range_m = 4.0;
  std::vector<ts::Obstacle> obstacles{nearer, cap()};
  ts::grow_flanks(obstacles, frame, input_for(mask), ts::FlankOptions{}, boxes);
  const ts::ImageBox nb = ts::obstacle_box(nearer, frame, mask.p1, kWidth, kHeight, boxes);
  EXPECT_GE(obstacles[1].min_plane.x(), lateral_of(nb.x + nb.width) - 0.013);
  EXPECT_NEAR(obstacles[1].max_plane.x(), 0.15, 0.013);  // the right side is free
}

TEST(FlankGrowth, OptionsAreChecked) {
  for (const auto& [field, set] : std::vector<std::pair<const char*, void (*)(ts::FlankOptions&)>>{
           {"flanks.min_height_m", [](ts::FlankOptions& o) { o.clearance.min_height_m = -0.1; }},
           {"flanks.height_noise_sigmas", [](ts::FlankOptions& o) { o.clearance.height_noise_sigmas = std::nan(""); }},
           {"flanks.min_column_share", [](ts::FlankOptions& o) { o.min_column_share = 0.0; }},
           {"flanks.max_gap_columns", [](ts::FlankOptions& o) { o.max_gap_columns = -1; }},
           {"flanks.max_growth_m", [](ts::FlankOptions& o) { o.max_growth_m = 1e6; }},
           {"flanks.fattening_blocks", [](ts::FlankOptions& o) { o.fattening_blocks = 0.6; }}}) {
    ts::FlankOptions o;
    set(o);
    tidewatch::testing::expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, field);
  }
}
