#pragma once
// Frame-level evaluation of reported obstacle boxes against ground-truth boxes (paper 002, section 4),
// with the official MODD2 variant as an option.
//
// Paper protocol: reported boxes (tracked obstacles' cuboids projected into the image) are filtered
// (too small, or mostly inside a larger reported box), ground truth beyond the system's range (20 m)
// is ignored, and the rest is matched one to one with IoU >= 0.5.
// MODD2 official variant: minimum overlap 0.15, boxes under 25 px^2 dropped, reported boxes mostly
// above the annotated sea edge ignored, only ground truth fully below the sea edge counted, and a
// second reported box on an already matched obstacle is not a false positive.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tidewatch/core/params.hpp"
#include "tidewatch/tracking/detection.hpp"
#include "tidewatch/tracking/tracker.hpp"

namespace tidewatch::eval {

/// Intersection over union of two boxes; 0 when either has no area.
double box_iou(const cv::Rect2d& a, const cv::Rect2d& b);
/// Area of the intersection, px^2.
double intersection_area(const cv::Rect2d& a, const cv::Rect2d& b);

struct GroundTruthBox {
  cv::Rect2d box_px;
  std::optional<double> distance_m;  ///< synthetic ground truth carries it; MODD2 annotations do not
  int id = -1;                       ///< object identity for MOT metrics; -1 = unknown
  /// Not to be counted whatever the protocol (e.g. synthetic truth mostly hidden behind a nearer
  /// obstacle): neither a miss nor a match, and reports on it are not false positives.
  bool ignore = false;
};

struct ReportedBox {
  cv::Rect2d box_px;
  int track_id = -1;  ///< tracker id; -1 for raw detections (each counts as its own identity)
};

struct EvalFrame {
  std::vector<GroundTruthBox> ground_truth;
  std::vector<ReportedBox> reported;
  std::vector<cv::Point2d> sea_edge_px;  ///< annotated sea edge polyline (x, y), may be empty
};

/// Distance of a ground-truth box that carries none, e.g. the median stereo depth inside it
/// (median_depth_in_box). Return std::nullopt when it cannot be decided.
using BoxDepthFn = std::function<std::optional<double>(const cv::Rect2d& box_px)>;

struct EvalOptions {
  /// Minimum IoU of a match, (0, 1]. Paper 0.5; MODD2 official 0.15.
  double min_iou = 0.5;
  /// "optimal": most matches, then largest total IoU (Hungarian on 1 - IoU); "greedy": pairs by
  /// decreasing IoU.
  std::string matcher = "optimal";
  /// m: ground truth farther than this is ignored (system range; paper 20 m). <= 0 disables.
  double max_distance_m = 20.0;
  /// Ground truth with no distance and no answer from the depth callback: counted (true) or ignored.
  bool count_unknown_distance = true;
  /// px^2: boxes (ground truth and reported) with a smaller area are dropped. Paper: "too small
  /// boxes were filtered" (no value given); MODD2: 25.
  double min_box_area_px2 = 25.0;
  /// A reported box is dropped when at least this fraction of its area lies inside a larger kept
  /// reported box (paper: "overlapping boxes were filtered", no value given). > 1 disables.
  double max_inside_fraction = 0.8;
  /// MODD2: ignore reported boxes with more than `above_sea_edge_fraction` of their area above the
  /// sea edge, and count only ground truth lying fully below it (needs EvalFrame::sea_edge_px).
  bool sea_edge_rules = false;
  double above_sea_edge_fraction = 0.5;
  /// MODD2: an unmatched reported box overlapping (>= min_iou) an already matched obstacle is
  /// ignored instead of counted as a false positive.
  bool duplicate_not_false_positive = false;
  /// An unmatched reported box overlapping (>= min_iou) an ignored ground-truth box is ignored too.
  bool ignored_ground_truth_absorbs = true;

  void describe(ParamList& list);
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Presets: the paper's protocol (defaults above) and the official MODD2 one.
EvalOptions paper_protocol();
EvalOptions modd2_protocol();

struct FrameEvaluation {
  int tp = 0;
  int fp = 0;
  int fn = 0;
  int ground_truth_counted = 0;
  int ground_truth_ignored = 0;        ///< too far, too small, not below the sea edge
  int reported_dropped = 0;            ///< too small or inside a larger reported box
  int reported_ignored = 0;            ///< above the sea edge, duplicate, or on ignored ground truth
  int distances_from_callback = 0;     ///< ground-truth distances decided by the depth callback
  std::vector<int> match_gt;           ///< per match: index into EvalFrame::ground_truth
  std::vector<int> match_reported;     ///< per match: index into EvalFrame::reported
  std::vector<double> match_iou;
  std::vector<int> false_positives;    ///< indices into EvalFrame::reported
  std::vector<int> false_negatives;    ///< indices into EvalFrame::ground_truth
  std::vector<char> gt_counted;        ///< per ground-truth box: takes part (1) or ignored (0)
  std::vector<char> reported_counted;  ///< per reported box: TP or FP (1), dropped or ignored (0)
};

/// Throws std::invalid_argument for invalid options or boxes with NaN / negative size.
FrameEvaluation evaluate_frame(const EvalFrame& frame, const EvalOptions& options, const BoxDepthFn& depth = {});

/// Sea-edge height at column x: piecewise-linear through the polyline (sorted by x), constant
/// beyond its ends. Throws std::invalid_argument for an empty polyline.
double sea_edge_y(const std::vector<cv::Point2d>& sea_edge_px, double x);
/// Fraction of the box area above the sea edge (smaller y), sampled per pixel column.
double fraction_above_sea_edge(const std::vector<cv::Point2d>& sea_edge_px, const cv::Rect2d& box_px);
/// True when the whole box lies on or below the sea edge.
bool fully_below_sea_edge(const std::vector<cv::Point2d>& sea_edge_px, const cv::Rect2d& box_px);

/// Median of the finite, positive values of a CV_32F depth map (metres) inside the box; nullopt
/// when there are none. Even counts give the mean of the two middle values.
std::optional<double> median_depth_in_box(const cv::Mat& depth_m, const cv::Rect2d& box_px);

/// Adapters: what the tracker reports (tracks in state Tracked, optionally also Lost ones with
/// their last box) and raw detections (no ids).
std::vector<ReportedBox> reported_from_tracks(const std::vector<tracking::Track>& tracks, bool include_lost = false);
std::vector<ReportedBox> reported_from_detections(const std::vector<tracking::Detection>& detections);

}  // namespace tidewatch::eval
