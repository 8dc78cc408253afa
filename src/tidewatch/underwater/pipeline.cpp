#include "tidewatch/underwater/pipeline.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>


namespace tidewatch::underwater {
namespace {

class StageClock {
 public:
  StageClock() : last_(std::chrono::steady_clock::now()), start_(last_) {}
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }
  double total() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point last_, start_;
};

}  // namespace

std::string check_frame(const cv::Mat& bgr) {
  if (bgr.empty()) return "empty frame";
  if (bgr.type() != CV_8UC3) return "expected an 8-bit BGR frame";
  // All black: nothing to estimate a transmission from. All saturated: no contrast at all. A frame is
  // "all" black (saturated) when >= 99.5% of its pixels are; the scan stops as soon as more than 0.5% of
  // the pixels are known to be neither, which for an ordinary frame is within its first rows.
  const double n = static_cast<double>(bgr.total());
  const double enough = 0.005 * n;
  long not_dark = 0, not_saturated = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const uchar* p = bgr.ptr<uchar>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int lo = std::min(p[3 * x], p[3 * x + 1]);
      const int hi = std::max(p[3 * x], p[3 * x + 1]);
      not_dark += hi > 2;
      not_saturated += lo < 254;
    }
    if (not_dark > enough && not_saturated > enough) return "";
  }
  if (not_dark <= enough) return "all black frame";
  if (not_saturated <= enough) return "all saturated frame";
  return "";
}

UnderwaterPipeline::UnderwaterPipeline(const UnderwaterConfig& config, PipelineRunOptions run)
    : config_(config), run_(run), controller_(config.control, config.thrusters) {
  ParamList list = describe(config_);
  list.validate();
  config_.validate();
}

void UnderwaterPipeline::select_escape(UnderwaterFrameResult& r) const {
  const int step = r.sizes.analysis_step;
  const double ra = r.sizes.analysis_radius_px;
  const int tries = std::min<int>(static_cast<int>(r.rois.size()), config_.roi.max_candidates);
  for (int i = 0; i < tries && r.selected_roi < 0; ++i) {
    EscapeAttempt attempt;
    attempt.roi_index = i;
    attempt.ellipse = fit_ellipse_direct(roi_boundary(r.roi_labels, r.rois[i]));
    const cv::Point2d escape = config_.roi.escape_point == "in_roi"
                                   ? nearest_roi_pixel(r.roi_labels, r.rois[i], r.rois[i].centroid_px)
                                   : r.rois[i].centroid_px;
    attempt.circle_inside = attempt.ellipse && circle_inside_ellipse(escape, ra, *attempt.ellipse);
    if (attempt.circle_inside) {
      r.rois[i].escape_px = escape;
      r.selected_roi = i;
      r.ellipse = attempt.ellipse;
    }
    r.attempts.push_back(attempt);
  }
  if (step > 1) {
    // Report RoIs and ellipses in working-resolution pixels (sample i sits at pixel i * step + step / 2).
    const double offset = step / 2;
    for (auto& roi : r.rois) {
      roi.centroid_px = roi.centroid_px * step + cv::Point2d(offset, offset);
      roi.escape_px = roi.escape_px * step + cv::Point2d(offset, offset);
      roi.area_px *= step * step;
      roi.bbox = cv::Rect(roi.bbox.x * step, roi.bbox.y * step, roi.bbox.width * step, roi.bbox.height * step);
    }
    const auto to_working = [&](cv::RotatedRect e) {
      e.center = e.center * static_cast<float>(step) + cv::Point2f(static_cast<float>(offset), static_cast<float>(offset));
      e.size = e.size * static_cast<float>(step);
      return e;
    };
    for (auto& a : r.attempts) {
      if (a.ellipse) a.ellipse = to_working(*a.ellipse);
    }
    if (r.ellipse) r.ellipse = to_working(*r.ellipse);
  }
}

UnderwaterFrameResult UnderwaterPipeline::process(const cv::Mat& frame, int index, double time_s) {
  UnderwaterFrameResult r;
  process(frame, r, index, time_s);
  return r;
}

void UnderwaterPipeline::process(const cv::Mat& frame, UnderwaterFrameResult& r, int index, double time_s) {
  // Reset the per-frame values but keep the images' memory.
  r.processed = false;
  r.failure.clear();
  r.global_light = GlobalLight{};
  r.segmentation = FreeSpaceLevel{};
  r.rois.clear();
  r.attempts.clear();
  r.selected_roi = -1;
  r.ellipse.reset();
  r.times = StageTimes{};
  r.index = index;
  r.time_s = time_s;
  StageClock clock;
  const cv::Size working(config_.frame.width_px, config_.frame.height_px);
  r.sizes = scaled_sizes(config_, working.width);

  // 1. Frame at the working resolution.
  r.failure = check_frame(frame);
  if (!r.failure.empty()) {
    r.control = controller_.neutral();
    r.times.total_ms = clock.total();
    return;
  }
  // The result owns its copy, so it stays valid whatever the caller does with `frame`.
  if (frame.size() == working) {
    frame.copyTo(r.bgr);
  } else {
    cv::resize(frame, r.bgr, working, 0, 0, cv::INTER_AREA);
  }
  r.times.resize_ms = clock.lap();

  // 2. UDCP dark channel (Eq. 5): min over G and B, then the patch minimum over Omega.
  min_green_blue(r.bgr, ws_.gb);
  image::min_filter_square(ws_.gb, r.dark_channel, r.sizes.patch_px, &ws_.min_filter);
  r.times.dark_channel_ms = clock.lap();

  // 3. Global light A.
  r.global_light = estimate_global_light(r.bgr, r.dark_channel, config_.udcp, &ws_.usable_dark);
  r.times.global_light_ms = clock.lap();
  if (!r.global_light.valid) {
    r.failure = r.global_light.reason;
    r.control = controller_.neutral();
    r.times.total_ms = clock.total();
    return;
  }
  if (config_.udcp.global_light_hold_frames > 1) {
    // Option: A is the per-channel median of the estimates of the last N frames (upper median if even).
    recent_global_light_.push_back(r.global_light.A);
    while (static_cast<int>(recent_global_light_.size()) > config_.udcp.global_light_hold_frames) {
      recent_global_light_.pop_front();
    }
    std::vector<float> channel(recent_global_light_.size());
    for (int c = 0; c < 3; ++c) {
      for (std::size_t i = 0; i < channel.size(); ++i) channel[i] = recent_global_light_[i][c];
      const auto mid = channel.begin() + static_cast<std::ptrdiff_t>(channel.size() / 2);
      std::nth_element(channel.begin(), mid, channel.end());
      r.global_light.A[c] = *mid;
    }
  }

  // 4. Transmission (Eq. 6) clamped to [t_min, 1]; depth D = -log t (Eq. 7) through lookup tables.
  const UdcpTables tables = make_udcp_tables(r.global_light.A, config_.udcp.t_min);
  normalised_code(r.bgr, tables, ws_.code);
  image::min_filter_square(ws_.code, ws_.patch_code, r.sizes.patch_px, &ws_.min_filter);
  if (run_.keep_transmission) transmission_from_code(ws_.patch_code, tables, r.transmission);
  r.times.depth_ms = clock.lap();

  // (Optional, analysis_step > 1: the later stages run on every N-th pixel of the patch minimum.)
  const int step = r.sizes.analysis_step;
  const cv::Mat* analysis_code = &ws_.patch_code;
  const cv::Mat* guide = &ws_.gb;
  if (step > 1) {
    subsample(ws_.patch_code, step, ws_.coarse_code);
    analysis_code = &ws_.coarse_code;
    if (config_.filter.refine == "guided") {
      subsample(ws_.gb, step, ws_.coarse_guide);
      guide = &ws_.coarse_guide;
    }
  }

  // 5. Filtering: the paper's median and Gaussian of the patch size (option: the guided filter).
  filter_depth_code(*analysis_code, *guide, tables, config_.filter, r.sizes.analysis_median_px, r.sizes.analysis_gaussian_px,
                    r.sizes.guided_radius_px / step, ws_.smooth_u8, &ws_.depth_filter);
  ws_.smooth_u8.convertTo(r.depth, CV_32F, tables.depth_scale);
  r.times.filter_ms = clock.lap();

  // 6. Binary segmentation: free where N = 1 - t_r reaches this frame's level (the split of its N
  //    histogram, or the paper's fixed fraction of A); a frame without structure is not trusted.
  r.segmentation = decide_free_space(ws_.smooth_u8, tables.depth_scale, config_.segmentation);
  if (!r.segmentation.trusted) {
    r.free_mask.create(ws_.smooth_u8.size(), CV_8UC1);
    r.free_mask.setTo(0);
    r.failure = r.segmentation.reason;
    r.control = controller_.neutral();
    r.times.segmentation_ms = clock.lap();
    r.times.total_ms = clock.total();
    return;
  }
  cv::threshold(ws_.smooth_u8, r.free_mask, r.segmentation.level - 1.0, 255, cv::THRESH_BINARY);
  r.times.segmentation_ms = clock.lap();

  // 7. Obstacle inflation: erode free space by the exact disk of radius r.
  image::erode_disk(r.free_mask, r.safe_mask, r.sizes.analysis_radius_px, {}, &ws_.erosion);
  r.times.erosion_ms = clock.lap();

  // 8. RoIs: connected regions, sorted by area, those smaller than pi r^2 dropped.
  const double ra = r.sizes.analysis_radius_px;
  r.rois = find_rois(r.safe_mask, r.depth, CV_PI * ra * ra, r.roi_labels);
  r.times.rois_ms = clock.lap();

  // 9. Ellipse fit to the largest RoI; accept the circle of radius r at its escape point if it lies
  //    inside the ellipse, else try the next RoI.
  select_escape(r);
  r.times.escape_ms = clock.lap();

  // 10-12. Escape point (upward fallback without a valid RoI; stable average otherwise), Eq. 8-9, mixing.
  if (r.selected_roi >= 0) {
    const Roi& roi = r.rois[r.selected_roi];
    r.control = controller_.update_roi(roi.escape_px, roi.mean_depth, working);
  } else {
    r.control = controller_.update_no_roi(working);
  }
  r.times.control_ms = clock.lap();
  r.processed = true;
  r.times.total_ms = clock.total();
}

}  // namespace tidewatch::underwater
