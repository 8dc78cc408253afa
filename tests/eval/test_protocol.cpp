// Box IoU, the paper's evaluation protocol and the official MODD2 variant on hand-made frames.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "tidewatch/eval/protocol.hpp"

namespace tidewatch::eval {
namespace {

GroundTruthBox gt(double x, double y, double w, double h, std::optional<double> distance = 10.0, int id = -1) {
  return GroundTruthBox{cv::Rect2d(x, y, w, h), distance, id};
}
ReportedBox rep(double x, double y, double w, double h, int id = -1) { return ReportedBox{cv::Rect2d(x, y, w, h), id}; }

/// Pixel-counting IoU on integer boxes: the obvious reference.
double reference_iou(const cv::Rect& a, const cv::Rect& b) {
  int inter = 0, uni = 0;
  for (int y = -5; y < 40; ++y) {
    for (int x = -5; x < 40; ++x) {
      const bool ia = a.contains({x, y});
      const bool ib = b.contains({x, y});
      inter += ia && ib;
      uni += ia || ib;
    }
  }
  return uni ? static_cast<double>(inter) / uni : 0.0;
}

TEST(BoxIou, HandComputedAndReference) {
  EXPECT_NEAR(box_iou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0, 1e-12);
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 10, 10}, {10, 0, 10, 10}), 0.0);  // touching
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 0, 10}, {0, 0, 10, 10}), 0.0);    // no area
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> pos(0, 20), size(0, 15);
  for (int t = 0; t < 300; ++t) {
    const cv::Rect a(pos(rng), pos(rng), size(rng), size(rng));
    const cv::Rect b(pos(rng), pos(rng), size(rng), size(rng));
    ASSERT_NEAR(box_iou(cv::Rect2d(a), cv::Rect2d(b)), reference_iou(a, b), 1e-12) << t;
  }
}

TEST(PaperProtocol, MatchesIgnoresFarGroundTruthAndCountsFalsePositives) {
  EvalFrame f;
  f.ground_truth = {gt(0, 100, 40, 40, 10.0), gt(200, 100, 40, 40, 30.0)};
  // Match with IoU 30*40 / (2*1600 - 1200) = 0.6; a report on the far object; a stray report.
  f.reported = {rep(10, 100, 40, 40), rep(200, 100, 40, 40), rep(500, 300, 30, 30)};
  const FrameEvaluation e = evaluate_frame(f, paper_protocol());
  EXPECT_EQ(e.tp, 1);
  EXPECT_EQ(e.fn, 0);
  EXPECT_EQ(e.fp, 1);
  EXPECT_EQ(e.ground_truth_counted, 1);
  EXPECT_EQ(e.ground_truth_ignored, 1);
  EXPECT_EQ(e.reported_ignored, 1);  // absorbed by the ignored far object
  EXPECT_EQ(e.false_positives, std::vector<int>{2});
  ASSERT_EQ(e.match_gt.size(), 1u);
  EXPECT_EQ(e.match_gt[0], 0);
  EXPECT_EQ(e.match_reported[0], 0);
  EXPECT_NEAR(e.match_iou[0], 0.6, 1e-12);
  EXPECT_EQ(e.reported_counted, (std::vector<char>{1, 0, 1}));

  EvalOptions no_absorb = paper_protocol();
  no_absorb.ignored_ground_truth_absorbs = false;
  EXPECT_EQ(evaluate_frame(f, no_absorb).fp, 2);
  EvalOptions no_range = paper_protocol();
  no_range.max_distance_m = 0.0;
  const FrameEvaluation all = evaluate_frame(f, no_range);
  EXPECT_EQ(all.tp, 2);
  EXPECT_EQ(all.fp, 1);
}

TEST(PaperProtocol, GroundTruthMarkedIgnoreIsNeitherMatchedNorMissed) {
  EvalFrame f;
  f.ground_truth = {gt(0, 100, 40, 40, 10.0), gt(200, 100, 40, 40, 10.0)};
  f.ground_truth[1].ignore = true;  // e.g. hidden behind a nearer obstacle
  f.reported = {rep(0, 100, 40, 40), rep(200, 100, 40, 40)};
  const FrameEvaluation e = evaluate_frame(f, paper_protocol());
  EXPECT_EQ(e.tp, 1);
  EXPECT_EQ(e.fp, 0);  // the report on the ignored object is absorbed
  EXPECT_EQ(e.fn, 0);
  EXPECT_EQ(e.ground_truth_ignored, 1);
  f.reported.pop_back();
  EXPECT_EQ(evaluate_frame(f, paper_protocol()).fn, 0);  // and missing it is no miss
  f.ground_truth[1].ignore = false;
  EXPECT_EQ(evaluate_frame(f, paper_protocol()).fn, 1);
}

TEST(PaperProtocol, IouThresholdIsInclusive) {
  EvalFrame f;
  f.ground_truth = {gt(0, 0, 30, 10)};
  f.reported = {rep(10, 0, 30, 10)};  // inter 200, union 400: IoU exactly 0.5
  EXPECT_EQ(evaluate_frame(f, paper_protocol()).tp, 1);
  f.reported = {rep(10.5, 0, 30, 10)};
  const FrameEvaluation e = evaluate_frame(f, paper_protocol());
  EXPECT_EQ(e.tp, 0);
  EXPECT_EQ(e.fp, 1);
  EXPECT_EQ(e.fn, 1);
  EXPECT_EQ(e.false_negatives, std::vector<int>{0});
}

TEST(PaperProtocol, OptimalMatcherFindsMoreMatchesThanGreedy) {
  EvalFrame f;
  f.ground_truth = {gt(0, 0, 10, 10), gt(2, 0, 10, 10)};
  // r0: IoU 0.905 with g0, 0.708 with g1; r1: 0.538 with g0, 0.333 with g1.
  f.reported = {rep(0.5, 0, 10, 10), rep(-3, 0, 10, 10)};
  EvalOptions o = paper_protocol();
  o.max_inside_fraction = 2.0;
  o.min_box_area_px2 = 0.0;
  const FrameEvaluation opt = evaluate_frame(f, o);
  EXPECT_EQ(opt.tp, 2);
  EXPECT_EQ(opt.match_reported, (std::vector<int>{1, 0}));
  o.matcher = "greedy";
  const FrameEvaluation greedy = evaluate_frame(f, o);
  EXPECT_EQ(greedy.tp, 1);
  EXPECT_EQ(greedy.fp, 1);
  EXPECT_EQ(greedy.fn, 1);
  EXPECT_EQ(greedy.match_reported, std::vector<int>{0});
}

/// Largest number of one-to-one pairs with IoU >= t, by brute force.
int brute_max_matches(const EvalFrame& f, double t, std::size_t g, std::vector<char>& used) {
  if (g == f.ground_truth.size()) return 0;
  int best = brute_max_matches(f, t, g + 1, used);
  for (std::size_t r = 0; r < f.reported.size(); ++r) {
    if (used[r] || box_iou(f.ground_truth[g].box_px, f.reported[r].box_px) < t) continue;
    used[r] = 1;
    best = std::max(best, 1 + brute_max_matches(f, t, g + 1, used));
    used[r] = 0;
  }
  return best;
}

TEST(PaperProtocol, OptimalMatchCountEqualsBruteForceAndBooksBalance) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> pos(0.0, 60.0), size(8.0, 30.0);
  std::uniform_int_distribution<int> count(0, 6);
  EvalOptions o = paper_protocol();
  o.max_inside_fraction = 2.0;
  for (double t : {0.1, 0.3, 0.5}) {
    o.min_iou = t;
    for (int trial = 0; trial < 200; ++trial) {
      EvalFrame f;
      const int ng = count(rng), nr = count(rng);
      for (int i = 0; i < ng; ++i) f.ground_truth.push_back(gt(pos(rng), pos(rng), size(rng), size(rng)));
      for (int i = 0; i < nr; ++i) f.reported.push_back(rep(pos(rng), pos(rng), size(rng), size(rng)));
      const FrameEvaluation e = evaluate_frame(f, o);
      std::vector<char> used(f.reported.size(), 0);
      ASSERT_EQ(e.tp, brute_max_matches(f, t, 0, used)) << "t " << t << " trial " << trial;
      EXPECT_EQ(e.tp + e.fn, ng);
      EXPECT_EQ(e.tp + e.fp, nr);
    }
  }
}

TEST(PaperProtocol, DepthCallbackDecidesForGroundTruthWithoutDistance) {
  EvalFrame f;
  f.ground_truth = {gt(0, 0, 20, 20, std::nullopt), gt(100, 0, 20, 20, std::nullopt), gt(200, 0, 20, 20, std::nullopt)};
  const BoxDepthFn depth = [](const cv::Rect2d& b) -> std::optional<double> {
    if (b.x < 50) return 15.0;
    if (b.x < 150) return 25.0;
    return std::nullopt;
  };
  EvalOptions o = paper_protocol();
  FrameEvaluation e = evaluate_frame(f, o, depth);
  EXPECT_EQ(e.distances_from_callback, 2);
  EXPECT_EQ(e.gt_counted, (std::vector<char>{1, 0, 1}));
  EXPECT_EQ(e.fn, 2);
  o.count_unknown_distance = false;
  e = evaluate_frame(f, o, depth);
  EXPECT_EQ(e.gt_counted, (std::vector<char>{1, 0, 0}));
  e = evaluate_frame(f, o);  // no callback at all
  EXPECT_EQ(e.ground_truth_counted, 0);
}

TEST(PaperProtocol, SmallAndContainedBoxesAreFiltered) {
  EvalFrame f;
  f.ground_truth = {gt(0, 0, 4, 4), gt(100, 100, 40, 40)};                          // 16 px^2 < 25
  f.reported = {rep(100, 100, 40, 40), rep(105, 105, 20, 20), rep(300, 0, 4, 5)};  // inside; tiny
  const FrameEvaluation e = evaluate_frame(f, paper_protocol());
  EXPECT_EQ(e.ground_truth_ignored, 1);
  EXPECT_EQ(e.reported_dropped, 2);
  EXPECT_EQ(e.tp, 1);
  EXPECT_EQ(e.fp, 0);
  EXPECT_EQ(e.fn, 0);
}

TEST(SeaEdge, InterpolationFractionAndFullyBelow) {
  const std::vector<cv::Point2d> edge = {{100, 80}, {0, 80}, {50, 95}};  // unsorted on purpose
  EXPECT_DOUBLE_EQ(sea_edge_y(edge, 25), 87.5);
  EXPECT_DOUBLE_EQ(sea_edge_y(edge, -10), 80);
  EXPECT_DOUBLE_EQ(sea_edge_y(edge, 500), 80);
  // Ends of the span are below the edge (89 <= 92), the vertex at x = 50 (95) is not.
  EXPECT_FALSE(fully_below_sea_edge(edge, {30, 92, 40, 10}));
  EXPECT_TRUE(fully_below_sea_edge(edge, {30, 95, 40, 10}));
  const std::vector<cv::Point2d> flat = {{0, 5}, {100, 5}};
  EXPECT_NEAR(fraction_above_sea_edge(flat, {0, 0, 10, 10}), 0.5, 1e-12);
  EXPECT_NEAR(fraction_above_sea_edge(flat, {0, 10, 10, 10}), 0.0, 1e-12);
  EXPECT_NEAR(fraction_above_sea_edge(flat, {0, -20, 10, 10}), 1.0, 1e-12);
  // Edge rising from y = 0 to y = 10 across the box: the triangle above it is half the box.
  const std::vector<cv::Point2d> slope = {{0, 0}, {10, 10}};
  EXPECT_NEAR(fraction_above_sea_edge(slope, {0, 0, 10, 10}), 0.5, 1e-9);
  EXPECT_THROW(sea_edge_y({}, 0.0), std::invalid_argument);
}

TEST(Modd2Protocol, SeaEdgeRulesAndDuplicates) {
  EvalFrame f;
  f.sea_edge_px = {{0, 100}, {1000, 100}};
  f.ground_truth = {gt(0, 120, 40, 40, std::nullopt), gt(300, 90, 40, 40, std::nullopt)};  // 2nd straddles
  f.reported = {
      rep(0, 120, 40, 40),     // TP
      rep(8, 122, 40, 40),     // second report on the matched obstacle
      rep(600, 20, 40, 50),    // above the sea edge
      rep(300, 90, 40, 40),    // on the straddling (ignored) obstacle
      rep(800, 130, 30, 30),   // a real false positive
  };
  const FrameEvaluation e = evaluate_frame(f, modd2_protocol());
  EXPECT_EQ(e.tp, 1);
  EXPECT_EQ(e.fn, 0);
  EXPECT_EQ(e.fp, 1);
  EXPECT_EQ(e.false_positives, std::vector<int>{4});
  EXPECT_EQ(e.reported_ignored, 3);
  EXPECT_EQ(e.ground_truth_counted, 1);

  // The same frame under the paper's rules (containment filter off): the duplicate, the box above
  // the sea edge and the report on the straddling obstacle (counted now) change the books.
  EvalOptions paper = paper_protocol();
  paper.max_inside_fraction = 2.0;
  paper.count_unknown_distance = true;
  const FrameEvaluation p = evaluate_frame(f, paper);
  EXPECT_EQ(p.tp, 2);
  EXPECT_EQ(p.fp, 3);
  EXPECT_EQ(p.fn, 0);

  // The minimum overlap of 0.15 accepts what 0.5 rejects.
  EvalFrame g;
  g.ground_truth = {gt(0, 200, 40, 40)};
  g.reported = {rep(25, 200, 40, 40)};  // IoU 600 / 2600 = 0.23
  EXPECT_EQ(evaluate_frame(g, modd2_protocol()).tp, 1);
  EXPECT_EQ(evaluate_frame(g, paper_protocol()).tp, 0);
}

TEST(Modd2Protocol, NoSeaEdgeMeansNoSeaEdgeRules) {
  EvalFrame f;
  f.ground_truth = {gt(0, 0, 40, 40, std::nullopt)};
  f.reported = {rep(0, 0, 40, 40)};
  EXPECT_EQ(evaluate_frame(f, modd2_protocol()).tp, 1);
}

TEST(MedianDepth, HandComputed) {
  cv::Mat d = (cv::Mat_<float>(3, 4) << 1, 2, 3, 4,  //
               5, 0, std::nanf(""), 8,             //
               9, 10, 11, -1);
  EXPECT_DOUBLE_EQ(*median_depth_in_box(d, {0, 0, 4, 3}), 5.0);   // {1,2,3,4,5,8,9,10,11}
  EXPECT_DOUBLE_EQ(*median_depth_in_box(d, {0, 0, 2, 2}), 2.0);   // {1,2,5}
  EXPECT_DOUBLE_EQ(*median_depth_in_box(d, {2, 0, 2, 2}), 4.0);   // {3,4,8}
  EXPECT_DOUBLE_EQ(*median_depth_in_box(d, {0, 0, 4, 1}), 2.5);   // {1,2,3,4}
  EXPECT_DOUBLE_EQ(*median_depth_in_box(d, {-5, -5, 6, 6}), 1.0);  // clipped to the image
  EXPECT_FALSE(median_depth_in_box(d, {1, 1, 1, 1}).has_value());  // only a 0
  EXPECT_FALSE(median_depth_in_box(d, {50, 50, 3, 3}).has_value());
  EXPECT_THROW(median_depth_in_box(cv::Mat::ones(2, 2, CV_8U), {0, 0, 1, 1}), std::invalid_argument);
}

TEST(Protocol, AdaptersAndBadInput) {
  tracking::Track a, b, c;
  a.id = 1;
  a.state = tracking::TrackState::Tracked;
  a.box_px = {1, 2, 3, 4};
  b.id = 2;
  b.state = tracking::TrackState::Lost;
  c.id = 3;
  c.state = tracking::TrackState::Potential;
  EXPECT_EQ(reported_from_tracks({a, b, c}).size(), 1u);
  const auto with_lost = reported_from_tracks({a, b, c}, true);
  ASSERT_EQ(with_lost.size(), 2u);
  EXPECT_EQ(with_lost[0].track_id, 1);
  EXPECT_EQ(with_lost[0].box_px, a.box_px);
  tracking::Detection d;
  d.box_px = {5, 6, 7, 8};
  const auto raw = reported_from_detections({d});
  ASSERT_EQ(raw.size(), 1u);
  EXPECT_EQ(raw[0].track_id, -1);

  EvalFrame f;
  f.reported = {rep(0, 0, std::nan(""), 3)};
  EXPECT_THROW(evaluate_frame(f, paper_protocol()), std::invalid_argument);
  f.reported = {rep(0, 0, -2, 3)};
  EXPECT_THROW(evaluate_frame(f, paper_protocol()), std::invalid_argument);
  EvalOptions o;
  o.matcher = "best";
  EXPECT_THROW(evaluate_frame(EvalFrame{}, o), std::invalid_argument);
  o = EvalOptions{};
  o.min_iou = 0.0;
  EXPECT_THROW(evaluate_frame(EvalFrame{}, o), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::eval
