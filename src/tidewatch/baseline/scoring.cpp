#include "tidewatch/baseline/scoring.hpp"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

#include "tidewatch/baseline/escape.hpp"

namespace tidewatch::baseline {

FrameScore score_frame(const AvoidanceFrame& frame, const cv::Mat& truth_free) {
  if (truth_free.empty() || truth_free.type() != CV_8U) {
    throw std::invalid_argument("score_frame: expected a non-empty CV_8U ground-truth mask");
  }
  if (frame.free_mask.empty() || frame.free_mask.size() != frame.size || frame.free_mask.type() != CV_8U) {
    throw std::invalid_argument("score_frame: the frame has no CV_8U free mask of its size");
  }
  cv::Mat truth = truth_free;
  if (truth.size() != frame.size) cv::resize(truth_free, truth, frame.size, 0, 0, cv::INTER_NEAREST);
  long tp = 0, fn = 0, fp = 0, tn = 0;
  for (int y = 0; y < truth.rows; ++y) {
    const unsigned char* t = truth.ptr<unsigned char>(y);
    const unsigned char* s = frame.free_mask.ptr<unsigned char>(y);
    for (int x = 0; x < truth.cols; ++x) {
      const bool free = t[x] >= 128;
      const bool said = s[x] >= 128;
      if (free) {
        (said ? tp : fn) += 1;
      } else {
        (said ? fp : tn) += 1;
      }
    }
  }
  const double n = static_cast<double>(truth.total());
  FrameScore score;
  score.escape_found = frame.escape_found;
  score.safe_escape = frame.escape_found && circle_in_free(truth, frame.escape_px, frame.radius_px);
  score.free_share_truth = static_cast<double>(tp + fn) / n;
  score.free_share_said = static_cast<double>(tp + fp) / n;
  score.free_recall = tp + fn > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 1.0;
  score.obstacle_recall = tn + fp > 0 ? static_cast<double>(tn) / static_cast<double>(tn + fp) : 1.0;
  score.balanced_accuracy = 0.5 * (score.free_recall + score.obstacle_recall);
  return score;
}

}  // namespace tidewatch::baseline
