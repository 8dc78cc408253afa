#pragma once
// Per-frame detection scoring against the synthetic maritime ground truth (paper 002 section 4):
// image boxes matched one to one to ground-truth boxes with IoU >= min_iou (greedy, highest IoU first,
// the obstacles that count before the ignored ones).
//
// Which ground-truth obstacles count ("care"): distance_m <= max_distance_m (the stereo range, 20 m),
// larger than min_size_m (max of the across / up extents, or with SizeRule::kHeightAboveWater the height
// above the water; the paper's 20 cm), and not mostly hidden
// behind a nearer obstacle (visible_fraction >= min_visible_fraction; the renderer's box is the whole
// silhouette's, occluded or not). The others are "ignored": a detection matching one with IoU >= min_iou,
// or lying mostly (>= ignore_cover of its area) inside an ignored box, is neither a true nor a false
// positive. F = 2 TP / (2 TP + FP + FN); aFP = FP per frame.
//
// The box a detection is matched against is by default the whole silhouette's (box_px: a partly hidden
// obstacle's hidden part included, which the detector reaches by drawing boxes down to the water line,
// box_projection.hpp). TruthBox::kVisible takes instead the box of the pixels where the obstacle is the
// nearest surface (visible_box_px, where the renderer computed it), the part an annotator who boxes only
// what is seen would draw. The ignore test always uses box_px.
#include <opencv2/core.hpp>

#include <vector>

#include "tidewatch/sim/maritime_truth.hpp"

namespace tidewatch::sim {

struct ScoreOptions {
  double min_iou = 0.5;               ///< paper 002, 4.1: overlap as intersection over union, 0.5
  double max_distance_m = 20.0;       ///< obstacles farther away are ignored (the cloud's range)
  double min_size_m = 0.2;            ///< obstacles not larger than this are ignored (paper: 20 cm)
  /// What "larger than min_size_m" measures: kLargestExtent = the larger of the across / up extents of
  /// the part above the water (default); kHeightAboveWater = its up extent only -- the paper's sense of
  /// epsilon = 20 cm, "bounded by ... the smallest obstacle size that we still wish to detect": an object
  /// that does not rise more than epsilon above the water has no points above the surface.
  enum class SizeRule { kLargestExtent, kHeightAboveWater } size_rule = SizeRule::kLargestExtent;
  double min_visible_fraction = 0.5;  ///< obstacles more hidden by nearer ones are ignored
  /// The truth box matched by IoU: kSilhouette = box_px; kVisible = visible_box_px where known, else box_px.
  enum class TruthBox { kSilhouette, kVisible } truth_box = TruthBox::kSilhouette;
  double ignore_cover = 0.5;          ///< a detection this much inside an ignored box is not an FP
};

/// Why a ground-truth obstacle does not count (kCounts: it does).
enum class TruthStatus { kCounts, kTooFar, kTooSmall, kOccluded };

struct ObstacleScore {
  int id = 0;
  TruthStatus status = TruthStatus::kCounts;
  bool matched = false;      ///< a detection was assigned to it (IoU >= min_iou)
  double best_iou = 0.0;     ///< best IoU with any detection
  int fragments = 0;         ///< detections lying mostly (>= ignore_cover) inside its box
};

struct FrameScore {
  int tp = 0, fp = 0, fn = 0;
  int ignored_detections = 0;               ///< detections on ignored obstacles
  int fp_on_distractors = 0;                ///< FPs overlapping a reflection / glint box (diagnostic)
  std::vector<ObstacleScore> obstacles;     ///< parallel to truth.obstacles
  std::vector<int> detection_match;         ///< per detection: truth index matched, -1 FP, -2 ignored
};

TruthStatus truth_status(const MaritimeObstacleTruth& o, const ScoreOptions& options);

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b);

/// The box of `o` detections are matched against under options.truth_box (header comment).
const cv::Rect2d& scored_box(const MaritimeObstacleTruth& o, const ScoreOptions& options);

FrameScore score_frame(const MaritimeFrameTruth& truth, const std::vector<cv::Rect2d>& detections,
                       const ScoreOptions& options = {});

/// Sums over frames.
struct ScoreTotals {
  long tp = 0, fp = 0, fn = 0, frames = 0, ignored_detections = 0, fp_on_distractors = 0;
  void add(const FrameScore& s);
  double f_score() const { return 2.0 * tp / static_cast<double>(std::max(1L, 2 * tp + fp + fn)); }
  double afp() const { return static_cast<double>(fp) / static_cast<double>(std::max(1L, frames)); }
  double recall() const { return static_cast<double>(tp) / static_cast<double>(std::max(1L, tp + fn)); }
};

}  // namespace tidewatch::sim
