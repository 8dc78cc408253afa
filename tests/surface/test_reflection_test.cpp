// The mirror test (reflection_test.hpp) on painted images: a candidate under a farther obstacle's water
// line is dropped when its colour lies on the line from the water's to the obstacle's, and kept when it
// has a colour of its own, is not under the water line, or the test cannot tell.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "support/expect_error.hpp"
#include "tidewatch/surface/reflection_test.hpp"

namespace ts = tidewatch::surface;

namespace {

constexpr double kF = 500.0, kCx = 320.0, kCy = 240.0;
const cv::Size kSize(640, 480);

Eigen::Matrix<double, 3, 4> p1() {
  Eigen::Matrix<double, 3, 4> p;
  p << kF, 0, kCx, 0, 0, kF, kCy, 0, 0, 0, 1, 0;
  return p;
}

/// An obstacle whose members are the pixels of `box` (every 2nd) back-projected to depth z_m, with the
/// box as its image box; range and height as given.
ts::Obstacle obstacle_over(const cv::Rect& box, double z_m, double top_height_m) {
  ts::Obstacle o;
  for (int v = box.y; v < box.y + box.height; v += 2) {
    for (int u = box.x; u < box.x + box.width; u += 2) {
      o.member_points.emplace_back(static_cast<float>((u - kCx) * z_m / kF), static_cast<float>((v - kCy) * z_m / kF),
                                   static_cast<float>(z_m));
    }
  }
  o.point_count = static_cast<int>(o.member_points.size());
  o.centre = Eigen::Vector3d(0, 0, z_m);
  o.range_m = z_m;
  o.max_plane = Eigen::Vector3d(0, z_m, top_height_m);
  return o;
}

/// The image alone (optionally with rectification maps): no disparity image.
ts::LeftImage plain(const cv::Mat& image, const cv::Mat& map_x = cv::Mat(), const cv::Mat& map_y = cv::Mat()) {
  ts::LeftImage left;
  left.image = image;
  left.map_x = map_x;
  left.map_y = map_y;
  return left;
}

/// The image with a disparity image (and Q of the ideal pair, baseline 0.2 m) putting every pixel at
/// depth z_m (none matched for z_m <= 0).
ts::LeftImage with_depth(const cv::Mat& image, double z_m) {
  constexpr double kBaseline = 0.2;
  ts::LeftImage left = plain(image);
  left.disparity16 = cv::Mat(kSize, CV_16S, cv::Scalar(z_m > 0 ? std::lround(16.0 * kF * kBaseline / z_m) : -16));
  left.q = cv::Matx44d(1, 0, 0, -kCx, 0, 1, 0, -kCy, 0, 0, 0, kF, 0, 0, 1.0 / kBaseline, 0);
  return left;
}

ts::ImageBox image_box(const cv::Rect& r) {
  ts::ImageBox b;
  b.x = r.x;
  b.y = r.y;
  b.width = r.width;
  b.height = r.height;
  return b;
}

/// A water-coloured image with an obstacle painted in `object` over `object_box` and a candidate painted
/// in `candidate` over `candidate_box` (BGR 0-1), with +-3 grey levels of noise.
cv::Mat paint(const cv::Vec3d& water, const cv::Rect& object_box, const cv::Vec3d& object, const cv::Rect& candidate_box,
              const cv::Vec3d& candidate) {
  cv::Mat img(kSize, CV_8UC3, cv::Scalar(water[0] * 255, water[1] * 255, water[2] * 255));
  img(object_box).setTo(cv::Scalar(object[0] * 255, object[1] * 255, object[2] * 255));
  img(candidate_box).setTo(cv::Scalar(candidate[0] * 255, candidate[1] * 255, candidate[2] * 255));
  cv::Mat noise(kSize, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(7));
  img += noise;
  img -= cv::Scalar::all(3);
  return img;
}

struct Scene {
  std::vector<ts::Obstacle> obstacles;
  ts::BoxResult boxes;
};

/// obstacles[0]: a candidate 4 m away under obstacles[1], 12 m away (mirror geometry).
Scene mirror_scene(const cv::Rect& object_box, const cv::Rect& candidate_box) {
  Scene s;
  s.obstacles = {obstacle_over(candidate_box, 4.0, 0.4), obstacle_over(object_box, 12.0, 1.2)};
  s.boxes.boxes = {image_box(candidate_box), image_box(object_box)};
  s.boxes.kept = {true, true};
  return s;
}

const cv::Vec3d kWater(0.45, 0.35, 0.25), kWhite(0.9, 0.9, 0.9), kRed(0.12, 0.12, 0.78);
const cv::Rect kObjectBox(250, 150, 120, 60), kCandidateBox(262, 212, 96, 40);

cv::Vec3d blend(const cv::Vec3d& w, const cv::Vec3d& a, double t) { return w + t * (a - w); }

// The water's colour plus t times the white object's contrast along it and `residual` times that
// contrast across it (either way): a candidate whose colour share is t and whose relative residual is
// |residual|.
cv::Vec3d off_the_line(double t, double residual) {
  const Eigen::Vector3d w(kWater[0], kWater[1], kWater[2]), a = Eigen::Vector3d(kWhite[0], kWhite[1], kWhite[2]) - w;
  const Eigen::Vector3d across = a.cross(Eigen::Vector3d(0, 0, 1)).normalized();
  const Eigen::Vector3d c = w + t * a + residual * a.norm() * across;
  EXPECT_TRUE((c.array() >= 0.0).all() && (c.array() <= 1.0).all()) << c.transpose();
  return {c.x(), c.y(), c.z()};
}

}  // namespace

TEST(MeanPointColour, ReadsTheProjectedPixelsDirectlyOrThroughTheMaps) {
  cv::Mat img(kSize, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(256));
  const cv::Rect box(100, 80, 30, 20);
  const ts::Obstacle o = obstacle_over(box, 5.0, 0.5);
  // Reference: the mean of the same pixels read by index (the members are every 2nd pixel of the box).
  const auto reference = [&](const cv::Mat& rectified, int min_row) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int v = box.y; v < box.y + box.height; v += 2) {
      for (int u = box.x; u < box.x + box.width; u += 2) {
        if (v < min_row) continue;
        const cv::Vec3b p = rectified.at<cv::Vec3b>(v, u);
        sum += Eigen::Vector3d(p[0], p[1], p[2]) / 255.0;
        ++n;
      }
    }
    return Eigen::Vector3d(sum / n);
  };
  Eigen::Vector3d c;
  ASSERT_TRUE(ts::mean_point_colour(o.member_points, p1(), plain(img), -1e9, 100000, c));
  EXPECT_LT((c - reference(img, 0)).norm(), 1e-9);
  ASSERT_TRUE(ts::mean_point_colour(o.member_points, p1(), plain(img), 90, 100000, c));
  EXPECT_LT((c - reference(img, 90)).norm(), 1e-9);
  // Maps: rectified (u, v) reads raw (u + 7, v - 3); the reference remaps the whole image with OpenCV.
  cv::Mat map_x(kSize, CV_32F), map_y(kSize, CV_32F);
  for (int v = 0; v < kSize.height; ++v) {
    for (int u = 0; u < kSize.width; ++u) {
      map_x.at<float>(v, u) = static_cast<float>(u + 7);
      map_y.at<float>(v, u) = static_cast<float>(v - 3);
    }
  }
  cv::Mat rectified;
  cv::remap(img, rectified, map_x, map_y, cv::INTER_NEAREST);
  ASSERT_TRUE(ts::mean_point_colour(o.member_points, p1(), plain(img, map_x, map_y), -1e9, 100000, c));
  EXPECT_LT((c - reference(rectified, 0)).norm(), 1e-9);
  // Points behind the camera or off the image: none read.
  std::vector<tidewatch::Point3f> off = {{0.f, 0.f, -1.f}, {100.f, 0.f, 1.f}};
  EXPECT_FALSE(ts::mean_point_colour(off, p1(), plain(img), -1e9, 10, c));
}

TEST(DropReflections, DropsACandidateWithTheObjectsColourBlendedIntoTheWater) {
  for (const double t : {0.3, 0.55, 0.8}) {
    Scene s = mirror_scene(kObjectBox, kCandidateBox);
    const cv::Mat img = paint(kWater, kObjectBox, kWhite, kCandidateBox, blend(kWater, kWhite, t));
    const ts::ReflectionResult r =
        ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), ts::ReflectionOptions{}, s.boxes);
    ASSERT_EQ(r.checks.size(), 2u);
    EXPECT_EQ(r.checks[0].object, 1) << "t " << t;
    EXPECT_NEAR(r.checks[0].colour_share, t, 0.05) << "t " << t;
    EXPECT_LT(r.checks[0].colour_residual, 0.1) << "t " << t;
    EXPECT_TRUE(r.checks[0].reflection);
    EXPECT_EQ(r.dropped, 1);
    EXPECT_FALSE(s.boxes.kept[0]);
    EXPECT_TRUE(s.boxes.kept[1]);
    EXPECT_EQ(r.checks[1].object, -1);  // nothing farther above the far object
  }
}

TEST(DropReflections, KeepsACandidateWithAColourOfItsOwn) {
  // A red buoy in front of a white boat, in mirror geometry: same boxes, its own colour.
  Scene s = mirror_scene(kObjectBox, kCandidateBox);
  const cv::Mat img = paint(kWater, kObjectBox, kWhite, kCandidateBox, kRed);
  const ts::ReflectionResult r =
      ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), ts::ReflectionOptions{}, s.boxes);
  EXPECT_EQ(r.checks[0].object, 1);
  EXPECT_GT(r.checks[0].colour_residual, 0.35);
  EXPECT_FALSE(r.checks[0].reflection);
  EXPECT_EQ(r.dropped, 0);
  EXPECT_TRUE(s.boxes.kept[0]);
  // Half the object's contrast along its colour and more than half of it across: off the line, kept.
  {
    Scene s3 = mirror_scene(kObjectBox, kCandidateBox);
    const cv::Mat img3 = paint(kWater, kObjectBox, kWhite, kCandidateBox, off_the_line(0.5, -0.55));
    const auto r3 = ts::drop_reflections(s3.obstacles, p1(), 0.7, plain(img3), ts::ReflectionOptions{}, s3.boxes);
    EXPECT_NEAR(r3.checks[0].colour_share, 0.5, 0.05);
    EXPECT_NEAR(r3.checks[0].colour_residual, 0.55, 0.05);
    EXPECT_TRUE(s3.boxes.kept[0]);
  }
  // A candidate stronger than its object's colour (a white boat in front of a grey one) is kept too.
  Scene s2 = mirror_scene(kObjectBox, kCandidateBox);
  const cv::Vec3d grey = blend(kWater, kWhite, 0.3);
  const cv::Mat img2 = paint(kWater, kObjectBox, grey, kCandidateBox, kWhite);
  const ts::ReflectionResult r2 =
      ts::drop_reflections(s2.obstacles, p1(), 0.7, plain(img2), ts::ReflectionOptions{}, s2.boxes);
  EXPECT_GT(r2.checks[0].colour_share, 1.0);
  EXPECT_TRUE(s2.boxes.kept[0]);
}

TEST(DropReflections, ACandidateAsTallAsItsObjectHasTheLooserResidualLimit) {
  // A candidate a third of the way off the line (residual 0.35), two thirds of its object's height
  // (40 of 60 px): a reflection (mirror_colour_residual 0.45 applies from half the height).
  const cv::Vec3d colour = off_the_line(0.5, 0.35);
  // The check of a candidate `box` under the object, and whether its box was kept.
  const auto check = [&](const cv::Rect& box, const ts::ReflectionOptions& options, bool& kept) {
    Scene s = mirror_scene(kObjectBox, box);
    const cv::Mat img = paint(kWater, kObjectBox, kWhite, box, colour);
    const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), options, s.boxes);
    kept = s.boxes.kept[0];
    return r.checks[0];
  };
  bool kept = true;
  const ts::ReflectionCheck tall = check(kCandidateBox, {}, kept);
  EXPECT_EQ(tall.object, 1);
  EXPECT_NEAR(tall.colour_residual, 0.35, 0.05);
  EXPECT_TRUE(tall.reflection);
  EXPECT_FALSE(kept);
  // Without the looser limit, max_colour_residual (0.25) keeps it.
  ts::ReflectionOptions plain_limit;
  plain_limit.mirror_colour_residual = 0.25;
  EXPECT_FALSE(check(kCandidateBox, plain_limit, kept).reflection);
  EXPECT_TRUE(kept);
  // The same colour on a candidate a third of the object's height (a swimmer in front of a boat): kept.
  const ts::ReflectionCheck low = check(cv::Rect(262, 212, 96, 20), {}, kept);
  EXPECT_EQ(low.object, 1);
  EXPECT_NEAR(low.colour_residual, 0.35, 0.05);
  EXPECT_FALSE(low.reflection);
  EXPECT_TRUE(kept);
  // The tall candidate alone, the object painted 12 m away but not detected (the image strip above):
  // the looser limit is for detected objects only, so it is kept.
  {
    Scene s = mirror_scene(kObjectBox, kCandidateBox);
    s.obstacles.pop_back();
    s.boxes.boxes.pop_back();
    s.boxes.kept.pop_back();
    const cv::Mat img = paint(kWater, kObjectBox, kWhite, kCandidateBox, colour);
    const auto r =
        ts::drop_reflections(s.obstacles, p1(), 0.7, with_depth(img, 12.0), ts::ReflectionOptions{}, s.boxes);
    EXPECT_EQ(r.checks[0].object, -1);
    EXPECT_NEAR(r.checks[0].colour_residual, 0.35, 0.05);
    EXPECT_TRUE(s.boxes.kept[0]);
  }
}

namespace {

// a x `object` + b x the water: the two-source mix.
cv::Vec3d mix(const cv::Vec3d& object, double a, double b) { return a * object + b * kWater; }

// Reference for the mix fit: the least-squares (a, b) of candidate ~ a A + b W by OpenCV's SVD solver.
cv::Vec2d reference_mix(const Eigen::Vector3d& A, const Eigen::Vector3d& W, const Eigen::Vector3d& B) {
  const cv::Matx32d m(A.x(), W.x(), A.y(), W.y(), A.z(), W.z());
  cv::Vec2d ab;
  cv::solve(m, cv::Vec3d(B.x(), B.y(), B.z()), ab, cv::DECOMP_SVD);
  return ab;
}

}  // namespace

// A white hull read in shade near its water line (0.5 of its lit colour, the object colour A) over a
// reflection of the lit hull that carries 0.15 of the water's colour: B = 1.3 A + 0.15 W, brighter than
// A and so off the line from W to A (its colour share t is above 0.9). The two-source mix finds a and b
// (checked against an SVD solve of the measured colours) and drops it; without the mix test it is kept.
TEST(DropReflections, TheTwoSourceMixDropsAReflectionBrighterThanItsObject) {
  const cv::Vec3d shaded = 0.5 * kWhite;
  const cv::Mat img = paint(kWater, kObjectBox, shaded, kCandidateBox, mix(shaded, 1.3, 0.15));
  Scene s = mirror_scene(kObjectBox, kCandidateBox);
  const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), ts::ReflectionOptions{}, s.boxes);
  const ts::ReflectionCheck& c = r.checks[0];
  ASSERT_EQ(c.object, 1);
  EXPECT_GT(c.colour_share, 0.9) << "off the line test's range";
  const cv::Vec2d ab = reference_mix(c.object_bgr, c.water_bgr, c.candidate_bgr);
  EXPECT_NEAR(c.mix_object_share, ab[0], 1e-9);
  EXPECT_NEAR(c.mix_water_share, ab[1], 1e-9);
  EXPECT_NEAR(c.mix_object_share, 1.3, 0.05) << "the painted mix, up to the +-3 grey levels of noise";
  EXPECT_NEAR(c.mix_water_share, 0.15, 0.05);
  EXPECT_LT(c.mix_residual, 0.05);
  EXPECT_TRUE(c.reflection);
  EXPECT_FALSE(s.boxes.kept[0]);
  ts::ReflectionOptions line_only;
  line_only.mix_test = false;
  Scene t = mirror_scene(kObjectBox, kCandidateBox);
  const auto rl = ts::drop_reflections(t.obstacles, p1(), 0.7, plain(img), line_only, t.boxes);
  EXPECT_FALSE(rl.checks[0].reflection);
  EXPECT_TRUE(std::isnan(rl.checks[0].mix_residual));
  EXPECT_TRUE(t.boxes.kept[0]);
}

// What the mix test keeps: a red buoy in front of a red one in mirror geometry (B = 0.85 A, no water
// share), a mix with too much water (b = 0.7) or too little of the object (a = 0.4), a colour of its own
// (the residual), and any candidate under an object whose colour points the water's way (A = 1.8 W: a and
// b are not determined, no fit).
TEST(DropReflections, TheTwoSourceMixNeedsAShareOfWaterAndAFitThatHolds) {
  const auto check = [&](const cv::Vec3d& object, const cv::Vec3d& candidate) {
    Scene s = mirror_scene(kObjectBox, kCandidateBox);
    const cv::Mat img = paint(kWater, kObjectBox, object, kCandidateBox, candidate);
    ts::ReflectionOptions options;
    options.max_colour_residual = options.mirror_colour_residual = 0.0;  // the line test off: the mix alone
    const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), options, s.boxes);
    EXPECT_EQ(r.checks[0].reflection, !s.boxes.kept[0]);
    return r.checks[0];
  };
  const ts::ReflectionCheck same = check(kRed, mix(kRed, 0.85, 0.0));
  EXPECT_NEAR(same.mix_water_share, 0.0, 0.05);
  EXPECT_FALSE(same.reflection);
  const ts::ReflectionCheck watery = check(kRed, mix(kRed, 0.8, 0.7));
  EXPECT_NEAR(watery.mix_water_share, 0.7, 0.05);
  EXPECT_FALSE(watery.reflection);
  const ts::ReflectionCheck faint = check(kRed, mix(kRed, 0.4, 0.3));
  EXPECT_NEAR(faint.mix_object_share, 0.4, 0.05);
  EXPECT_FALSE(faint.reflection);
  const ts::ReflectionCheck own = check(kRed, mix(kRed, 1.0, 0.2) + cv::Vec3d(0.0, 0.12, 0.0));
  EXPECT_GT(own.mix_residual, 0.1);
  EXPECT_FALSE(own.reflection);
  const ts::ReflectionCheck greyish = check(1.8 * kWater, mix(1.8 * kWater, 0.9, 0.2));
  EXPECT_TRUE(std::isnan(greyish.mix_residual));
  EXPECT_FALSE(greyish.reflection);
  // ... and the first of these with b = 0.2 is a reflection (the check itself is not what keeps them).
  EXPECT_TRUE(check(kRed, mix(kRed, 0.85, 0.2)).reflection);
}

TEST(DropReflections, NeedsTheMirrorGeometry) {
  const cv::Vec3d reflection = blend(kWater, kWhite, 0.6);
  const ts::ReflectionOptions options;
  // Too far under the water line (gap > 0.3 x 60 + 4 px), beside it, or not farther away: not checked.
  const cv::Rect low(262, 250, 96, 40), beside(380, 212, 96, 40);
  for (const cv::Rect& c : {low, beside}) {
    Scene s = mirror_scene(kObjectBox, c);
    const cv::Mat img = paint(kWater, kObjectBox, kWhite, c, reflection);
    const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, with_depth(img, 30.0), options, s.boxes);
    EXPECT_EQ(r.checks[0].object, -1) << c;
    EXPECT_TRUE(s.boxes.kept[0]) << c;
    // The image strip above it is water (30 m away), of the colour beside it: inconclusive.
    EXPECT_TRUE(r.checks[0].checked) << c;
    EXPECT_LT(r.checks[0].strip_contrast, 0.08) << c;
    EXPECT_TRUE(std::isnan(r.checks[0].colour_share)) << c;
  }
  // The detected-object path alone (with the image strip above, the painted object would be read there).
  ts::ReflectionOptions detected_only;
  detected_only.use_image_above = false;
  const cv::Mat img = paint(kWater, kObjectBox, kWhite, kCandidateBox, reflection);
  Scene ok = mirror_scene(kObjectBox, kCandidateBox);
  EXPECT_EQ(ts::drop_reflections(ok.obstacles, p1(), 0.7, plain(img), detected_only, ok.boxes).dropped, 1);
  Scene near = mirror_scene(kObjectBox, kCandidateBox);
  near.obstacles[1].range_m = near.obstacles[0].range_m + 0.5;  // under 1 m farther
  EXPECT_EQ(ts::drop_reflections(near.obstacles, p1(), 0.7, plain(img), detected_only, near.boxes).dropped, 0);
  // A candidate reaching above the camera is not a reflection (the false match lies below the camera).
  Scene tall = mirror_scene(kObjectBox, kCandidateBox);
  tall.obstacles[0].max_plane.z() = 0.8;
  EXPECT_EQ(ts::drop_reflections(tall.obstacles, p1(), 0.7, plain(img), options, tall.boxes).dropped, 0);
  EXPECT_FALSE(ts::drop_reflections(tall.obstacles, p1(), 0.7, plain(img), options, tall.boxes).checks[0].checked);
  // A candidate under 0.3 of the object's height (min_mirror_height_fraction; 15 and 17 of 60 px) is not
  // its mirror image, whatever its colour: a swimmer in front of a boat. From 0.3 (19 px) it is checked.
  const auto dropped_with_height = [&](int height_px, const ts::ReflectionOptions& o) {
    const cv::Rect c(262, 212, 96, height_px);
    Scene s = mirror_scene(kObjectBox, c);
    const cv::Mat painted = paint(kWater, kObjectBox, kWhite, c, reflection);
    const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, plain(painted), o, s.boxes);
    EXPECT_EQ(r.checks[0].object, r.dropped == 1 ? 1 : -1) << height_px << " px";
    return r.dropped;
  };
  EXPECT_EQ(detected_only.min_mirror_height_fraction, 0.3);
  EXPECT_EQ(dropped_with_height(15, detected_only), 0);
  EXPECT_EQ(dropped_with_height(17, detected_only), 0);
  EXPECT_EQ(dropped_with_height(19, detected_only), 1);
  ts::ReflectionOptions any_height = detected_only;
  any_height.min_mirror_height_fraction = 0.0;
  EXPECT_EQ(dropped_with_height(15, any_height), 1);
  // An object box that was not kept mirrors nothing.
  Scene gone = mirror_scene(kObjectBox, kCandidateBox);
  gone.boxes.kept[1] = false;
  EXPECT_EQ(ts::drop_reflections(gone.obstacles, p1(), 0.7, plain(img), detected_only, gone.boxes).dropped, 0);
}

TEST(DropReflections, InconclusiveWhenTheObjectHasTheWatersColourOrTheImageIsGrey) {
  const cv::Vec3d faint = blend(kWater, kWhite, 0.05);  // contrast about 0.04 < min_contrast
  Scene s = mirror_scene(kObjectBox, kCandidateBox);
  const cv::Mat img = paint(kWater, kObjectBox, faint, kCandidateBox, faint);
  const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), ts::ReflectionOptions{}, s.boxes);
  EXPECT_EQ(r.checks[0].object, 1);
  EXPECT_LT(r.checks[0].contrast, 0.08);
  EXPECT_TRUE(std::isnan(r.checks[0].colour_share));
  EXPECT_TRUE(s.boxes.kept[0]);
  // Grey image, empty image, or the test off: no checks at all.
  const cv::Mat colour = paint(kWater, kObjectBox, kWhite, kCandidateBox, blend(kWater, kWhite, 0.6));
  cv::Mat grey;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  ts::ReflectionOptions off;
  off.enabled = false;
  for (const auto& [image, options] : {std::make_pair(grey, ts::ReflectionOptions{}), std::make_pair(cv::Mat(), ts::ReflectionOptions{}),
                                       std::make_pair(colour, off)}) {
    Scene t = mirror_scene(kObjectBox, kCandidateBox);
    const auto rr = ts::drop_reflections(t.obstacles, p1(), 0.7, plain(image), options, t.boxes);
    EXPECT_FALSE(rr.checks[0].checked);
    EXPECT_TRUE(t.boxes.kept[0]);
  }
}

TEST(DropReflections, ReadsTheImageAboveWhenTheObjectWasNotDetected) {
  // The mirrored object (beyond the range limit, say) is painted, 12 m away, but not an obstacle.
  const cv::Mat img = paint(kWater, kObjectBox, kWhite, kCandidateBox, blend(kWater, kWhite, 0.5));
  const auto candidate_alone = [] {
    Scene s = mirror_scene(kObjectBox, kCandidateBox);  // the candidate is 4 m away
    s.obstacles.pop_back();
    s.boxes.boxes.pop_back();
    s.boxes.kept.pop_back();
    return s;
  };
  for (const bool use : {true, false}) {
    Scene s = candidate_alone();
    ts::ReflectionOptions options;
    options.use_image_above = use;
    const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, with_depth(img, 12.0), options, s.boxes);
    EXPECT_EQ(r.checks[0].checked, use);
    EXPECT_EQ(r.checks[0].object, -1);
    EXPECT_EQ(s.boxes.kept[0], !use);
    if (use) {
      EXPECT_NEAR(r.checks[0].colour_share, 0.5, 0.05);
      EXPECT_NEAR(r.checks[0].strip_depth_m, 12.0, 0.1);
    }
  }
  // The strip must lie behind the candidate by min_range_gap_m (1 m) and be matched at all.
  for (const double z : {4.5, 0.0}) {
    Scene s = candidate_alone();
    const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, with_depth(img, z), {}, s.boxes);
    EXPECT_TRUE(r.checks[0].checked) << z;
    EXPECT_TRUE(std::isnan(r.checks[0].colour_share)) << z;
    EXPECT_TRUE(s.boxes.kept[0]) << z;
    if (z > 0) {
      EXPECT_NEAR(r.checks[0].strip_depth_m, 4.5, 0.1);
    } else {
      EXPECT_TRUE(std::isnan(r.checks[0].strip_depth_m));
    }
  }
  // Farther water of another colour above a swimmer whose colour lies between the two: the strip is
  // water like its surroundings, so the test is inconclusive and the swimmer kept.
  {
    const cv::Vec3d far_water(0.7, 0.6, 0.5);
    cv::Mat sea = paint(kWater, kObjectBox, kWater, kCandidateBox, blend(kWater, far_water, 0.6));
    sea(cv::Rect(0, 0, kSize.width, kCandidateBox.y)).setTo(cv::Scalar(0.7 * 255, 0.6 * 255, 0.5 * 255));
    Scene s = candidate_alone();
    const auto r = ts::drop_reflections(s.obstacles, p1(), 0.7, with_depth(sea, 12.0), {}, s.boxes);
    EXPECT_LT(r.checks[0].strip_contrast, 0.08);
    EXPECT_TRUE(s.boxes.kept[0]);
  }
  // With a red buoy's colour it is kept.
  Scene s = candidate_alone();
  const cv::Mat buoy = paint(kWater, kObjectBox, kWhite, kCandidateBox, kRed);
  EXPECT_EQ(ts::drop_reflections(s.obstacles, p1(), 0.7, with_depth(buoy, 12.0), {}, s.boxes).dropped, 0);
}

TEST(DropReflections, DoesNotDependOnTheObstacleOrder) {
  // Two objects, each with a reflection under it, and a red buoy under the second: shuffled orders give
  // the same drops.
  const cv::Rect a_box(60, 150, 120, 60), a_refl(72, 212, 96, 40);
  const cv::Rect b_box(400, 150, 120, 60), b_buoy(412, 212, 96, 40);
  cv::Mat img = paint(kWater, a_box, kWhite, a_refl, blend(kWater, kWhite, 0.5));
  img(b_box).setTo(cv::Scalar(0.9 * 255, 0.9 * 255, 0.9 * 255));
  img(b_buoy).setTo(cv::Scalar(0.12 * 255, 0.12 * 255, 0.78 * 255));
  std::vector<ts::Obstacle> obstacles = {obstacle_over(a_refl, 4.0, 0.4), obstacle_over(a_box, 12.0, 1.2),
                                         obstacle_over(b_buoy, 4.0, 0.4), obstacle_over(b_box, 12.0, 1.2)};
  std::vector<ts::ImageBox> boxes = {image_box(a_refl), image_box(a_box), image_box(b_buoy), image_box(b_box)};
  const std::vector<bool> expected_kept = {false, true, true, true};
  std::vector<int> order(4);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 6; ++trial) {
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<ts::Obstacle> obs;
    ts::BoxResult br;
    for (int k : order) {
      obs.push_back(obstacles[static_cast<std::size_t>(k)]);
      br.boxes.push_back(boxes[static_cast<std::size_t>(k)]);
      br.kept.push_back(true);
    }
    const auto r = ts::drop_reflections(obs, p1(), 0.7, plain(img), ts::ReflectionOptions{}, br);
    EXPECT_EQ(r.dropped, 1);
    for (std::size_t i = 0; i < order.size(); ++i) {
      EXPECT_EQ(br.kept[i], expected_kept[static_cast<std::size_t>(order[i])]) << "obstacle " << order[i];
    }
  }
}

TEST(DropReflections, RejectsBadOptionsAndMismatchedInputs) {
  Scene s = mirror_scene(kObjectBox, kCandidateBox);
  const cv::Mat img = paint(kWater, kObjectBox, kWhite, kCandidateBox, kWhite);
  const auto expect_throw = [&](ts::ReflectionOptions o, const char* field) {
    tidewatch::testing::expect_error_naming<std::invalid_argument>(
        [&] { ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), o, s.boxes); }, field);
  };
  ts::ReflectionOptions o;
  o.min_column_overlap = 0;
  expect_throw(o, "min_column_overlap");
  o = {};
  o.water_strip_from = 0.8;
  expect_throw(o, "water_strip_from");
  o = {};
  o.min_contrast = 0;
  expect_throw(o, "min_contrast");
  o = {};
  o.max_colour_share = 0.1;
  expect_throw(o, "min_colour_share");
  o = {};
  o.mirror_height_fraction = 0.0;
  expect_throw(o, "mirror_height_fraction");
  o = {};
  o.min_mirror_height_fraction = -0.1;
  expect_throw(o, "min_mirror_height_fraction");
  o = {};
  o.mix_min_object_share = 2.5;
  expect_throw(o, "mix_min_object_share");
  o = {};
  o.mix_max_water_share = 0.1;
  expect_throw(o, "mix_min_water_share");
  o = {};
  o.mix_max_residual = -0.01;
  expect_throw(o, "mix_max_residual");
  o = {};
  o.mix_min_sine = 0.0;
  expect_throw(o, "mix_min_sine");
  ts::BoxResult short_boxes;
  short_boxes.boxes = {image_box(kCandidateBox)};
  short_boxes.kept = {true};
  EXPECT_THROW(ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img), {}, short_boxes),
               std::invalid_argument);
  cv::Mat bad_map(kSize, CV_16S, cv::Scalar(0));
  EXPECT_THROW(ts::drop_reflections(s.obstacles, p1(), 0.7, plain(img, bad_map, bad_map), {}, s.boxes),
               std::invalid_argument);
}
