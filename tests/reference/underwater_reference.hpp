#pragma once
// The straightforward OpenCV version of the paper-000 pipeline: float arithmetic, cv::erode with
// rectangle and disk structuring elements, cv::log. Used by the tests as the slow, obviously
// correct reference and by bench/bench_underwater.cpp as the side-by-side comparison.
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

#include "tidewatch/underwater/config.hpp"
#include "tidewatch/underwater/roi.hpp"
#include "tidewatch/underwater/udcp.hpp"

namespace tidewatch::reference {

struct ReferenceResult {
  cv::Mat dark;       // CV_8U J^UDCP
  cv::Vec3f A;
  cv::Mat depth;      // CV_32F filtered D
  cv::Mat free_mask;  // CV_8U
  cv::Mat safe_mask;  // CV_8U
  std::vector<underwater::Roi> rois;
  int selected = -1;
  cv::Point2d escape{-1, -1};
};

/// The exact disk {dx^2 + dy^2 <= r^2} as a structuring element (not MORPH_ELLIPSE).
inline cv::Mat disk_element(double r) {
  const int R = static_cast<int>(std::floor(r));
  cv::Mat k(2 * R + 1, 2 * R + 1, CV_8UC1);
  for (int y = -R; y <= R; ++y)
    for (int x = -R; x <= R; ++x) k.at<uchar>(y + R, x + R) = (x * x + y * y <= r * r) ? 1 : 0;
  return k;
}

inline ReferenceResult reference_pipeline(const cv::Mat& bgr, const underwater::UnderwaterConfig& cfg) {
  using namespace underwater;
  ReferenceResult out;
  const ScaledSizes sz = scaled_sizes(cfg, bgr.cols);
  std::vector<cv::Mat> ch;
  cv::split(bgr, ch);
  const cv::Mat rect = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(sz.patch_px, sz.patch_px));
  cv::erode(cv::min(ch[0], ch[1]), out.dark, rect);
  // Brightest dark-channel pixel, ties by larger B+G+R then raster order.
  double top = 0;
  cv::minMaxLoc(out.dark, nullptr, &top);
  int best = -1;
  cv::Point at;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      if (out.dark.at<uchar>(y, x) != top) continue;
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (p[0] + p[1] + p[2] > best) {
        best = p[0] + p[1] + p[2];
        at = {x, y};
      }
    }
  const cv::Vec3b a = bgr.at<cv::Vec3b>(at);
  out.A = cv::Vec3f(a[0], a[1], a[2]);
  cv::Mat g, b;
  ch[1].convertTo(g, CV_32F, 1.0 / out.A[1]);
  ch[0].convertTo(b, CV_32F, 1.0 / out.A[0]);
  cv::Mat norm;
  cv::erode(cv::min(g, b), norm, rect);
  cv::Mat t = 1.0 - norm;
  t = cv::max(t, cfg.udcp.t_min);
  t = cv::min(t, 1.0);
  cv::Mat d;
  cv::log(t, d);
  d = -d;
  cv::Mat med;
  cv::medianBlur(d, med, sz.median_px);
  cv::GaussianBlur(med, out.depth, cv::Size(sz.gaussian_px, sz.gaussian_px), 0, 0);
  const double thr = -std::log(1.0 - cfg.segmentation.free_fraction_of_A);
  out.free_mask = out.depth >= thr;
  cv::erode(out.free_mask, out.safe_mask, disk_element(sz.radius_px), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  cv::Mat labels;
  out.rois = find_rois(out.safe_mask, out.depth, CV_PI * sz.radius_px * sz.radius_px, labels);
  for (int i = 0; i < static_cast<int>(out.rois.size()) && i < cfg.roi.max_candidates; ++i) {
    const auto e = fit_ellipse_direct(roi_boundary(labels, out.rois[i]));
    if (e && circle_inside_ellipse(out.rois[i].centroid_px, sz.radius_px, *e)) {
      out.selected = i;
      out.escape = out.rois[i].centroid_px;
      break;
    }
  }
  return out;
}

}  // namespace tidewatch::reference
