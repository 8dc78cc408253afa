// End to end on rendered synthetic maritime stereo (sim/maritime_renderer, the MODD2-like stream): StereoBM
// -> cloud -> Algorithm 1 -> image boxes, scored per frame against the renderer's ground truth with box
// IoU >= 0.5 for obstacles within 20 m and larger than 20 cm (before any tracking).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <iostream>
#include <optional>
#include <string>

#include "support/expect_error.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/sim/maritime_score.hpp"
#include "tidewatch/surface/detector.hpp"

namespace ts = tidewatch::surface;
namespace sim = tidewatch::sim;

namespace {

using Score = sim::ScoreTotals;

// Obstacles that count: within 20 m, larger than 20 cm and at least half visible (sim/maritime_score.hpp).
void score(const sim::MaritimeFrameTruth& truth, const ts::DetectionResult& r, Score& s) {
  s.add(sim::score_frame(truth, r.boxes.kept_rects()));
}

ts::StereoGeometry geometry_of(const sim::MaritimeRenderer& renderer) {
  const auto rect = tidewatch::io::rectification_for_rectified_input(renderer.calibration());
  return ts::rectified_stereo_geometry(rect.image_size, rect.Q, rect.P1);
}

// Least-squares plane (n up, n . x + d = 0) of the water the left camera actually sees within the
// detector's range (1-20 m), from the renderer's noise-free depth and labels: with 4 m swell (slopes up to
// ~4.5 deg) and most stereo points within a few metres, this local surface differs from the mean level
// (truth.water_normal / water_offset_m) by up to about 2 degrees and 10 cm, and it is what a plane fit to
// the cloud can find.
Eigen::Vector4d visible_water_plane(const sim::MaritimeStereoFrame& f, const sim::MaritimeRenderer& renderer) {
  const double fpx = renderer.focal_px();
  const cv::Point2d c = renderer.principal_point();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> pts;
  for (int v = 0; v < f.left_depth_m.rows; v += 3) {
    for (int u = 0; u < f.left_depth_m.cols; u += 3) {
      if (f.left_labels.at<int>(v, u) != sim::kLabelWater) continue;
      const double z = f.left_depth_m.at<float>(v, u);
      const Eigen::Vector3d p((u - c.x) / fpx * z, (v - c.y) / fpx * z, z);
      if (!std::isfinite(z) || p.norm() < 1.0 || p.norm() > 20.0) continue;
      pts.push_back(p);
      mean += p;
    }
  }
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.dot(f.truth.water_normal) < 0) n = -n;
  return {n.x(), n.y(), n.z(), -n.dot(mean)};
}

Score run_scenario(const std::string& scenario, int seed, int frames, Score* plane_errors = nullptr) {
  sim::MaritimeSimConfig config = sim::MaritimeSimConfig::scenario(scenario);
  config.seed = seed;
  // MODD2 resolution (1278x958) with the default configuration.
  const sim::MaritimeRenderer renderer(config, frames);
  ts::SurfaceDetector detector(ts::SurfaceConfig{}, geometry_of(renderer));
  Score s;
  for (int i = 0; i < frames; ++i) {
    const auto f = renderer.render(i);
    const auto r = detector.detect_stereo(f.left, f.right, ts::ImuAttitude{f.imu.roll_rad, f.imu.pitch_rad, 0.0});
    score(f.truth, r, s);
    if (plane_errors) {
      const Eigen::Vector4d visible = visible_water_plane(f, renderer);
      const double angle =
          std::acos(std::min(1.0, r.plane.normal().dot(visible.head<3>().normalized()))) * 180.0 / M_PI;
      const double mean_angle = std::acos(std::min(1.0, r.plane.normal().dot(f.truth.water_normal))) * 180.0 / M_PI;
      EXPECT_LT(angle, 0.5) << scenario << " frame " << i << " (to the mean level: " << mean_angle << " deg)";
      EXPECT_NEAR(r.plane.offset(), visible.w(), 0.03) << scenario << " frame " << i;
      EXPECT_LT(mean_angle, 3.0) << scenario << " frame " << i;
      EXPECT_NEAR(r.plane.offset(), f.truth.water_offset_m, 0.15) << scenario << " frame " << i;
      EXPECT_FALSE(r.plane.used_imu_fallback) << r.plane.reason;
    }
  }
  return s;
}

// A rendered open-sea stream and two detectors on it: `with` (the defaults unless given) and `without`
// (with one rule off), for the tests that compare a rule's detections with the same detector's without it.
struct WithAndWithout {
  WithAndWithout(int seed, int frames, const ts::SurfaceConfig& without, const ts::SurfaceConfig& with = {})
      : renderer(open_sea(seed), frames),
        with_rule(with, geometry_of(renderer)),
        without_rule(without, geometry_of(renderer)) {}
  static sim::MaritimeSimConfig open_sea(int seed) {
    sim::MaritimeSimConfig config = sim::MaritimeSimConfig::scenario("open");
    config.seed = seed;
    return config;
  }
  // Frame i and both detectors' results on it (with the frame's IMU attitude).
  struct Run {
    sim::MaritimeStereoFrame frame;
    ts::DetectionResult with, without;
  };
  Run run(int i) {
    Run r{renderer.render(i), {}, {}};
    const ts::ImuAttitude imu{r.frame.imu.roll_rad, r.frame.imu.pitch_rad, 0.0};
    r.with = with_rule.detect_stereo(r.frame.left, r.frame.right, imu);
    r.without = without_rule.detect_stereo(r.frame.left, r.frame.right, imu);
    return r;
  }
  const sim::MaritimeRenderer renderer;  // first: the detectors take its geometry
  ts::SurfaceDetector with_rule, without_rule;
};

/// The index in f.truth.obstacles of the obstacle of `kind` within tolerance_m of distance_m, if any.
std::optional<std::size_t> truth_index(const sim::MaritimeStereoFrame& f, const std::string& kind, double distance_m,
                                       double tolerance_m) {
  for (std::size_t k = 0; k < f.truth.obstacles.size(); ++k) {
    const auto& o = f.truth.obstacles[k];
    if (o.kind == kind && std::abs(o.distance_m - distance_m) < tolerance_m) return k;
  }
  return std::nullopt;
}

// Truth `at` of frame `f` (number `i`) is matched with the rule (`with`) and not without it, and the
// frame has more true positives with it.
void expect_matched_only_with_the_rule(const sim::MaritimeStereoFrame& f, const ts::DetectionResult& with,
                                       const ts::DetectionResult& without, std::size_t at, int i) {
  const auto sa = sim::score_frame(f.truth, with.boxes.kept_rects());
  const auto sb = sim::score_frame(f.truth, without.boxes.kept_rects());
  EXPECT_TRUE(sa.obstacles[at].matched) << "frame " << i << ", IoU " << sa.obstacles[at].best_iou;
  EXPECT_FALSE(sb.obstacles[at].matched) << "frame " << i << ", IoU " << sb.obstacles[at].best_iou;
  EXPECT_GT(sa.tp, sb.tp) << "frame " << i;
}

// Box r, which a rule dropped on frame f (number i), is no obstacle that counts: IoU under 0.5 with each.
void expect_on_no_counting_obstacle(const sim::MaritimeStereoFrame& f, const cv::Rect2d& r, int i) {
  for (const auto& o : f.truth.obstacles) {
    if (sim::truth_status(o, {}) != sim::TruthStatus::kCounts) continue;
    EXPECT_LT(sim::box_iou(r, o.box_px), 0.5) << "frame " << i << ": dropped box " << r << " is obstacle " << o.id;
  }
}

// A rule that drops `dropped` boxes (at least `at_least`) and only false positives: the same true
// positives with it as without, and that many fewer false ones.
void expect_only_false_positives_dropped(const Score& with, const Score& without, int dropped, int at_least) {
  EXPECT_GE(dropped, at_least);
  EXPECT_EQ(with.tp, without.tp);
  EXPECT_EQ(with.fp, without.fp - dropped);
}

}  // namespace

// The goal is F >= 0.9. Over the 96 open seeds of 20 frames it is reached since revision 19 (0.904),
// though not on every group of 24 seeds (docs/surface.md, measured with
// `tidewatch detect synthetic:SEED --scenario S --frames N --score`); these few frames are regression
// floors, not that measurement. Obstacles mostly hidden behind
// nearer ones no longer count (MaritimeObstacleTruth::visible_fraction). The remaining misses are
// (a) swimmers: the head's top is 1.6 r = 0.18-0.21 m above the water, at epsilon (0.2 m, the paper's
// default; 0.12-0.2 m with the ramp), so few of its points are above the surface (the upright points
// below the cut bring some of the rest, UprightPointsFindASwimmerAtTheCut); (b) obstacles joined in one flood-fill component with
// an adjacent false-match patch (another obstacle's reflection), whose box is then too wide for IoU 0.5.
// The false positives left are reflection patches that reconstruct as upright surfaces reaching below
// epsilon (the support test, ObstacleOptions::max_see_through, removes the rest). The bounds are
// regression floors below the measured values (printed).
TEST(DetectorStereo, OpenSeaFScore) {
  Score total;
  for (int seed : {11, 12}) {
    Score plane;
    const Score s = run_scenario("open", seed, 3, &plane);
    total.tp += s.tp, total.fp += s.fp, total.fn += s.fn, total.frames += s.frames;
  }
  std::cout << "[ synthetic stereo, open ] frames " << total.frames << ": TP " << total.tp << ", FP " << total.fp
            << ", FN " << total.fn << ", F = " << total.f_score() << ", aFP = " << total.afp() << "\n";
  // Measured 0.894 (TP 21, FP 2, FN 3 over 6 frames; 0.875 with FP 3 before revision 16).
  EXPECT_GE(total.f_score(), 0.8);
  EXPECT_LE(total.afp(), 0.75);     // measured 0.33
}

TEST(DetectorStereo, ReflectionsScenario) {
  const Score s = run_scenario("reflections", 23, 3);
  std::cout << "[ synthetic stereo, reflections ] frames " << s.frames << ": TP " << s.tp << ", FP " << s.fp
            << ", FN " << s.fn << ", F = " << s.f_score() << ", aFP = " << s.afp() << "\n";
  // Measured 0.83 (TP 10, FP 2, FN 2; 0.80 with FP 3 before revision 19's two-source mix,
  // 0.69 with TP 9, FP 5, FN 3 before revision 16).
  EXPECT_GE(s.f_score(), 0.65);
  // Measured 0.67 (2 FP in 3 frames; one FP moves it by 0.33). Reflections and glints are the paper's
  // Fig. 2 false positives; over 60 frames (3 seeds x 20) aFP is 1.17 (docs/surface.md).
  EXPECT_LE(s.afp(), 2.0);
}

TEST(DetectorStereo, EmptySeaHasFewFalsePositives) {
  const Score s = run_scenario("empty", 24, 3, nullptr);
  std::cout << "[ synthetic stereo, empty ] frames " << s.frames << ": FP " << s.fp << ", aFP = " << s.afp() << "\n";
  EXPECT_LE(s.afp(), 0.34);  // measured 0 (0.33 before revision 13)
}

// detect_stereo_result on a stereo result computed outside the detector (as a two-thread pipeline does)
// gives what detect_stereo gives (open seed 5, frames 1-2: five boxes each); a
// disparity or a left image of another size than the calibration is a clear error.
TEST(DetectorStereo, AStereoResultComputedElsewhereGivesTheSameBoxes) {
  sim::MaritimeSimConfig config = sim::MaritimeSimConfig::scenario("open");
  config.seed = 5;
  const sim::MaritimeRenderer renderer(config, 3);
  const ts::SurfaceConfig defaults;
  ts::SurfaceDetector detector(defaults, geometry_of(renderer));
  ts::SurfaceDetector other(defaults, geometry_of(renderer));
  const ts::StereoCloud stereo(defaults.stereo_options(), geometry_of(renderer));
  for (int i = 1; i <= 2; ++i) {
    const auto f = renderer.render(i);
    const ts::ImuAttitude imu{f.imu.roll_rad, f.imu.pitch_rad, 0.0};
    const auto r = detector.detect_stereo(f.left, f.right, imu);
    ASSERT_FALSE(r.boxes.kept_rects().empty()) << "frame " << i;
    const ts::StereoCloudResult computed = stereo.compute(f.left, f.right);
    const auto rs = other.detect_stereo_result(computed, imu, f.left);
    ASSERT_EQ(rs.boxes.kept_rects().size(), r.boxes.kept_rects().size());
    for (std::size_t k = 0; k < rs.boxes.kept_rects().size(); ++k)
      EXPECT_EQ(rs.boxes.kept_rects()[k], r.boxes.kept_rects()[k]);
    ts::StereoCloudResult small;
    small.disparity = cv::Mat(10, 10, CV_16S, cv::Scalar(0));
    EXPECT_THROW(detector.detect_stereo_result(small, imu), std::invalid_argument);
    tidewatch::testing::expect_error_naming<std::invalid_argument>(
        [&] { detector.detect_stereo_result(computed, imu, cv::Mat(10, 12, CV_8UC3, cv::Scalar::all(0))); },
        "left image is 12x10");
  }
}

// The mirror test (reflection_test.hpp) on seed 40 of the open scenario, whose boat 19 m away casts a
// reflection patch reconstructed 7 m in front of the camera, 0.8-0.9 times the boat's box height, with a
// colour residual of 0.4 (dropped by reflections.mirror_colour_residual; docs/surface.md, "A reflection
// is as tall as its object"): against the same detector without the test, every box it drops lies on a
// reflection or glint of the renderer's ground truth and on no obstacle that counts, and no true
// positive is lost. (Seed 9, used until revision 16, no longer has a drop in its first three
// frames: with the box tops from the members, its boat's lower rows give the patch a colour share of
// 0.24, under min_colour_share.)
TEST(DetectorStereo, MirrorTestDropsReflectionsOnly) {
  ts::SurfaceConfig off;
  off.reflections.enabled = false;
  WithAndWithout ab(40, 3, off);
  int dropped = 0;
  Score with, without;
  for (int i = 0; i < 3; ++i) {
    const auto [f, a, b] = ab.run(i);
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size()) << "frame " << i << ": the test must act on the boxes only";
    EXPECT_TRUE(std::none_of(b.reflections.checks.begin(), b.reflections.checks.end(),
                             [](const ts::ReflectionCheck& c) { return c.checked; }));
    with.add(sim::score_frame(f.truth, a.boxes.kept_rects()));
    without.add(sim::score_frame(f.truth, b.boxes.kept_rects()));
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      if (!a.reflections.checks[k].reflection) continue;
      ++dropped;
      EXPECT_TRUE(b.boxes.kept[k]);
      const auto& box = a.boxes.boxes[k];
      const cv::Rect2d r(box.x, box.y, box.width, box.height);
      double on_distractor = 0.0;
      for (const auto& d : f.truth.distractor_boxes) on_distractor = std::max(on_distractor, (r & d).area() / r.area());
      EXPECT_GT(on_distractor, 0.5) << "frame " << i << ": dropped box " << r << " is not on a reflection or glint";
      expect_on_no_counting_obstacle(f, r, i);
    }
  }
  std::cout << "[ mirror test, open seed 40 ] dropped " << dropped << "; with the test TP " << with.tp << " FP " << with.fp
            << ", without TP " << without.tp << " FP " << without.fp << "\n";
  expect_only_false_positives_dropped(with, without, dropped, 2);  // 3 (one per frame)
}

// The mirror test's two-source mix (reflections.mix_test) on open seed 29, frames 9-11 of 20: a white
// boat 2-3 m away casts a reflection patch reconstructed 1.6 m away, brighter than the boat's shaded lower
// rows (colour share 1.3-1.4, residual 1.8-2.1 off the line test's line) and B = 1.25 A + 0.2 W by the mix
// (measured). Against the same detector without the mix, every box it drops lies on a reflection of the
// renderer's ground truth and on no obstacle that counts, and no true positive is lost.
TEST(DetectorStereo, MixTestDropsAReflectionBrighterThanItsBoat) {
  ts::SurfaceConfig off;
  off.reflections.mix_test = false;
  WithAndWithout ab(29, 20, off);
  int dropped = 0;
  Score with, without;
  for (const int i : {9, 10, 11}) {
    const auto [f, a, b] = ab.run(i);
    with.add(sim::score_frame(f.truth, a.boxes.kept_rects()));
    without.add(sim::score_frame(f.truth, b.boxes.kept_rects()));
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size()) << "frame " << i << ": the mix must act on the boxes only here";
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      if (a.boxes.kept[k] || !b.boxes.kept[k]) continue;
      ++dropped;
      const ts::ReflectionCheck& c = a.reflections.checks[k];
      EXPECT_TRUE(c.reflection) << "frame " << i << ": only the mirror test drops differently";
      EXPECT_FALSE(b.reflections.checks[k].reflection);
      EXPECT_GE(c.mix_water_share, 0.12) << "frame " << i;
      const auto& box = a.boxes.boxes[k];
      const cv::Rect2d r(box.x, box.y, box.width, box.height);
      double on_reflection = 0.0;
      for (std::size_t d = 0; d < f.truth.distractor_boxes.size(); ++d) {
        if (f.truth.distractor_kinds[d] == "reflection") {
          on_reflection = std::max(on_reflection, (r & f.truth.distractor_boxes[d]).area() / r.area());
        }
      }
      EXPECT_GT(on_reflection, 0.5) << "frame " << i << ": dropped box " << r << " is not on a reflection";
      expect_on_no_counting_obstacle(f, r, i);
    }
  }
  std::cout << "[ mirror test's mix, open seed 29 ] dropped " << dropped << "; with it TP " << with.tp << " FP "
            << with.fp << ", without TP " << without.tp << " FP " << without.fp << "\n";
  expect_only_false_positives_dropped(with, without, dropped, 3);  // one a frame, measured
}

// Wave crests (boxes.crest_min_aspect, box_projection.hpp) on open seed 18, frames 1-3 of 20: a patch of
// false matches along the water 7.8-8.4 m away, 0.15 m high (under the paper's 0.2 m epsilon, let through
// by the lowered near cut) and boxed 3-5 times wider than tall. Against the same detector without the
// rule, every box it drops is low and wide and on no obstacle that counts, and no true positive is lost.
TEST(DetectorStereo, WaveCrestRuleDropsALowWidePatch) {
  ts::SurfaceConfig off;
  off.boxes.crest_min_aspect = 0.0;
  WithAndWithout ab(18, 20, off);
  int dropped = 0;
  Score with, without;
  for (const int i : {1, 2, 3}) {
    const auto [f, a, b] = ab.run(i);
    with.add(sim::score_frame(f.truth, a.boxes.kept_rects()));
    without.add(sim::score_frame(f.truth, b.boxes.kept_rects()));
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size()) << "frame " << i << ": the rule acts on the boxes only";
    EXPECT_EQ(b.boxes.dropped_crest, 0);
    dropped += a.boxes.dropped_crest;
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      if (a.boxes.kept[k] || !b.boxes.kept[k]) continue;
      const auto& box = a.boxes.boxes[k];
      EXPECT_LT(a.obstacles[k].max_plane.z(), off.above.epsilon_m) << "frame " << i;
      EXPECT_GT(box.width, 3.0 * box.height) << "frame " << i;
      const cv::Rect2d r(box.x, box.y, box.width, box.height);
      expect_on_no_counting_obstacle(f, r, i);
    }
  }
  std::cout << "[ wave crests, open seed 18 ] dropped " << dropped << "; with the rule TP " << with.tp << " FP "
            << with.fp << ", without TP " << without.tp << " FP " << without.fp << "\n";
  expect_only_false_positives_dropped(with, without, dropped, 3);  // one a frame, measured
}

// The hidden-base rule (objects.min_hidden_below, unseen_base.hpp) on seed 21 of the open scenario,
// whose buoy 13.7 m away stands behind a boat 4.9 m away that hides its lower 40 % (docs/surface.md):
// without the rule the buoy's visible part floats over the boat and is dropped as a false match; with
// it the buoy is found, and every object the rule keeps is a box on an obstacle of the ground truth.
TEST(DetectorStereo, HiddenBaseKeepsABuoyBehindABoat) {
  ts::SurfaceConfig off;
  off.objects.min_hidden_below = 0.0;
  WithAndWithout ab(21, 2, off);
  int kept_hidden = 0;
  for (int i = 0; i < 2; ++i) {
    const auto [f, a, b] = ab.run(i);
    const auto found = truth_index(f, "buoy", 13.7, 0.5);
    ASSERT_TRUE(found) << "frame " << i << ": the scene changed";
    const std::size_t at = *found;
    EXPECT_LT(f.truth.obstacles[at].visible_fraction, 0.8);
    EXPECT_GE(sim::score_frame(f.truth, a.boxes.kept_rects()).obstacles[at].best_iou, 0.5) << "frame " << i;
    EXPECT_LT(sim::score_frame(f.truth, b.boxes.kept_rects()).obstacles[at].best_iou, 0.5) << "frame " << i;
    EXPECT_EQ(b.kept_hidden_base, 0);
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      if (!a.obstacles[k].base_hidden || !a.boxes.kept[k]) continue;
      ++kept_hidden;
      const auto& box = a.boxes.boxes[k];
      const cv::Rect2d r(box.x, box.y, box.width, box.height);
      double on_truth = 0.0;
      for (const auto& o : f.truth.obstacles) on_truth = std::max(on_truth, sim::box_iou(r, o.box_px));
      EXPECT_GE(on_truth, 0.5) << "frame " << i << ": box " << r << " kept by the rule is on no obstacle";
    }
  }
  EXPECT_GE(kept_hidden, 2);
}

// Open seed 20, frame 19: a patch of wrong disparities on the boat 2.3 m ahead is reconstructed
// 7.1 m away, inside the boat's box, and scored a false positive; the enclosure test drops it and only
// boxes that match no obstacle.
TEST(DetectorStereo, EnclosureTestDropsAPatchOnABoat) {
  ts::SurfaceConfig off;
  off.enclosed.enabled = false;
  WithAndWithout ab(20, 20, off);
  for (const int i : {19}) {
    const auto [f, a, b] = ab.run(i);
    EXPECT_GE(a.enclosed.dropped, 1) << "frame " << i;
    EXPECT_EQ(b.enclosed.dropped, 0);
    const auto sa = sim::score_frame(f.truth, a.boxes.kept_rects());
    const auto sb = sim::score_frame(f.truth, b.boxes.kept_rects());
    EXPECT_EQ(sa.tp, sb.tp) << "frame " << i;
    EXPECT_EQ(sa.fp, sb.fp - a.enclosed.dropped) << "frame " << i << ": a dropped box was not a false positive";
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      if (!a.enclosed.checks[k].dropped) continue;
      const auto& box = a.boxes.boxes[k];
      const cv::Rect2d r(box.x, box.y, box.width, box.height);
      for (const auto& o : f.truth.obstacles) EXPECT_LT(sim::box_iou(r, o.box_px), 0.5) << "frame " << i;
      EXPECT_GT(a.obstacles[k].range_m, a.obstacles[static_cast<std::size_t>(a.enclosed.checks[k].enclosing)].range_m + 3.0);
    }
  }
}

// Open seed 24, frames 0 and 16: a boat 18.8 m away behind a red spar buoy 8.1 m away is found as its
// body and a sliver of its bow, with the buoy between them; the matcher left the buoy's plain body
// unmatched, so few of the gap's pixels are matched nearer. With bridge.occluder_boxes (on by default)
// the gap's unmatched pixels inside the buoy's box count as hidden and the occluded-gap rule joins the
// two: the sliver was a false positive.
TEST(DetectorStereo, BridgeJoinsAHullSplitByAPlainBuoy) {
  ts::SurfaceConfig off;
  off.bridge.occluder_boxes = false;
  WithAndWithout ab(24, 20, off);
  for (const int i : {0, 16}) {
    const auto [f, a, b] = ab.run(i);
    EXPECT_GE(a.bridge.joined, 1) << "frame " << i;
    EXPECT_EQ(b.bridge.joined, 0);
    const auto sa = sim::score_frame(f.truth, a.boxes.kept_rects());
    const auto sb = sim::score_frame(f.truth, b.boxes.kept_rects());
    EXPECT_GE(sa.tp, sb.tp) << "frame " << i;
    EXPECT_LT(sa.fp, sb.fp) << "frame " << i;
    const auto found = truth_index(f, "boat", 18.8, 0.5);
    ASSERT_TRUE(found) << "frame " << i << ": the scene changed";
    const std::size_t at = *found;
    EXPECT_GT(sa.obstacles[at].best_iou, sb.obstacles[at].best_iou) << "frame " << i;
  }
}

// Open seed 26, frames 2-4: a boat 19.9 m away with a buoy 11 m away in front of its middle is found as
// two parts at one depth; the occluded-gap rule (bridge.occluded_gaps, on by default) joins them. Its
// box then covers the boat (IoU 0.81-0.87 measured); without the rule the larger part's box has about
// half of it (0.47-0.51 measured since the box bottoms at the local water level, under 0.5 before), and
// the other part is a false positive.
TEST(DetectorStereo, OccludedGapJoinsABoatCutByABuoy) {
  ts::SurfaceConfig off;
  off.bridge.occluded_gaps = false;
  WithAndWithout ab(26, 5, off);
  int tp_with = 0, tp_without = 0, fp_with = 0, fp_without = 0;
  for (const int i : {2, 3, 4}) {
    const auto [f, a, b] = ab.run(i);
    const auto found = truth_index(f, "boat", 19.9, 0.5);
    ASSERT_TRUE(found) << "frame " << i << ": the scene changed";
    const std::size_t at = *found;
    EXPECT_GE(a.bridge.joined, 1) << "frame " << i;
    EXPECT_EQ(b.bridge.joined, 0) << "frame " << i;
    const auto sa = sim::score_frame(f.truth, a.boxes.kept_rects());
    const auto sb = sim::score_frame(f.truth, b.boxes.kept_rects());
    EXPECT_GT(sa.obstacles[at].best_iou, 0.75) << "frame " << i;
    EXPECT_LT(sb.obstacles[at].best_iou, 0.55) << "frame " << i;
    EXPECT_LT(sa.fp, sb.fp) << "frame " << i;
    tp_with += sa.tp, tp_without += sb.tp, fp_with += sa.fp, fp_without += sb.fp;
  }
  std::cout << "[ occluded gap ] frames 2-4: TP " << tp_with << " joined, " << tp_without << " not; FP " << fp_with
            << " / " << fp_without << "\n";
  EXPECT_GE(tp_with, tp_without + 2);
}

// Open seed 52, frames 1, 3 and 4: a dark red buoy 10.8 m away whose shaded half block matching leaves
// unmatched, so its points and its box cover the other half (IoU 0.39-0.42). The colour growth
// (colour_growth.*, on by default) widens the box over the unmatched red pixels beside it (0.72-0.74
// measured).
TEST(DetectorStereo, ColourGrowthWidensAHalfMatchedBuoy) {
  ts::SurfaceConfig off;
  off.colour_growth.enabled = false;
  WithAndWithout ab(52, 5, off);
  for (const int i : {1, 3, 4}) {
    const auto [f, a, b] = ab.run(i);
    const auto found = truth_index(f, "buoy", 10.8, 0.3);
    ASSERT_TRUE(found) << "frame " << i << ": the scene changed";
    const std::size_t at = *found;
    EXPECT_GE(a.colour_growth.grown, 1) << "frame " << i;
    EXPECT_EQ(b.colour_growth.grown, 0) << "frame " << i;
    expect_matched_only_with_the_rule(f, a, b, at, i);
  }
}

// Open seed 73, frames 5 and 9: a spar buoy 4.6 m away stands in the reflection of a boat 15 m away,
// a low patch of false matches that the flood fill joins to the buoy's sides; its box is 2.5-2.8 times
// the buoy's width (IoU 0.35 and 0.38). The skirt test (skirt_test.hpp, skirts.*, on by default) cuts the
// reflected patches off (IoU 0.53 and 0.69 measured).
TEST(DetectorStereo, SkirtTestCutsAReflectionOffASparBuoy) {
  ts::SurfaceConfig off;
  off.skirts.enabled = false;
  WithAndWithout ab(73, 10, off);
  for (const int i : {5, 9}) {
    const auto [f, a, b] = ab.run(i);
    const auto found = truth_index(f, "buoy", 4.6, 0.3);
    ASSERT_TRUE(found) << "frame " << i << ": the scene changed";
    const std::size_t at = *found;
    EXPECT_GE(a.skirts.dropped, 1) << "frame " << i;
    EXPECT_EQ(b.skirts.found, 0) << "frame " << i;
    expect_matched_only_with_the_rule(f, a, b, at, i);
  }
}

// Open seed 23, frames 11-13: a swimmer 11.7 m away whose head rises 0.2 m, against a cut of 0.16 m
// there. Step 7 keeps only its top, too few points for the density test; the upright points below the
// cut (upright_points.hpp) bring its lower part, and with the flank growth its box is the head's.
TEST(DetectorStereo, UprightPointsFindASwimmerAtTheCut) {
  ts::SurfaceConfig off;
  off.upright.enabled = false;
  WithAndWithout ab(23, 14, off);
  int found_with = 0, found_without = 0;
  for (const int i : {11, 12, 13}) {
    const auto [f, a, b] = ab.run(i);
    int swimmer = -1;
    for (std::size_t k = 0; k < f.truth.obstacles.size(); ++k) {
      const auto& o = f.truth.obstacles[k];
      if (o.kind == "swimmer" && o.distance_m > 11.0 && o.distance_m < 12.5) swimmer = static_cast<int>(k);
    }
    ASSERT_GE(swimmer, 0) << "frame " << i << ": the scene changed (no swimmer at 11-12.5 m)";
    EXPECT_GT(a.upright_points, 0);
    EXPECT_EQ(b.upright_points, 0);
    const auto sa = sim::score_frame(f.truth, a.boxes.kept_rects());
    const auto sb = sim::score_frame(f.truth, b.boxes.kept_rects());
    found_with += sa.obstacles[static_cast<std::size_t>(swimmer)].matched ? 1 : 0;
    found_without += sb.obstacles[static_cast<std::size_t>(swimmer)].matched ? 1 : 0;
    EXPECT_GE(sa.tp, sb.tp) << "frame " << i;
    EXPECT_LE(sa.fp, sb.fp + 1) << "frame " << i;
  }
  std::cout << "[ upright points ] swimmer found in " << found_with << " of 3 frames, " << found_without
            << " without\n";
  EXPECT_GE(found_with, 2);  // measured 2 of 3 (3 of 3 before the box tops from the members)
  EXPECT_EQ(found_without, 0);
}
