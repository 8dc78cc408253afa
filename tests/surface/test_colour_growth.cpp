// Colour growth against scenes painted by hand: the edges it must reach are known by construction.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

#include "support/expect_error.hpp"
#include "tidewatch/surface/colour_growth.hpp"

namespace ts = tidewatch::surface;

namespace {

constexpr double kF = 500.0, kCx = 320.0, kCy = 240.0, kZ = 5.0;
const cv::Size kSize(640, 480);
const cv::Scalar kWater(160, 110, 60), kRed(30, 30, 150);  // BGR 0-255

// A red obstacle over columns [110, 200), rows [100, 160) on blue water (+-3 grey levels of noise). The
// matcher found its right edge, columns [170, 200) (the kept box, with the obstacle's members), and the
// water except `unmatched_water` (a band of columns left unmatched, water-coloured); its body [110, 170)
// is unmatched.
struct Scene {
  cv::Mat image;
  ts::MatchedMask mask;
  std::vector<ts::Obstacle> obstacles;
  ts::BoxResult boxes;
};

Scene scene(const cv::Range& unmatched_water = cv::Range(60, 110), const cv::Scalar& object = kRed) {
  Scene s;
  s.image = cv::Mat(kSize, CV_8UC3, kWater);
  s.image(cv::Rect(110, 100, 90, 60)).setTo(object);
  cv::Mat noise(kSize, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(7));
  s.image += noise;
  s.image -= cv::Scalar::all(3);
  s.mask.matched = cv::Mat(kSize, CV_8U, cv::Scalar(255));
  s.mask.matched(cv::Rect(110, 100, 60, 60)).setTo(0);
  s.mask.matched(cv::Rect(unmatched_water.start, 100, unmatched_water.size(), 60)).setTo(0);
  s.mask.p1 << kF, 0, kCx, 0, 0, kF, kCy, 0, 0, 0, 1, 0;
  ts::Obstacle o;
  for (int v = 100; v < 160; v += 2) {
    for (int u = 170; u < 200; u += 2) {
      o.member_points.emplace_back(static_cast<float>((u - kCx) * kZ / kF), static_cast<float>((v - kCy) * kZ / kF),
                                   static_cast<float>(kZ));
    }
  }
  o.point_count = static_cast<int>(o.member_points.size());
  s.obstacles.push_back(o);
  s.boxes.boxes = {ts::ImageBox{170, 100, 30, 60}};
  s.boxes.kept = {true};
  return s;
}

ts::ColourGrowthResult grow(Scene& s, const ts::ColourGrowthOptions& options = {}) {
  ts::LeftImage left;
  left.image = s.image;
  return ts::grow_boxes_by_colour(s.obstacles, s.mask, left, options, s.boxes);
}

}  // namespace

TEST(ColourGrowth, WidensABoxOverItsObstaclesUnmatchedBody) {
  Scene s = scene();
  ts::ColourGrowthOptions far_reach;
  far_reach.max_growth_widths = 3.0;  // 90 px: the colour, not the reach, ends the walk
  const auto r = grow(s, far_reach);
  EXPECT_EQ(r.grown, 1);
  EXPECT_EQ(r.left_px[0], 60);  // to the body's left edge, not into the unmatched water beyond it
  EXPECT_EQ(r.right_px[0], 0);  // matched water on the right
  EXPECT_DOUBLE_EQ(s.boxes.boxes[0].x, 110.0);
  EXPECT_DOUBLE_EQ(s.boxes.boxes[0].x + s.boxes.boxes[0].width, 200.0);
  EXPECT_DOUBLE_EQ(s.boxes.boxes[0].y, 100.0);
  EXPECT_DOUBLE_EQ(s.boxes.boxes[0].height, 60.0);
}

TEST(ColourGrowth, StopsAtItsReachAndAtAnotherKeptBox) {
  {
    Scene s = scene();
    ts::ColourGrowthOptions one_width;
    one_width.max_growth_widths = 1.0;
    EXPECT_EQ(grow(s, one_width).left_px[0], 30);
    EXPECT_DOUBLE_EQ(s.boxes.boxes[0].x, 140.0);
  }
  {
    // A kept box over columns [120, 130) of the body (another obstacle in front of it): the walk stops
    // at its right side. Not kept, it is no obstacle.
    Scene s = scene();
    s.obstacles.push_back(ts::Obstacle{});
    s.boxes.boxes.push_back(ts::ImageBox{120, 90, 10, 80});
    s.boxes.kept.push_back(true);
    const auto r = grow(s);
    EXPECT_EQ(r.left_px[0], 40);
    EXPECT_EQ(r.left_px[1], 0);  // no members: no colour, not grown
    EXPECT_DOUBLE_EQ(s.boxes.boxes[0].x, 130.0);
    Scene t = scene();
    t.obstacles.push_back(ts::Obstacle{});
    t.boxes.boxes.push_back(ts::ImageBox{120, 90, 10, 80});
    t.boxes.kept.push_back(false);
    EXPECT_EQ(grow(t).left_px[0], 60);  // the whole body (the reach, 2 widths, is 60 px too)
  }
}

TEST(ColourGrowth, LeavesBoxesWithoutColourEvidenceAlone) {
  // The obstacle in the water's colour: no contrast, nothing grows.
  Scene grey = scene(cv::Range(60, 110), kWater);
  EXPECT_EQ(grow(grey).grown, 0);
  EXPECT_DOUBLE_EQ(grey.boxes.boxes[0].x, 170.0);
  // The body matched (nothing unmatched beside the box): nothing grows.
  Scene matched = scene(cv::Range(0, 0));
  matched.mask.matched.setTo(255);
  EXPECT_EQ(grow(matched).grown, 0);
  // Off, a grey image, a box not kept: untouched.
  Scene off = scene();
  ts::ColourGrowthOptions disabled;
  disabled.enabled = false;
  EXPECT_EQ(grow(off, disabled).grown, 0);
  Scene gray_image = scene();
  cv::cvtColor(gray_image.image, gray_image.image, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(grow(gray_image).grown, 0);
  Scene dropped = scene();
  dropped.boxes.kept[0] = false;
  EXPECT_EQ(grow(dropped).grown, 0);
  EXPECT_DOUBLE_EQ(dropped.boxes.boxes[0].x, 170.0);
}

TEST(ColourGrowth, RejectsBadOptionsAndMismatchedInputs) {
  const auto expect_throw = [](const ts::ColourGrowthOptions& o, const std::string& field) {
    tidewatch::testing::expect_error_naming<std::invalid_argument>([&] { ts::validate(o); }, field);
  };
  ts::ColourGrowthOptions o;
  o.max_growth_widths = 0.0;
  expect_throw(o, "max_growth_widths");
  o = {};
  o.min_column_share = 1.5;
  expect_throw(o, "min_column_share");
  o = {};
  o.colour_margin = 0.0;
  expect_throw(o, "colour_margin");
  o = {};
  o.min_contrast = -1.0;
  expect_throw(o, "min_contrast");
  Scene s = scene();
  s.boxes.boxes.push_back(ts::ImageBox{});
  s.boxes.kept.push_back(true);
  EXPECT_THROW(grow(s), std::invalid_argument);
}
