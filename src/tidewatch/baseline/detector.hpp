#pragma once
// The superpixel baseline per frame ([12] as paper 000 describes it):
//   1. resize to the working size (and by slic.scale), BGR -> 8-bit CIE Lab
//   2. SLIC superpixels
//   3. mean Lab feature per superpixel
//   4. free if the SSD to the nearest water prototype is <= tau (the trained model) * classify.ssd_threshold_scale
//   5. free mask at the working size
//   6. escape point: centre of mass of the free region with a free safety circle; else the upward escape
// The result carries a method-independent AvoidanceFrame for steer() / the comparison.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "tidewatch/baseline/avoidance_frame.hpp"
#include "tidewatch/baseline/config.hpp"
#include "tidewatch/baseline/escape.hpp"
#include "tidewatch/baseline/superpixels.hpp"
#include "tidewatch/baseline/water_model.hpp"
#include "tidewatch/underwater/config.hpp"
#include "tidewatch/underwater/control.hpp"

namespace tidewatch::baseline {

struct SuperpixelFrameResult {
  int index = 0;                      ///< frame index given to SuperpixelPipeline::process
  double time_s = 0.0;                ///< its timestamp
  bool processed = true;              ///< false: the frame could not be used (control is neutral)
  std::string failure;                ///< why not processed
  AvoidanceFrame frame;               ///< free mask, escape point, per-stage times (working size)
  Superpixels superpixels;            ///< labels at the SLIC image size (slic.scale times the working size)
  cv::Mat labels_px;                  ///< CV_32S labels at the working size (nearest upsampling)
  std::vector<cv::Vec3d> features;    ///< (w_L L, a, b) mean per superpixel
  std::vector<double> nearest_ssd;    ///< SSD to the nearest prototype per superpixel
  std::vector<unsigned char> is_free; ///< 1 = free, 0 = obstacle, per superpixel
  EscapeSearch escape;                ///< regions and candidates of the escape search
  /// Escape point, errors, setpoints and thrusters (filled by SuperpixelPipeline; neutral from the detector).
  ControlOutput control;

  bool valid_escape() const { return control.source == EscapeSource::kRoi; }
};

class SuperpixelDetector {
 public:
  /// Validates the config and the model (throws ConfigError / ModelError). The features use the model's
  /// lightness_weight (the one it was trained with), not features.lightness_weight of the config.
  SuperpixelDetector(SuperpixelConfig config, WaterModel model);

  /// One frame, any size (resized to the working size). Throws std::invalid_argument for an empty or
  /// non-8-bit-BGR frame.
  SuperpixelFrameResult process(const cv::Mat& bgr) const;

  const SuperpixelConfig& config() const { return config_; }
  const WaterModel& model() const { return model_; }
  cv::Size working_size() const { return {config_.frame.width_px, config_.frame.height_px}; }
  double radius_px() const;  ///< r at the working width

 private:
  SuperpixelConfig config_;
  WaterModel model_;
};

/// The baseline with the main method's control: detector + underwater::EscapeController (the stable escape
/// average, Eq. 8-9, thruster mixing), stateful per stream like underwater::UnderwaterPipeline.
class SuperpixelPipeline {
 public:
  SuperpixelPipeline(SuperpixelConfig config, WaterModel model, const underwater::ControlOptions& control,
                     const ThrusterOptions& thrusters);

  /// One BGR 8-bit frame of any size. Never throws for bad image content: an empty or non-8-bit-BGR frame
  /// yields processed = false, the reason in `failure`, and neutral thrust.
  SuperpixelFrameResult process(const cv::Mat& bgr, int index = 0, double time_s = 0.0);

  void reset() { controller_.reset(); }
  const SuperpixelDetector& detector() const { return detector_; }

 private:
  SuperpixelDetector detector_;
  underwater::EscapeController controller_;
};

}  // namespace tidewatch::baseline
