#include "tidewatch/sim/maritime_score.hpp"

#include <algorithm>
#include <tuple>

namespace tidewatch::sim {

TruthStatus truth_status(const MaritimeObstacleTruth& o, const ScoreOptions& options) {
  if (o.distance_m > options.max_distance_m) return TruthStatus::kTooFar;
  const double size = options.size_rule == ScoreOptions::SizeRule::kHeightAboveWater ? o.size_m.y()
                                                                                     : std::max(o.size_m.x(), o.size_m.y());
  if (size <= options.min_size_m) return TruthStatus::kTooSmall;
  if (o.visible_fraction >= 0 && o.visible_fraction < options.min_visible_fraction) return TruthStatus::kOccluded;
  return TruthStatus::kCounts;
}

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

const cv::Rect2d& scored_box(const MaritimeObstacleTruth& o, const ScoreOptions& options) {
  if (options.truth_box == ScoreOptions::TruthBox::kVisible && !o.visible_box_px.empty()) return o.visible_box_px;
  return o.box_px;
}

FrameScore score_frame(const MaritimeFrameTruth& truth, const std::vector<cv::Rect2d>& detections,
                       const ScoreOptions& options) {
  FrameScore s;
  const std::size_t n_truth = truth.obstacles.size();
  s.obstacles.resize(n_truth);
  s.detection_match.assign(detections.size(), -1);
  for (std::size_t g = 0; g < n_truth; ++g) {
    s.obstacles[g].id = truth.obstacles[g].id;
    s.obstacles[g].status = truth_status(truth.obstacles[g], options);
  }
  // Greedy one-to-one assignment of (truth, detection) pairs with IoU >= min_iou (a detection matched to
  // an ignored obstacle is not an FP).
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t g = 0; g < n_truth; ++g) {
    for (std::size_t d = 0; d < detections.size(); ++d) {
      const cv::Rect2d& box = scored_box(truth.obstacles[g], options);
      const double v = box_iou(box, detections[d]);
      s.obstacles[g].best_iou = std::max(s.obstacles[g].best_iou, v);
      const cv::Rect2d& det = detections[d];
      if (det.area() > 0 && (box & det).area() >= options.ignore_cover * det.area()) {
        ++s.obstacles[g].fragments;
      }
      if (v >= options.min_iou) pairs.emplace_back(v, g, d);
    }
  }
  // Counting obstacles first, then ignored ones with the detections left; within each, best IoU first.
  std::stable_sort(pairs.begin(), pairs.end(), [&](const auto& a, const auto& b) {
    const bool ca = s.obstacles[std::get<1>(a)].status == TruthStatus::kCounts;
    const bool cb = s.obstacles[std::get<1>(b)].status == TruthStatus::kCounts;
    if (ca != cb) return ca;
    return std::get<0>(a) > std::get<0>(b);
  });
  std::vector<bool> used_g(n_truth, false), used_d(detections.size(), false);
  for (const auto& [v, g, d] : pairs) {
    if (used_g[g] || used_d[d]) continue;
    used_g[g] = used_d[d] = true;
    s.obstacles[g].matched = true;
    s.detection_match[d] = static_cast<int>(g);
  }
  for (std::size_t g = 0; g < n_truth; ++g) {
    if (s.obstacles[g].status != TruthStatus::kCounts) continue;
    if (s.obstacles[g].matched) {
      ++s.tp;
    } else {
      ++s.fn;
    }
  }
  for (std::size_t d = 0; d < detections.size(); ++d) {
    const int g = s.detection_match[d];
    if (g >= 0 && s.obstacles[static_cast<std::size_t>(g)].status == TruthStatus::kCounts) continue;
    bool on_ignored = g >= 0;
    for (std::size_t k = 0; k < n_truth && !on_ignored; ++k) {
      if (s.obstacles[k].status == TruthStatus::kCounts) continue;
      on_ignored = (truth.obstacles[k].box_px & detections[d]).area() >= options.ignore_cover * detections[d].area();
    }
    if (on_ignored) {
      s.detection_match[d] = -2;
      ++s.ignored_detections;
    } else {
      s.detection_match[d] = -1;
      ++s.fp;
      bool on_distractor = false;
      for (const auto& b : truth.distractor_boxes) on_distractor |= (b & detections[d]).area() > 0;
      s.fp_on_distractors += on_distractor ? 1 : 0;
    }
  }
  return s;
}

void ScoreTotals::add(const FrameScore& s) {
  tp += s.tp;
  fp += s.fp;
  fn += s.fn;
  ignored_detections += s.ignored_detections;
  fp_on_distractors += s.fp_on_distractors;
  ++frames;
}

}  // namespace tidewatch::sim
