#include "tidewatch/eval/modd2_truth.hpp"

namespace tidewatch::eval {

EvalFrame eval_frame_from_modd2(const io::Modd2Annotation& annotation) {
  EvalFrame f;
  for (const cv::Rect2d& b : annotation.obstacles_px) f.ground_truth.push_back(GroundTruthBox{b, std::nullopt, -1});
  f.sea_edge_px = annotation.sea_edge_px;
  return f;
}

}  // namespace tidewatch::eval
