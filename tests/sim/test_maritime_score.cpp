// Scoring against the maritime ground truth (sim/maritime_score) and the occlusion-aware truth
// (MaritimeObstacleTruth::visible_fraction from the rendered labels).
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/sim/maritime_score.hpp"

namespace tidewatch::sim {
namespace {

MaritimeObstacleTruth obstacle(int id, cv::Rect2d box, double distance, double size, double visible) {
  MaritimeObstacleTruth o;
  o.id = id;
  o.kind = "buoy";
  o.box_px = box;
  o.distance_m = distance;
  o.size_m = Eigen::Vector3d(size, size, size);
  o.visible_fraction = visible;
  return o;
}

TEST(MaritimeScore, CountsIgnoresAndMatchesOneToOne) {
  MaritimeFrameTruth t;
  t.obstacles.push_back(obstacle(1, {100, 100, 40, 40}, 10, 0.5, 1.0));   // counts
  t.obstacles.push_back(obstacle(2, {300, 100, 20, 20}, 25, 0.5, 1.0));   // too far
  t.obstacles.push_back(obstacle(3, {400, 100, 20, 20}, 10, 0.15, 1.0));  // too small
  t.obstacles.push_back(obstacle(4, {500, 100, 40, 40}, 12, 0.5, 0.3));   // mostly hidden
  t.obstacles.push_back(obstacle(5, {600, 100, 40, 40}, 12, 0.5, -1.0));  // not computed: counts
  t.distractor_boxes.push_back({800, 300, 50, 20});
  const std::vector<cv::Rect2d> det = {
      {102, 101, 40, 40},  // second detection of 1 (lower IoU): FP
      {100, 100, 40, 40},  // TP for 1
      {301, 100, 20, 20},  // on the far obstacle: ignored
      {505, 105, 20, 20},  // inside the hidden one's box: ignored
      {810, 300, 30, 20},  // FP on a distractor
      {0, 0, 10, 10},      // FP on nothing
  };
  const FrameScore s = score_frame(t, det);
  EXPECT_EQ(s.tp, 1);
  EXPECT_EQ(s.fn, 1);  // obstacle 5
  EXPECT_EQ(s.fp, 3);
  EXPECT_EQ(s.fp_on_distractors, 1);
  EXPECT_EQ(s.ignored_detections, 2);
  EXPECT_EQ(s.obstacles[1].status, TruthStatus::kTooFar);
  EXPECT_EQ(s.obstacles[2].status, TruthStatus::kTooSmall);
  EXPECT_EQ(s.obstacles[3].status, TruthStatus::kOccluded);
  EXPECT_EQ(s.obstacles[4].status, TruthStatus::kCounts);
  EXPECT_EQ(s.obstacles[0].fragments, 2);
  EXPECT_EQ(s.detection_match[0], -1);
  EXPECT_EQ(s.detection_match[1], 0);
  EXPECT_EQ(s.detection_match[2], -2);
  EXPECT_EQ(s.detection_match[5], -1);
  ScoreTotals totals;
  totals.add(s);
  totals.add(s);
  EXPECT_EQ(totals.frames, 2);
  EXPECT_NEAR(totals.f_score(), 2.0 * 2 / (2.0 * 2 + 6 + 2), 1e-12);
  EXPECT_NEAR(totals.afp(), 3.0, 1e-12);
}

TEST(MaritimeScore, CountingObstaclesAreMatchedBeforeIgnoredOnes) {
  MaritimeFrameTruth t;
  t.obstacles.push_back(obstacle(1, {100, 100, 40, 40}, 25, 0.5, 1.0));  // too far, box identical to det
  t.obstacles.push_back(obstacle(2, {104, 104, 40, 40}, 10, 0.5, 1.0));  // counts, IoU 0.67 with det
  const FrameScore s = score_frame(t, {{100, 100, 40, 40}});
  EXPECT_EQ(s.tp, 1);
  EXPECT_EQ(s.fp, 0);
  EXPECT_EQ(s.detection_match[0], 1);
}

// TruthBox::kVisible matches against visible_box_px where it is known, box_px elsewhere.
TEST(MaritimeScore, VisibleTruthBoxOnlyWhereKnown) {
  MaritimeFrameTruth t;
  t.obstacles.push_back(obstacle(1, {100, 100, 40, 40}, 10, 0.5, 0.6));  // right half hidden
  t.obstacles.back().visible_box_px = {100, 100, 20, 40};
  t.obstacles.push_back(obstacle(2, {300, 100, 40, 40}, 10, 0.5, -1.0));  // not rendered: no visible box
  const std::vector<cv::Rect2d> det = {{100, 100, 21, 40}, {300, 100, 40, 40}};
  const FrameScore silhouette = score_frame(t, det);
  EXPECT_EQ(silhouette.tp, 2);  // the half box: IoU 21 / 40 = 0.525 with the whole silhouette
  ScoreOptions visible;
  visible.truth_box = ScoreOptions::TruthBox::kVisible;
  EXPECT_EQ(&scored_box(t.obstacles[0], visible), &t.obstacles[0].visible_box_px);
  EXPECT_EQ(&scored_box(t.obstacles[1], visible), &t.obstacles[1].box_px);
  EXPECT_EQ(&scored_box(t.obstacles[0], ScoreOptions{}), &t.obstacles[0].box_px);
  const FrameScore v = score_frame(t, det, visible);
  EXPECT_EQ(v.tp, 2);
  EXPECT_NEAR(v.obstacles[0].best_iou, 20.0 / 21.0, 1e-12);
  EXPECT_NEAR(silhouette.obstacles[0].best_iou, 21.0 / 40.0, 1e-12);
  // A box a little wider than the whole silhouette misses the visible part.
  const FrameScore whole = score_frame(t, {{98, 100, 44, 40}}, visible);  // IoU 800 / 1760
  EXPECT_EQ(whole.tp, 0);
  EXPECT_EQ(whole.fp, 1);
  EXPECT_EQ(whole.fn, 2);
}

// visible_fraction: the pixels labelled with the obstacle over its unoccluded silhouette; visible_box_px:
// their bounding box.
TEST(MaritimeScore, VisibleFractionFromLabels) {
  MaritimeSimConfig c = MaritimeSimConfig::scenario("open");
  c.seed = 12;  // has a buoy behind a boat
  c.camera.width_px = 426;
  c.camera.height_px = 320;
  const MaritimeRenderer r(c, 2);
  const MaritimeStereoFrame f = r.render(0);
  int partly_hidden = 0;
  for (const auto& o : f.truth.obstacles) {
    ASSERT_GE(o.silhouette_px, 0);
    ASSERT_GE(o.visible_fraction, 0.0);
    ASSERT_LE(o.visible_fraction, 1.0);
    const long labelled = cv::countNonZero(f.left_labels == o.id);
    EXPECT_NEAR(o.visible_fraction * static_cast<double>(o.silhouette_px), static_cast<double>(labelled), 0.5)
        << o.id;
    partly_hidden += o.visible_fraction < 0.5 ? 1 : 0;
    const cv::Rect labelled_box = cv::boundingRect(f.left_labels == o.id);
    EXPECT_EQ(o.visible_box_px, cv::Rect2d(labelled_box)) << o.id;
    if (o.visible_fraction > 0.0) {
      // Where it is visible, its box lies in the silhouette's (up to the wave troughs below the level).
      EXPECT_GE(o.visible_box_px.x, o.box_px.x - 1.0) << o.id;
      EXPECT_LE(o.visible_box_px.x + o.visible_box_px.width, o.box_px.x + o.box_px.width + 1.0) << o.id;
      EXPECT_GE(o.visible_box_px.y, o.box_px.y - 1.0) << o.id;
    }
  }
  EXPECT_GE(partly_hidden, 1);
  // truth() alone does not compute it.
  for (const auto& o : r.truth(0).obstacles) EXPECT_LT(o.visible_fraction, 0.0);
}

}  // namespace
}  // namespace tidewatch::sim
