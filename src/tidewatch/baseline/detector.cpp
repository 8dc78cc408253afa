#include "tidewatch/baseline/detector.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <stdexcept>

#include "tidewatch/baseline/training.hpp"

namespace tidewatch::baseline {
namespace {

class StageClock {
 public:
  explicit StageClock(std::vector<StageTime>& times) : times_(times), last_(std::chrono::steady_clock::now()) {}
  void lap(const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    times_.push_back({stage, std::chrono::duration<double, std::milli>(now - last_).count()});
    last_ = now;
  }

 private:
  std::vector<StageTime>& times_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace

SuperpixelDetector::SuperpixelDetector(SuperpixelConfig config, WaterModel model)
    : config_(std::move(config)), model_(std::move(model)) {
  ParamList list = describe(config_);
  list.validate();
  config_.validate();
  model_.validate("superpixel water model");
}

double SuperpixelDetector::radius_px() const { return scaled_radius_px(config_, config_.frame.width_px); }

SuperpixelFrameResult SuperpixelDetector::process(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("superpixel baseline: expected a non-empty 8-bit BGR frame");
  }
  SuperpixelFrameResult out;
  AvoidanceFrame& frame = out.frame;
  frame.size = working_size();
  frame.radius_px = radius_px();
  StageClock clock(frame.times);

  // 1. Working size (and the SLIC image), 8-bit CIE Lab.
  const cv::Mat small = slic_image_bgr(bgr, config_);
  const cv::Mat lab = to_lab8(small);
  clock.lap("resize_lab");

  // 2. SLIC superpixels.
  out.superpixels = segment_superpixels(lab, config_.slic);
  clock.lap("slic");

  // 3-4. Mean colour per superpixel, nearest water prototype, threshold.
  out.features = superpixel_features(out.superpixels, lab, model_.lightness_weight);
  out.nearest_ssd.resize(out.features.size());
  out.is_free.resize(out.features.size());
  const double tau = model_.ssd_threshold * config_.classify.ssd_threshold_scale;
  for (std::size_t k = 0; k < out.features.size(); ++k) {
    out.nearest_ssd[k] = model_.nearest_ssd(out.features[k]);
    out.is_free[k] = out.nearest_ssd[k] <= tau ? 1 : 0;
  }
  clock.lap("classify");

  // 5. Free mask and labels at the working size.
  const cv::Mat small_free = paint_superpixels(out.superpixels, out.is_free);
  if (small.size() == frame.size) {
    frame.free_mask = small_free;
    out.labels_px = out.superpixels.labels;
  } else {
    cv::resize(small_free, frame.free_mask, frame.size, 0, 0, cv::INTER_NEAREST);
    cv::resize(out.superpixels.labels, out.labels_px, frame.size, 0, 0, cv::INTER_NEAREST);
  }
  clock.lap("free_mask");

  // 6. Centre of mass of the free region, safety circle; else the upward escape (steer()).
  out.escape = find_escape(frame.free_mask, config_.escape, frame.radius_px);
  frame.escape_found = out.escape.found;
  frame.escape_px = out.escape.escape_px;
  frame.candidates_tried = out.escape.candidates_tried;
  frame.surge_error = out.escape.found ? config_.escape.surge_error : 0.0;
  clock.lap("escape");
  return out;
}

SuperpixelPipeline::SuperpixelPipeline(SuperpixelConfig config, WaterModel model,
                                       const underwater::ControlOptions& control,
                                       const ThrusterOptions& thrusters)
    : detector_(std::move(config), std::move(model)), controller_(control, thrusters) {}

SuperpixelFrameResult SuperpixelPipeline::process(const cv::Mat& bgr, int index, double time_s) {
  SuperpixelFrameResult out;
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    out.processed = false;
    out.failure = bgr.empty() ? "empty frame" : "not an 8-bit 3-channel BGR frame";
    out.control = controller_.neutral();
  } else {
    out = detector_.process(bgr);
    const auto start = std::chrono::steady_clock::now();
    out.control = steer(controller_, out.frame);
    out.frame.times.push_back(
        {"control", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count()});
  }
  out.index = index;
  out.time_s = time_s;
  return out;
}

}  // namespace tidewatch::baseline
