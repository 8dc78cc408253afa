#include "tidewatch/viz/underwater_view.hpp"

#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace tidewatch::viz {
namespace {
const cv::Scalar kBlue(255, 80, 0), kGreen(0, 200, 0), kCyan(255, 255, 0), kYellow(0, 230, 255), kRed(0, 0, 255),
    kWhite(255, 255, 255);

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kWhite, 1, cv::LINE_AA);
}
}  // namespace

void draw_control_overlay(cv::Mat& canvas, const ControlOutput& control, double radius_px, cv::Rect panel) {
  const cv::Point offset = panel.tl();
  const cv::Point2d p = control.escape_px + cv::Point2d(offset);
  const int r = std::max(2, static_cast<int>(radius_px));
  if (control.source == EscapeSource::kRoi) {
    cv::circle(canvas, p, r, kYellow, 2, cv::LINE_AA);
    cv::drawMarker(canvas, p, kYellow, cv::MARKER_CROSS, 10, 2);
  } else if (control.source == EscapeSource::kUpwardFallback) {
    cv::arrowedLine(canvas, cv::Point(offset.x + panel.width / 2, offset.y + 60),
                    cv::Point(offset.x + panel.width / 2, offset.y + 10), kRed, 3, cv::LINE_AA, 0, 0.3);
  }
  // Thruster bars, bottom right: one per thruster, up = forward.
  const int n = static_cast<int>(control.thrusters.thrust.size());
  const int bw = 14, gap = 20, bh = 50;
  const int x0 = offset.x + panel.width - (n * (bw + gap)) - 10;
  const int base = offset.y + panel.height - 15 - bh;
  for (int i = 0; i < n; ++i) {
    const double t = control.thrusters.thrust[i];
    const int x = x0 + i * (bw + gap);
    cv::rectangle(canvas, cv::Rect(x, base - bh, bw, 2 * bh), cv::Scalar(40, 40, 40), -1);
    const int len = static_cast<int>(t * bh);
    cv::rectangle(canvas, cv::Rect(x, len >= 0 ? base - len : base, bw, std::abs(len) + 1), t >= 0 ? kGreen : kRed, -1);
    if (i < static_cast<int>(control.thrusters.pwm_us.size())) {
      label(canvas, std::to_string(control.thrusters.pwm_us[i]), cv::Point(x - 8, base + bh + 12), 0.33);
    }
  }
}

cv::Mat render_underwater_view(const underwater::UnderwaterFrameResult& r, const UnderwaterViewOptions& options) {
  const cv::Size s = r.bgr.empty() ? cv::Size(640, 360) : r.bgr.size();
  cv::Mat canvas(s.height, 2 * s.width, CV_8UC3, cv::Scalar(0, 0, 0));
  if (!r.bgr.empty()) r.bgr.copyTo(canvas(cv::Rect(0, 0, s.width, s.height)));
  cv::Mat right = canvas(cv::Rect(s.width, 0, s.width, s.height));
  if (!r.depth.empty()) {
    // Depth as grey (far = bright, as in the paper's figures), free space tinted, RoIs coloured.
    cv::Mat grey, labels = r.roi_labels;
    r.depth.convertTo(grey, CV_8U, 255.0 / std::max(1e-6, -std::log(0.1)));
    if (grey.size() != s) {  // analysis_step > 1: the depth and labels are at the coarse grid
      cv::resize(grey, grey, s, 0, 0, cv::INTER_LINEAR);
      cv::resize(r.roi_labels, labels, s, 0, 0, cv::INTER_NEAREST);
    }
    cv::cvtColor(grey, right, cv::COLOR_GRAY2BGR);
    for (std::size_t i = 0; i < r.rois.size(); ++i) {
      const bool selected = static_cast<int>(i) == r.selected_roi;
      cv::Mat m = labels == r.rois[i].label;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      cv::drawContours(right, contours, -1, selected ? kBlue : kGreen, 2);
    }
    if (r.ellipse) cv::ellipse(right, *r.ellipse, kCyan, 2, cv::LINE_AA);
  }
  draw_control_overlay(canvas, r.control, r.sizes.radius_px, cv::Rect(s.width, 0, s.width, s.height));
  if (r.control.source == EscapeSource::kRoi) {
    cv::circle(canvas, r.control.escape_px, std::max(2, static_cast<int>(r.sizes.radius_px)), kYellow, 2, cv::LINE_AA);
  }
  char line[160];
  std::snprintf(line, sizeof line, "#%d  A=(%.0f,%.0f,%.0f)  %s", r.index, r.global_light.A[2], r.global_light.A[1],
                r.global_light.A[0], r.processed ? to_string(r.control.source) : r.failure.c_str());
  label(canvas, (options.title.empty() ? "" : options.title + "  ") + line, cv::Point(8, 18));
  if (options.show_times) {
    std::snprintf(line, sizeof line, "%.2f ms", r.times.total_ms);
    label(canvas, line, cv::Point(s.width + 8, 18));
  }
  std::snprintf(line, sizeof line, "u_s %.2f  u_y %.2f  u_h %.2f", r.control.setpoints.surge, r.control.setpoints.yaw,
                r.control.setpoints.heave);
  label(canvas, line, cv::Point(8, s.height - 10));
  return canvas;
}

}  // namespace tidewatch::viz
