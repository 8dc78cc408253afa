#include "tidewatch/underwater/result_json.hpp"

#include <cmath>

namespace tidewatch::underwater {
namespace {
// JSON has no NaN: a non-finite value is written as null (it never happens by construction; this
// keeps a bug from producing an unparseable file).
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double round3(double v) { return std::round(v * 1000.0) / 1000.0; }
}  // namespace

nlohmann::json to_json(const StageTimes& t) {
  return {{"resize", num(round3(t.resize_ms))},           {"dark_channel", num(round3(t.dark_channel_ms))},
          {"global_light", num(round3(t.global_light_ms))}, {"depth", num(round3(t.depth_ms))},
          {"filter", num(round3(t.filter_ms))},             {"segmentation", num(round3(t.segmentation_ms))},
          {"erosion", num(round3(t.erosion_ms))},           {"rois", num(round3(t.rois_ms))},
          {"escape", num(round3(t.escape_ms))},             {"control", num(round3(t.control_ms))},
          {"total", num(round3(t.total_ms))}};
}

nlohmann::json to_json(const ControlOutput& c, cv::Size size) {
  nlohmann::json j;
  j["source"] = to_string(c.source);
  j["valid"] = c.source == EscapeSource::kRoi;
  j["fallback"] = c.source != EscapeSource::kRoi;
  j["escape"] = {{"x_px", num(c.escape_px.x)},
                 {"y_px", num(c.escape_px.y)},
                 {"x_norm", num(size.width > 0 ? c.escape_px.x / size.width : 0.0)},
                 {"y_norm", num(size.height > 0 ? c.escape_px.y / size.height : 0.0)},
                 {"raw_x_px", num(c.raw_escape_px.x)},
                 {"raw_y_px", num(c.raw_escape_px.y)}};
  j["errors"] = {{"e_x", num(c.errors.e_x)}, {"e_y", num(c.errors.e_y)}, {"e_z", num(c.errors.e_z)}};
  j["setpoints"] = {{"u_s", num(c.setpoints.surge)}, {"u_y", num(c.setpoints.yaw)}, {"u_h", num(c.setpoints.heave)}};
  nlohmann::json thrust = nlohmann::json::array();
  for (double t : c.thrusters.thrust) thrust.push_back(num(t));
  j["thrust"] = thrust;
  j["pwm_us"] = c.thrusters.pwm_us;
  j["saturated"] = c.thrusters.saturated;
  return j;
}

nlohmann::json to_json(const UnderwaterFrameResult& r) {
  nlohmann::json j;
  j["index"] = r.index;
  j["time_s"] = num(r.time_s);
  j["processed"] = r.processed;
  if (!r.failure.empty()) j["failure"] = r.failure;
  j["A"] = {num(r.global_light.A[0]), num(r.global_light.A[1]), num(r.global_light.A[2])};  // B, G, R
  const cv::Size size = r.bgr.empty() ? cv::Size() : r.bgr.size();
  j.update(to_json(r.control, size));
  j["free_threshold_N"] = num(r.segmentation.threshold_N);
  j["contrast_N"] = num(r.segmentation.contrast_N);
  j["rois"] = r.rois.size();
  if (r.selected_roi >= 0) {
    const Roi& roi = r.rois[r.selected_roi];
    j["roi"] = {{"area_px", roi.area_px}, {"mean_depth", num(roi.mean_depth)}, {"rank", r.selected_roi}};
    j["ellipse"] = {{"cx", num(r.ellipse->center.x)}, {"cy", num(r.ellipse->center.y)},
                    {"width", num(r.ellipse->size.width)}, {"height", num(r.ellipse->size.height)},
                    {"angle_deg", num(r.ellipse->angle)}};
  } else {
    j["roi"] = nullptr;
  }
  j["times_ms"] = to_json(r.times);
  return j;
}

}  // namespace tidewatch::underwater
