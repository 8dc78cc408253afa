#include "methods.hpp"

#include <opencv2/imgproc.hpp>

#include "tidewatch/baseline/detector.hpp"
#include "tidewatch/baseline/draw.hpp"
#include "tidewatch/underwater/pipeline.hpp"
#include "tidewatch/underwater/result_json.hpp"
#include "tidewatch/viz/underwater_view.hpp"

namespace tidewatch::cli {
namespace {

class UdcpMethod : public AvoidMethod {
 public:
  explicit UdcpMethod(const underwater::UnderwaterConfig& c) : pipeline_(c) {}
  std::string name() const override { return "udcp"; }
  void reset() override { pipeline_.reset(); }
  MethodResult process(const cv::Mat& bgr, int index, double time_s, bool want_view) override {
    pipeline_.process(bgr, r_, index, time_s);
    MethodResult m;
    m.processed = r_.processed;
    m.control = r_.control;
    m.total_ms = r_.times.total_ms;
    m.json = underwater::to_json(r_);
    m.json["method"] = name();
    m.depth = r_.depth;
    if (r_.processed) {
      m.frame.size = r_.bgr.size();
      if (r_.free_mask.size() == m.frame.size) {
        m.frame.free_mask = r_.free_mask.clone();
      } else {
        cv::resize(r_.free_mask, m.frame.free_mask, m.frame.size, 0, 0, cv::INTER_NEAREST);
      }
      m.frame.escape_found = r_.valid_escape();
      m.frame.escape_px = r_.control.escape_px;
      m.frame.radius_px = r_.sizes.radius_px;
      m.frame.surge_error = r_.control.errors.e_x;
      m.frame.candidates_tried = static_cast<int>(r_.attempts.size());
    }
    if (want_view) m.view = viz::render_underwater_view(r_, {"UDCP", true});
    return m;
  }

 private:
  underwater::UnderwaterPipeline pipeline_;
  underwater::UnderwaterFrameResult r_;
};

class SuperpixelMethod : public AvoidMethod {
 public:
  SuperpixelMethod(const baseline::SuperpixelConfig& c, baseline::WaterModel model, const underwater::UnderwaterConfig& u)
      : pipeline_(c, std::move(model), u.control, u.thrusters) {}
  std::string name() const override { return "superpixel"; }
  void reset() override { pipeline_.reset(); }
  MethodResult process(const cv::Mat& bgr, int index, double time_s, bool want_view) override {
    const auto r = pipeline_.process(bgr, index, time_s);
    MethodResult m;
    m.processed = r.processed;
    m.frame = r.frame;
    m.control = r.control;
    m.total_ms = r.frame.total_ms();
    m.json = {{"index", index}, {"time_s", time_s}, {"method", name()}, {"processed", r.processed}};
    if (!r.failure.empty()) m.json["failure"] = r.failure;
    m.json.update(underwater::to_json(r.control, r.frame.size));
    m.json["superpixels"] = r.is_free.size();
    nlohmann::json times;
    for (const auto& t : r.frame.times) times[t.stage] = t.ms;
    times["total"] = m.total_ms;
    m.json["times_ms"] = times;
    if (want_view) {
      cv::Mat input;
      cv::resize(bgr, input, pipeline_.detector().working_size(), 0, 0, cv::INTER_AREA);
      cv::Mat drawn = r.processed ? baseline::draw_superpixel_result(input, r) : input.clone();
      viz::draw_control_overlay(drawn, r.control, r.frame.radius_px, cv::Rect(0, 0, drawn.cols, drawn.rows));
      cv::putText(drawn, "superpixel [12]  " + std::string(to_string(r.control.source)), {8, 18},
                  cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      m.view = drawn;
    }
    return m;
  }

 private:
  baseline::SuperpixelPipeline pipeline_;
};

}  // namespace

std::unique_ptr<AvoidMethod> make_udcp_method(const underwater::UnderwaterConfig& config) {
  return std::make_unique<UdcpMethod>(config);
}

std::unique_ptr<AvoidMethod> make_superpixel_method(const baseline::SuperpixelConfig& config, baseline::WaterModel model,
                                                    const underwater::UnderwaterConfig& control) {
  return std::make_unique<SuperpixelMethod>(config, std::move(model), control);
}

}  // namespace tidewatch::cli
