#pragma once
// The two monocular methods behind one interface for `avoid --method` and `compare`: the UDCP pipeline
// (paper 000) and the superpixel baseline ([12]). Both end in the same EscapeController and thrusters.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <memory>
#include <string>

#include "tidewatch/baseline/avoidance_frame.hpp"
#include "tidewatch/baseline/config.hpp"
#include "tidewatch/baseline/water_model.hpp"
#include "tidewatch/underwater/config.hpp"
#include "tidewatch/underwater/control.hpp"

namespace tidewatch::cli {

struct MethodResult {
  bool processed = false;
  baseline::AvoidanceFrame frame;       ///< free mask at the working size, escape, stage times (for scoring)
  ControlOutput control;    ///< what is sent to the thrusters
  double total_ms = 0.0;
  nlohmann::json json;                  ///< one line of frames.jsonl
  cv::Mat view;                         ///< annotated picture (when asked)
  cv::Mat depth;                        ///< relative depth D at the analysis grid (UDCP only)
};

class AvoidMethod {
 public:
  virtual ~AvoidMethod() = default;
  virtual std::string name() const = 0;
  virtual MethodResult process(const cv::Mat& bgr, int index, double time_s, bool want_view) = 0;
  /// Forget the previous escape point (independent photographs instead of a stream).
  virtual void reset() = 0;
};

std::unique_ptr<AvoidMethod> make_udcp_method(const underwater::UnderwaterConfig& config);
std::unique_ptr<AvoidMethod> make_superpixel_method(const baseline::SuperpixelConfig& config, baseline::WaterModel model,
                                                    const underwater::UnderwaterConfig& control);

}  // namespace tidewatch::cli
