// HOTA (Luiten et al. 2020) on small hand-worked sequences; every expected value is worked out in the
// comments from the definitions: DetA = TP / (TP + FN + FP), AssA = mean over TPs of
// |TPA| / (|TPA| + |FNA| + |FPA|), HOTA_alpha = sqrt(DetA AssA), averaged over alpha = 0.05 ... 0.95.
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
const cv::Rect2d kHalfA(0, 100, 40, 20);  // IoU with kA exactly 0.5

HotaMetrics hota(const std::vector<EvalFrame>& frames) {
  std::vector<FrameEvaluation> e;
  for (const EvalFrame& f : frames) e.push_back(evaluate_frame(f, paper_protocol()));
  return hota_metrics(frames, e);
}

TEST(Hota, PerfectTrackingIsOne) {
  const auto h = hota({frame({{kA, 10.0, 1}}, {{kA, 10}}), frame({{kA, 10.0, 1}}, {{kA, 10}}),
                       frame({{kA, 10.0, 1}, {kB, 10.0, 2}}, {{kA, 10}, {kB, 20}})});
  ASSERT_TRUE(h.hota.has_value());
  EXPECT_NEAR(*h.hota, 1.0, 1e-12);
  EXPECT_NEAR(h.det_a, 1.0, 1e-12);
  EXPECT_NEAR(h.ass_a, 1.0, 1e-12);
  EXPECT_NEAR(h.loc_a, 1.0, 1e-12);
}

TEST(Hota, IdentitySwitchHalvesAssociation) {
  // GT 1 for 4 frames: track 10 in frames 0-1, track 11 in frames 2-3. Every alpha: TP 4, DetA 1;
  // |TPA| = 2 for both pairs, |FNA| = 2 (the other half of GT 1), |FPA| = 0: A = 2 / 4 = 0.5 each,
  // AssA = 0.5, HOTA = sqrt(0.5).
  const auto h = hota({frame({{kA, 10.0, 1}}, {{kA, 10}}), frame({{kA, 10.0, 1}}, {{kA, 10}}),
                       frame({{kA, 10.0, 1}}, {{kA, 11}}), frame({{kA, 10.0, 1}}, {{kA, 11}})});
  ASSERT_TRUE(h.hota.has_value());
  EXPECT_NEAR(h.det_a, 1.0, 1e-12);
  EXPECT_NEAR(h.ass_a, 0.5, 1e-12);
  EXPECT_NEAR(*h.hota, std::sqrt(0.5), 1e-12);
}

TEST(Hota, LocalisationThresholds) {
  // IoU exactly 0.5 in every frame with the right identity: matched for alpha = 0.05 ... 0.50 (10 of
  // the 19 thresholds, HOTA_alpha = 1), unmatched above (DetA 0, HOTA_alpha = 0): HOTA = 10 / 19.
  const auto h = hota({frame({{kA, 10.0, 1}}, {{kHalfA, 10}}), frame({{kA, 10.0, 1}}, {{kHalfA, 10}})});
  ASSERT_TRUE(h.hota.has_value());
  EXPECT_NEAR(*h.hota, 10.0 / 19.0, 1e-12);
  EXPECT_NEAR(h.hota_at[9], 1.0, 1e-12);   // alpha = 0.50
  EXPECT_NEAR(h.hota_at[10], 0.0, 1e-12);  // alpha = 0.55
  EXPECT_NEAR(h.det_a, 10.0 / 19.0, 1e-12);
  EXPECT_NEAR(h.loc_a, 0.5, 1e-12);
}

TEST(Hota, FalsePositiveLowersDetection) {
  // GT 1 tracked by 10 in two frames, plus a false report (track 12) in frame 0: TP 2, FP 1, FN 0 ->
  // DetA = 2/3; the pair (1, 10): |TPA| 2, |FNA| 0, |FPA| 0 -> AssA 1. HOTA = sqrt(2/3).
  const auto h = hota({frame({{kA, 10.0, 1}}, {{kA, 10}, {kC, 12}}), frame({{kA, 10.0, 1}}, {{kA, 10}})});
  ASSERT_TRUE(h.hota.has_value());
  EXPECT_NEAR(h.det_a, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(h.ass_a, 1.0, 1e-12);
  EXPECT_NEAR(*h.hota, std::sqrt(2.0 / 3.0), 1e-12);
}

TEST(Hota, RawDetectionsHaveNoAssociation) {
  // Reports without ids are identities of one box each: 3 frames of GT 1, each matched by a new
  // identity: |TPA| 1, |FNA| 2, |FPA| 0 -> A = 1/3 for each TP, AssA 1/3, DetA 1, HOTA = sqrt(1/3).
  const auto h = hota({frame({{kA, 10.0, 1}}, {{kA, -1}}), frame({{kA, 10.0, 1}}, {{kA, -1}}),
                       frame({{kA, 10.0, 1}}, {{kA, -1}})});
  ASSERT_TRUE(h.hota.has_value());
  EXPECT_NEAR(h.ass_a, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(*h.hota, std::sqrt(1.0 / 3.0), 1e-12);
}

TEST(Hota, IgnoredBoxesDoNotCount) {
  // GT beyond 20 m is ignored by the paper protocol, and so is the report on it: nothing is left.
  const auto far = hota({frame({{kA, 35.0, 1}}, {{kA, 10}})});
  EXPECT_FALSE(far.hota.has_value());
  // Only misses: DetA 0, HOTA 0.
  const auto missed = hota({frame({{kA, 10.0, 1}}, {})});
  ASSERT_TRUE(missed.hota.has_value());
  EXPECT_NEAR(*missed.hota, 0.0, 1e-12);
}

TEST(Hota, RejectsMismatchedInput) {
  const std::vector<EvalFrame> frames = {frame({{kA, 10.0, 1}}, {{kA, 10}})};
  EXPECT_THROW(hota_metrics(frames, {}), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::eval
