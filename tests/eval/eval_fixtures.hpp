#pragma once
// Shared by the evaluation tests: three separated boxes and a frame builder.
#include <opencv2/core.hpp>

#include <utility>
#include <vector>

#include "tidewatch/eval/metrics.hpp"

namespace tidewatch::eval::testing {

inline const cv::Rect2d kA(0, 100, 40, 40);
inline const cv::Rect2d kB(200, 100, 40, 40);
inline const cv::Rect2d kC(400, 100, 40, 40);

inline EvalFrame frame(std::vector<GroundTruthBox> g, std::vector<ReportedBox> r) {
  EvalFrame f;
  f.ground_truth = std::move(g);
  f.reported = std::move(r);
  return f;
}

}  // namespace tidewatch::eval::testing
