// The skirt test (skirt_test.hpp) on objects built point by point and images painted by hand: which
// members are a skirt is known by construction, and the mirror test's verdict by the painted colours.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "support/expect_error.hpp"
#include "tidewatch/surface/skirt_test.hpp"

namespace ts = tidewatch::surface;

namespace {

constexpr double kF = 500.0, kCx = 320.0, kCy = 240.0, kCameraHeight = 0.7;
const cv::Size kSize(640, 480);

Eigen::Matrix<double, 3, 4> p1() {
  Eigen::Matrix<double, 3, 4> p;
  p << kF, 0, kCx, 0, 0, kF, kCy, 0, 0, 0, 1, 0;
  return p;
}

/// A level sea 0.7 m below the camera: lateral = camera x, forward = camera z, height = 0.7 - camera y.
ts::PlaneFrame level_frame() { return ts::make_plane_frame(Eigen::Vector4d(0, -1, 0, kCameraHeight)); }

/// Camera-frame point at plane-frame (lateral, forward, height) of level_frame().
tidewatch::Point3f at(double lateral, double forward, double height) {
  return {static_cast<float>(lateral), static_cast<float>(kCameraHeight - height), static_cast<float>(forward)};
}

/// Points on a grid over a box in (lateral, forward, height), 2 cm apart laterally and in height.
void fill(std::vector<tidewatch::Point3f>& points, double x0, double x1, double f0, double f1, double h0, double h1) {
  for (double x = x0; x <= x1 + 1e-9; x += 0.02) {
    for (double h = h0; h <= h1 + 1e-9; h += 0.02) {
      for (double f = f0; f <= f1 + 1e-9; f += 0.05) points.push_back(at(x, f, h));
    }
  }
}

/// An object of `points` (members 0..n-1) summarised as extract_obstacles would.
ts::Obstacle object_of(const std::vector<tidewatch::Point3f>& points) {
  ts::Obstacle o;
  o.member_points = points;
  for (std::size_t i = 0; i < points.size(); ++i) o.members.push_back(static_cast<int>(i));
  ts::summarise_members(o, level_frame());
  return o;
}

// A spar buoy 4 m ahead (a core 0.4 m wide, 1.2 m tall) with low patches joined to its sides, at most
// 0.35 m above the water: on the left from 0.33 m off its centre outwards over left_width_m (0.42 m), on
// the right over 0.35 m. Between each patch and the core lies an empty gap of 0.13 m, more than a slice,
// so that no slice holds points of both.
struct Buoy {
  std::vector<tidewatch::Point3f> core, left, right;
  std::vector<tidewatch::Point3f> all() const {
    std::vector<tidewatch::Point3f> p = core;
    p.insert(p.end(), left.begin(), left.end());
    p.insert(p.end(), right.begin(), right.end());
    return p;
  }
};

Buoy spar_buoy(double left_width_m = 0.42) {
  Buoy b;
  fill(b.core, -0.2, 0.2, 3.95, 4.05, 0.0, 1.2);
  fill(b.left, -0.33 - left_width_m, -0.33, 4.1, 4.3, 0.05, 0.35);
  fill(b.right, 0.33, 0.68, 4.1, 4.3, 0.05, 0.35);
  return b;
}

/// The image rectangle of `points` (their projections, rounded outwards).
cv::Rect image_rect(const std::vector<tidewatch::Point3f>& points) {
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  for (const auto& p : points) {
    const double u = kCx + kF * p.x() / p.z(), v = kCy + kF * p.y() / p.z();
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }
  const int x0 = static_cast<int>(std::floor(u0)), y0 = static_cast<int>(std::floor(v0));
  return {x0, y0, static_cast<int>(std::ceil(u1)) - x0 + 1, static_cast<int>(std::ceil(v1)) - y0 + 1};
}

cv::Scalar bgr(const cv::Vec3d& c) { return {c[0] * 255, c[1] * 255, c[2] * 255}; }

const cv::Vec3d kWater(0.45, 0.35, 0.25), kWhite(0.9, 0.9, 0.9), kRed(0.12, 0.12, 0.78), kGreen(0.2, 0.7, 0.2);
cv::Vec3d blend(const cv::Vec3d& w, const cv::Vec3d& a, double t) { return w + t * (a - w); }

// The buoy beside a white boat 12 m ahead (2.8 m wide, 2.2 m tall, to its left in the image, clear of its
// core): the left patch lies under the boat's water line, in the mirror geometry of a reflection, under
// half the boat's height in the image (so the mirror test's stricter residual limit, max_colour_residual,
// holds). The left patch is painted in the boat's colour
// blended into the water's (a reflection), the right one in `right_colour`, the core red.
struct Scene {
  std::vector<ts::Obstacle> obstacles;  // [0] the buoy, [1] the boat (by range)
  Buoy buoy;
  cv::Mat image;
  ts::LeftImage left;
  ts::SkirtInput input;
};

Scene scene(const cv::Vec3d& left_colour, const cv::Vec3d& right_colour) {
  Scene s;
  s.buoy = spar_buoy();
  std::vector<tidewatch::Point3f> boat;
  fill(boat, -4.0, -1.2, 12.0, 12.0, 0.0, 2.2);
  s.obstacles = {object_of(s.buoy.all()), object_of(boat)};
  s.image = cv::Mat(kSize, CV_8UC3, bgr(kWater));
  s.image(image_rect(boat)).setTo(bgr(kWhite));
  s.image(image_rect(s.buoy.left)).setTo(bgr(left_colour));
  s.image(image_rect(s.buoy.right)).setTo(bgr(right_colour));
  s.image(image_rect(s.buoy.core)).setTo(bgr(kRed));
  cv::Mat noise(kSize, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(7));
  s.image += noise;
  s.image -= cv::Scalar::all(3);
  s.left.image = s.image;
  s.input.p1 = p1();
  s.input.image_width = kSize.width;
  s.input.image_height = kSize.height;
  s.input.camera_height_m = kCameraHeight;
  s.input.left = &s.left;
  return s;
}

/// min / max over `points` of their plane-frame coordinates (lateral, forward, height).
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_extents(const std::vector<tidewatch::Point3f>& points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  for (const auto& p : points) {
    const Eigen::Vector3d q(p.x(), p.z(), kCameraHeight - p.y());
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return {lo, hi};
}

std::vector<tidewatch::Point3f> points_of(const ts::Obstacle& o, const std::vector<int>& indices) {
  std::vector<tidewatch::Point3f> p;
  for (int i : indices) p.push_back(o.member_points[static_cast<std::size_t>(i)]);
  return p;
}

bool same_points(std::vector<tidewatch::Point3f> a, std::vector<tidewatch::Point3f> b) {
  const auto less = [](const tidewatch::Point3f& p, const tidewatch::Point3f& q) {
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
  };
  std::sort(a.begin(), a.end(), less);
  std::sort(b.begin(), b.end(), less);
  return a == b;
}

}  // namespace

TEST(SummariseMembers, MatchesMinimaMaximaAndMeansTakenByHand) {
  // A tilted sea (roll and pitch of a few degrees): the plane frame is not the camera frame.
  const Eigen::Vector3d up = Eigen::Vector3d(0.05, -1.0, 0.08).normalized();
  const ts::PlaneFrame frame = ts::make_plane_frame(Eigen::Vector4d(up.x(), up.y(), up.z(), 0.7));
  ts::Obstacle o;
  for (int i = 0; i < 50; ++i) {
    o.member_points.emplace_back(static_cast<float>(1.0 + 0.03 * (i % 7)), static_cast<float>(0.2 + 0.01 * (i % 11)),
                                 static_cast<float>(6.0 + 0.05 * (i % 5)));
    o.members.push_back(i);
  }
  ts::summarise_members(o, frame);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), lo_c = Eigen::Vector3d::Constant(1e9), hi_c = -lo_c;
  Eigen::Vector3d lo_p = lo_c, hi_p = hi_c;
  double nearest = 1e9;
  for (const auto& p : o.member_points) {
    const Eigen::Vector3d c = p.cast<double>();
    sum += c;
    lo_c = lo_c.cwiseMin(c);
    hi_c = hi_c.cwiseMax(c);
    const Eigen::Vector3d q = frame.rotation * (c - frame.origin);
    lo_p = lo_p.cwiseMin(q);
    hi_p = hi_p.cwiseMax(q);
    nearest = std::min(nearest, c.norm());
  }
  const Eigen::Vector3d centre = sum / 50.0;
  EXPECT_EQ(o.point_count, 50);
  EXPECT_LT((o.centre - centre).norm(), 1e-9);
  EXPECT_LT((o.min_camera - lo_c).norm(), 1e-6);
  EXPECT_LT((o.max_camera - hi_c).norm(), 1e-6);
  EXPECT_LT((o.min_plane - lo_p).norm(), 1e-6);
  EXPECT_LT((o.max_plane - hi_p).norm(), 1e-6);
  EXPECT_NEAR(o.range_m, nearest, 1e-6);
  EXPECT_NEAR(o.centre_range_m, centre.norm(), 1e-9);
  // The view frame: the plane frame turned about up to the centre's bearing.
  const Eigen::Vector3d c_plane = frame.rotation * (centre - frame.origin);
  const double b = std::atan2(c_plane.x(), c_plane.y());
  EXPECT_NEAR(o.view_bearing_rad, b, 1e-12);
  double vx_lo = 1e9, vx_hi = -1e9, vy_lo = 1e9, vy_hi = -1e9;
  for (const auto& p : o.member_points) {
    const Eigen::Vector3d q = frame.rotation * (p.cast<double>() - frame.origin);
    const double vx = std::cos(b) * q.x() - std::sin(b) * q.y(), vy = std::sin(b) * q.x() + std::cos(b) * q.y();
    vx_lo = std::min(vx_lo, vx);
    vx_hi = std::max(vx_hi, vx);
    vy_lo = std::min(vy_lo, vy);
    vy_hi = std::max(vy_hi, vy);
  }
  EXPECT_NEAR(o.min_view.x(), vx_lo, 1e-6);
  EXPECT_NEAR(o.max_view.x(), vx_hi, 1e-6);
  EXPECT_NEAR(o.min_view.y(), vy_lo, 1e-6);
  EXPECT_NEAR(o.max_view.y(), vy_hi, 1e-6);
  EXPECT_NEAR(o.min_view.z(), lo_p.z(), 1e-6);
  EXPECT_NEAR(o.max_view.z(), hi_p.z(), 1e-6);
}

TEST(FindSkirts, TheLowPatchesJoinedToATallCoreAreItsSkirts) {
  const Buoy buoy = spar_buoy();
  const ts::Obstacle o = object_of(buoy.all());
  const ts::SkirtMembers skirts = ts::find_skirts(o, level_frame(), nullptr, ts::SkirtOptions{});
  EXPECT_TRUE(same_points(points_of(o, skirts.side[0]), buoy.left));
  EXPECT_TRUE(same_points(points_of(o, skirts.side[1]), buoy.right));
}

TEST(FindSkirts, NoneOnALowObjectANarrowPatchOrABaseSetOnTheWater) {
  const ts::PlaneFrame frame = level_frame();
  // Low all across (a swimmer, a low hull): no core, no skirt.
  {
    std::vector<tidewatch::Point3f> low;
    fill(low, -0.8, 0.8, 4.0, 4.2, 0.05, 0.35);
    EXPECT_TRUE(ts::find_skirts(object_of(low), frame, nullptr, ts::SkirtOptions{}).side[0].empty());
  }
  // Tall enough only with a lower min_object_height_m: the core is 0.5 m tall.
  {
    std::vector<tidewatch::Point3f> p;
    fill(p, -0.2, 0.2, 3.95, 4.05, 0.05, 0.5);
    fill(p, -0.75, -0.33, 4.1, 4.3, 0.05, 0.15);
    const ts::Obstacle o = object_of(p);
    EXPECT_TRUE(ts::find_skirts(o, frame, nullptr, ts::SkirtOptions{}).side[0].empty());
    ts::SkirtOptions lower;
    lower.min_object_height_m = 0.45;
    EXPECT_FALSE(ts::find_skirts(o, frame, nullptr, lower).side[0].empty());
  }
  // A left patch 0.1 m wide: with the empty slices of the gap its low run is 0.2 m, under a
  // min_skirt_width_m of 0.3 m. Only the right skirt (0.35 m and the gap).
  {
    const Buoy narrow = spar_buoy(0.1);
    const ts::Obstacle o = object_of(narrow.all());
    ts::SkirtOptions wide;
    wide.min_skirt_width_m = 0.3;
    const ts::SkirtMembers s = ts::find_skirts(o, frame, nullptr, wide);
    EXPECT_TRUE(s.side[0].empty());
    EXPECT_TRUE(same_points(points_of(o, s.side[1]), narrow.right));
  }
  // An object whose base was set on the water keeps its extents as they are.
  {
    ts::Obstacle o = object_of(spar_buoy().all());
    o.base_hidden = true;
    EXPECT_TRUE(ts::find_skirts(o, frame, nullptr, ts::SkirtOptions{}).side[1].empty());
  }
}

TEST(CutReflectedSkirts, CutsTheReflectedPatchAndKeepsAPatchOfItsOwnColour) {
  Scene s = scene(blend(kWater, kWhite, 0.5), kGreen);
  const ts::PlaneFrame frame = level_frame();
  s.input.frame = &frame;
  const ts::SkirtResult r = ts::cut_reflected_skirts(s.obstacles, s.input, ts::SkirtOptions{});
  EXPECT_EQ(r.found, 2);
  EXPECT_EQ(r.dropped, 1);
  ASSERT_EQ(s.obstacles.size(), 2u);
  // The buoy is its core and its right patch now, summarised from those points alone.
  std::vector<tidewatch::Point3f> kept = s.buoy.core;
  kept.insert(kept.end(), s.buoy.right.begin(), s.buoy.right.end());
  const ts::Obstacle& buoy = s.obstacles[0];
  EXPECT_TRUE(same_points(buoy.member_points, kept));
  EXPECT_EQ(buoy.members.size(), kept.size());
  EXPECT_EQ(buoy.point_count, static_cast<int>(kept.size()));
  const auto [lo, hi] = plane_extents(kept);
  EXPECT_LT((buoy.min_plane - lo).norm(), 1e-5);
  EXPECT_LT((buoy.max_plane - hi).norm(), 1e-5);
  // The boat is untouched.
  EXPECT_EQ(s.obstacles[1].member_points.size(), scene(kWater, kWater).obstacles[1].member_points.size());
}

TEST(CutReflectedSkirts, KeepsBothPatchesWhenNeitherIsAReflection) {
  const ts::PlaneFrame frame = level_frame();
  Scene s = scene(kGreen, kGreen);
  s.input.frame = &frame;
  const std::size_t before = s.obstacles[0].member_points.size();
  const ts::SkirtResult r = ts::cut_reflected_skirts(s.obstacles, s.input, ts::SkirtOptions{});
  EXPECT_EQ(r.found, 2);
  EXPECT_EQ(r.dropped, 0);
  EXPECT_EQ(s.obstacles[0].member_points.size(), before);
}

TEST(CutReflectedSkirts, NeedsTheWaterOnTheOuterSide) {
  // The reflected patch's water is read beside it away from its own object. With the strips on both
  // sides, the one on the right falls wholly on the red core: half the samples are red, and their
  // per-channel median takes the red's in the channel where red lies above the water (R): not the
  // water's colour, and the mirror test does not find the reflection.
  const ts::PlaneFrame frame = level_frame();
  Scene s = scene(blend(kWater, kWhite, 0.5), kGreen);
  std::vector<ts::ImageBox> boxes;
  for (const auto& o : s.obstacles) boxes.push_back(ts::obstacle_box(o, frame, p1(), kSize.width, kSize.height, {}));
  const ts::Obstacle skirt = object_of(s.buoy.left);
  const ts::ImageBox box = ts::obstacle_box(skirt, frame, p1(), kSize.width, kSize.height, {});
  const std::vector<bool> kept = {false, true};
  const ts::ReflectionCheck outer = ts::check_reflection(skirt, box, s.obstacles, boxes, kept, 0, p1(), s.left, {},
                                                         ts::WaterSides::kLeft);
  const ts::ReflectionCheck both = ts::check_reflection(skirt, box, s.obstacles, boxes, kept, 0, p1(), s.left, {},
                                                        ts::WaterSides::kBoth);
  EXPECT_EQ(outer.object, 1);
  EXPECT_NEAR(outer.colour_share, 0.5, 0.05);
  EXPECT_LT(outer.colour_residual, 0.1);
  EXPECT_TRUE(outer.reflection);
  EXPECT_EQ(both.object, 1);
  EXPECT_GT(both.colour_residual, ts::ReflectionOptions{}.max_colour_residual);
  EXPECT_FALSE(both.reflection);
}

TEST(CutReflectedSkirts, DoesNothingWhenOffWithoutAFrameOrWithAGreyImage) {
  const ts::PlaneFrame frame = level_frame();
  const auto untouched = [](const Scene& s, const ts::SkirtResult& r) {
    EXPECT_EQ(r.found, 0);
    EXPECT_EQ(r.dropped, 0);
    EXPECT_EQ(s.obstacles[0].member_points.size(), s.buoy.all().size());
  };
  {
    Scene s = scene(blend(kWater, kWhite, 0.5), kGreen);
    s.input.frame = &frame;
    ts::SkirtOptions off;
    off.enabled = false;
    untouched(s, ts::cut_reflected_skirts(s.obstacles, s.input, off));
  }
  {
    Scene s = scene(blend(kWater, kWhite, 0.5), kGreen);
    s.input.frame = &frame;
    s.input.reflections.enabled = false;
    untouched(s, ts::cut_reflected_skirts(s.obstacles, s.input, ts::SkirtOptions{}));
  }
  {
    Scene s = scene(blend(kWater, kWhite, 0.5), kGreen);
    untouched(s, ts::cut_reflected_skirts(s.obstacles, s.input, ts::SkirtOptions{}));  // no frame
  }
  {
    Scene s = scene(blend(kWater, kWhite, 0.5), kGreen);
    s.input.frame = &frame;
    cv::Mat grey;
    cv::extractChannel(s.image, grey, 0);
    s.left.image = grey;
    untouched(s, ts::cut_reflected_skirts(s.obstacles, s.input, ts::SkirtOptions{}));
  }
}

TEST(CutReflectedSkirts, RejectsBadOptionsNamingTheField) {
  using tidewatch::testing::expect_error_naming;
  Scene s = scene(kGreen, kGreen);
  const ts::PlaneFrame frame = level_frame();
  s.input.frame = &frame;
  const auto run = [&](ts::SkirtOptions o) { ts::cut_reflected_skirts(s.obstacles, s.input, o); };
  ts::SkirtOptions o;
  o.slice_m = 0.0;
  expect_error_naming<std::invalid_argument>([&] { run(o); }, "slice_m");
  o = {};
  o.max_height_fraction = 1.5;
  expect_error_naming<std::invalid_argument>([&] { run(o); }, "max_height_fraction");
  o = {};
  o.min_skirt_points = 0;
  expect_error_naming<std::invalid_argument>([&] { run(o); }, "min_skirt_points");
  o = {};
  o.max_skirt_height_m = -1.0;
  expect_error_naming<std::invalid_argument>([&] { run(o); }, "max_skirt_height_m");
}
