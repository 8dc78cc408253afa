// Sequence metrics (aFP, F-score, FN), aggregation, MOTA / IDSW / IDF1 and the Table 1 formatter,
// against hand-worked examples.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "eval/eval_fixtures.hpp"
#include "tidewatch/eval/metrics.hpp"

namespace tidewatch::eval {
namespace {

using testing::frame;
using testing::kA;
using testing::kB;
using testing::kC;

SequenceMetrics evaluate(const std::vector<EvalFrame>& frames, const std::string& name = "seq") {
  std::vector<FrameEvaluation> e;
  for (const EvalFrame& f : frames) e.push_back(evaluate_frame(f, paper_protocol()));
  return summarise_sequence(name, frames, e, paper_protocol().min_iou);
}

TEST(SequenceMetrics, HandComputedCounts) {
  // Frame 1: TP. Frame 2: FN + FP. Frame 3: TP + FP. Frame 4: nothing.
  const std::vector<EvalFrame> frames = {
      frame({{kA, 10.0, 1}}, {{kA, 5}}),
      frame({{kA, 10.0, 1}}, {{kB, 6}}),
      frame({{kA, 10.0, 1}}, {{kA, 5}, {kC, 7}}),
      frame({}, {}),
  };
  const SequenceMetrics s = evaluate(frames);
  EXPECT_EQ(s.frames, 4);
  EXPECT_EQ(s.tp, 2);
  EXPECT_EQ(s.fp, 2);
  EXPECT_EQ(s.fn, 1);
  EXPECT_EQ(s.ground_truth, 3);
  EXPECT_TRUE(s.has_obstacles);
  EXPECT_DOUBLE_EQ(s.afp, 0.5);
  EXPECT_DOUBLE_EQ(s.f_score, 4.0 / 7.0);  // 2*2 / (2*2 + 2 + 1)
}

TEST(SequenceMetrics, WithoutObstacles) {
  const SequenceMetrics quiet = evaluate({frame({}, {}), frame({}, {})});
  EXPECT_FALSE(quiet.has_obstacles);
  EXPECT_DOUBLE_EQ(quiet.afp, 0.0);
  EXPECT_DOUBLE_EQ(quiet.f_score, 1.0);
  EXPECT_FALSE(quiet.mot.mota.has_value());
  EXPECT_FALSE(quiet.mot.idf1.has_value());
  // Ground truth beyond 20 m only: still a sequence "without obstacles".
  const SequenceMetrics far = evaluate({frame({{kA, 35.0, 1}}, {{kB, 1}}), frame({}, {})});
  EXPECT_FALSE(far.has_obstacles);
  EXPECT_DOUBLE_EQ(far.afp, 0.5);
  EXPECT_DOUBLE_EQ(far.f_score, 0.0);
}

TEST(MotMetrics, HandWorkedIdentitySwitchesAndIdf1) {
  // GT 1 on A in all three frames. Track 10 covers it in frames 1 and 3, track 11 in frame 2;
  // frame 2 also has a false positive (track 12).
  //   CLEAR: TP 3, FN 0, FP 1, IDSW 2 (10 -> 11 -> 10) => MOTA = 1 - 3/3 = 0.
  //   IDF1: best identity pairing 1 <-> 10 shares 2 frames: IDTP 2, IDFN 1, IDFP 4 - 2 = 2
  //         => IDF1 = 4 / (4 + 2 + 1) = 4/7.
  const std::vector<EvalFrame> frames = {
      frame({{kA, 10.0, 1}}, {{kA, 10}}),
      frame({{kA, 10.0, 1}}, {{kA, 11}, {kC, 12}}),
      frame({{kA, 10.0, 1}}, {{kA, 10}}),
  };
  const SequenceMetrics s = evaluate(frames);
  EXPECT_EQ(s.mot.tp, 3);
  EXPECT_EQ(s.mot.fp, 1);
  EXPECT_EQ(s.mot.fn, 0);
  EXPECT_EQ(s.mot.id_switches, 2);
  ASSERT_TRUE(s.mot.mota.has_value());
  EXPECT_NEAR(*s.mot.mota, 0.0, 1e-12);
  EXPECT_EQ(s.mot.idtp, 2);
  EXPECT_EQ(s.mot.idfn, 1);
  EXPECT_EQ(s.mot.idfp, 2);
  ASSERT_TRUE(s.mot.idf1.has_value());
  EXPECT_NEAR(*s.mot.idf1, 4.0 / 7.0, 1e-12);
  EXPECT_NEAR(*s.mot.motp_iou, 1.0, 1e-12);
}

TEST(MotMetrics, HandWorkedCrossingSwap) {
  // GT 1 on A and GT 2 on B for 4 frames; tracks 7 and 8 swap objects after frame 2.
  //   IDSW 2 (both ground truths change track at frame 3); MOTA = 1 - 2/8 = 0.75.
  //   IDF1: each pairing shares 2 frames; best total 4 of 8 => IDF1 = 8 / (8 + 4 + 4) = 0.5.
  std::vector<EvalFrame> frames;
  for (int f = 0; f < 4; ++f) {
    const int on_a = f < 2 ? 7 : 8;
    const int on_b = f < 2 ? 8 : 7;
    frames.push_back(frame({{kA, 10.0, 1}, {kB, 10.0, 2}}, {{kA, on_a}, {kB, on_b}}));
  }
  const SequenceMetrics s = evaluate(frames);
  EXPECT_EQ(s.mot.id_switches, 2);
  EXPECT_NEAR(*s.mot.mota, 0.75, 1e-12);
  EXPECT_EQ(s.mot.idtp, 4);
  EXPECT_NEAR(*s.mot.idf1, 0.5, 1e-12);
}

TEST(MotMetrics, IdentityMatchingMaximisesSharedFramesNotPairs) {
  // GT 1 on A with track 3 for 10 frames; in frame 11 track 4 is on A and track 3 on B (GT 2).
  // Shared frames: (1,3) = 10, (1,4) = 1, (2,3) = 1. The best pairing is 1<->3 (IDTP 10); pairing
  // as many identities as possible (1<->4, 2<->3) would give only 2.
  std::vector<EvalFrame> frames;
  for (int f = 0; f < 10; ++f) frames.push_back(frame({{kA, 10.0, 1}}, {{kA, 3}}));
  frames.push_back(frame({{kA, 10.0, 1}, {kB, 10.0, 2}}, {{kA, 4}, {kB, 3}}));
  const SequenceMetrics s = evaluate(frames);
  EXPECT_EQ(s.mot.idtp, 10);
  EXPECT_EQ(s.mot.idfn, 2);
  EXPECT_EQ(s.mot.idfp, 2);
  EXPECT_NEAR(*s.mot.idf1, 20.0 / 24.0, 1e-12);
  EXPECT_EQ(s.mot.id_switches, 1);  // GT 1: 3 -> 4
  EXPECT_NEAR(*s.mot.mota, 1.0 - 1.0 / 12.0, 1e-12);
}

TEST(MotMetrics, RejectsMismatchedInput) {
  EXPECT_THROW(mot_metrics({EvalFrame{}}, {}, 0.5), std::invalid_argument);
  EvalFrame f = frame({{kA, 10.0, 1}}, {});
  FrameEvaluation e;  // empty flags: not this frame's evaluation
  EXPECT_THROW(mot_metrics({f}, {e}, 0.5), std::invalid_argument);
}

TEST(Aggregation, MeanAndSampleStd) {
  const MeanStd m = mean_std({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.std, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_EQ(m.count, 4);
  EXPECT_DOUBLE_EQ(mean_std({7.0}).std, 0.0);
  EXPECT_EQ(mean_std({}).count, 0);
}

TEST(Aggregation, SplitsSequencesByObstacles) {
  SequenceMetrics a, b, c;
  a.has_obstacles = true;
  a.afp = 0.2;
  a.f_score = 0.5;
  a.fn = 10;
  a.mot.mota = 0.4;
  b.has_obstacles = true;
  b.afp = 0.4;
  b.f_score = 0.7;
  b.fn = 30;
  c.has_obstacles = false;
  c.afp = 0.1;
  const Table1Summary t = summarise_table1({a, b, c});
  EXPECT_EQ(t.with_obstacles.sequences, 2);
  EXPECT_EQ(t.without_obstacles.sequences, 1);
  EXPECT_NEAR(t.with_obstacles.afp.mean, 0.3, 1e-12);
  EXPECT_NEAR(t.with_obstacles.afp.std, std::sqrt(0.02), 1e-12);
  EXPECT_NEAR(t.with_obstacles.f_score.mean, 0.6, 1e-12);
  EXPECT_NEAR(t.with_obstacles.fn.mean, 20.0, 1e-12);
  EXPECT_EQ(t.with_obstacles.mota.count, 1);
  EXPECT_NEAR(t.without_obstacles.afp.mean, 0.1, 1e-12);
}

TEST(Table1, MarkdownFormat) {
  Table1Row r;
  r.name = "detections";
  r.summary.with_obstacles.sequences = 2;
  r.summary.with_obstacles.afp = {0.65489, 0.71951, 2};
  r.summary.with_obstacles.f_score = {0.46951, 0.26862, 2};
  r.summary.with_obstacles.fn = {44.23529, 65.28164, 2};
  r.summary.without_obstacles.sequences = 1;
  r.summary.without_obstacles.afp = {0.31456, 0.0, 1};
  Table1Row empty;
  empty.name = "nothing";
  empty.summary.with_obstacles.sequences = 2;
  empty.summary.without_obstacles.sequences = 1;
  const std::string md = format_table1_markdown({r, empty});
  const std::string expected =
      "| method | aFP (with obstacles) | F-score (with obstacles) | FN (with obstacles) | aFP (without obstacles) |\n"
      "|---|---|---|---|---|\n"
      "| detections | 0.6549 ± 0.7195 | 0.4695 ± 0.2686 | 44.2353 ± 65.2816 | 0.3146 ± 0.0000 |\n"
      "| nothing | n/a | n/a | n/a | n/a |\n"
      "\n"
      "Sequences with obstacles: 2; without obstacles: 1. Mean ± sample standard deviation over sequences.\n";
  EXPECT_EQ(md, expected);
  Table1Format f;
  f.precision = 2;
  f.mot_columns = true;
  const std::string mot = format_table1_markdown({r}, f);
  EXPECT_NE(mot.find("| MOTA (with obstacles) | IDF1 (with obstacles) | IDSW (with obstacles) | HOTA (with obstacles) |"),
            std::string::npos);
  EXPECT_NE(mot.find("| detections | 0.65 ± 0.72 | 0.47 ± 0.27 | 44.24 ± 65.28 | n/a | n/a | n/a | n/a | 0.31 ± 0.00 |"),
            std::string::npos);
}

}  // namespace
}  // namespace tidewatch::eval
