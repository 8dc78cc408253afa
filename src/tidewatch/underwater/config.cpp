#include "tidewatch/underwater/config.hpp"

#include <algorithm>
#include <cmath>

namespace tidewatch::underwater {

void UnderwaterConfig::describe(ParamList& list) {
  {
    ScopedPrefix s(list, "frame");
    list.add("width_px", &frame.width_px, 64, 4096, "px", "working width; input frames are resized to it");
    list.add("height_px", &frame.height_px, 36, 4096, "px", "working height");
    list.add("analysis_step", &frame.analysis_step, 1, 4, "px",
             "1 = paper; 2 or 4 = stages after the patch minimum on every N-th pixel (faster, coarser)");
  }
  {
    ScopedPrefix s(list, "udcp");
    list.add("patch_size_px", &udcp.patch_size_px, 1, 101, "px",
             "patch Omega of Eq. 5-6 at 640 px width (odd after scaling)");
    list.add("global_light", &udcp.global_light, {"brightest", "robust"},
             "global light A: robust = mean of the top fraction of J^UDCP without saturated pixels (default), brightest = the paper's brightest J^UDCP pixel");
    list.add("robust_top_fraction", &udcp.robust_top_fraction, 1e-5, 0.1, "1",
             "share of the brightest dark-channel pixels averaged for A (robust)");
    list.add("saturation_level", &udcp.saturation_level, 1, 255, "8-bit",
             "robust A ignores pixels with any channel at or above this");
    list.add("t_min", &udcp.t_min, 0.01, 0.5, "1", "lower clamp of the transmission t_r (Eq. 6)");
    list.add("global_light_hold_frames", &udcp.global_light_hold_frames, 0, 10000, "frames",
             "0/1 = A from each frame (paper); N > 1 = per-channel median of the last N frames' A");
  }
  {
    ScopedPrefix s(list, "filter");
    list.add("refine", &filter.refine, {"median_gaussian", "guided"},
             "depth filtering: median_gaussian = 5x5 median + Gaussian of the patch size (paper), guided = guided filter on t_r");
    list.add("median_size_px", &filter.median_size_px, 1, 5, "px", "median kernel on D (paper 5x5), odd: 1, 3 or 5");
    list.add("gaussian_size_px", &filter.gaussian_size_px, 0, 101, "px",
             "Gaussian kernel on D, odd; 0 = the scaled patch size (paper)");
    list.add("guided_radius_px", &filter.guided_radius_px, 1.0, 200.0, "px", "guided filter window radius at 640 px width");
    list.add("guided_eps", &filter.guided_eps, 1e-6, 1.0, "(I/255)^2", "guided filter regularisation epsilon");
  }
  {
    ScopedPrefix s(list, "segmentation");
    list.add("rule", &segmentation.rule, {"split", "fraction_of_A"},
             "free-space threshold: split = Otsu split of this frame's D histogram, as N kept in [split_floor, free_fraction_of_A] (default); fraction_of_A = fixed k (paper)");
    list.add("free_fraction_of_A", &segmentation.free_fraction_of_A, 0.05, 0.95, "1",
             "fixed rule: free if normalised dark channel N >= k (D >= -log(1-k)), section II-B; split rule: its upper bound");
    list.add("split_floor", &segmentation.split_floor, 0.0, 0.95, "1",
             "split rule: lowest threshold on N, so a frame without open water is still refused");
    list.add("min_contrast", &segmentation.min_contrast, 0.0, 1.0, "1",
             "a frame whose N spread (2nd-98th percentile) is below this has no structure: neutral command; 0 = never (paper)");
  }
  {
    ScopedPrefix s(list, "roi");
    list.add("radius_px", &roi.radius_px, 1.0, 200.0, "px", "safety circle radius r at 640 px width");
    list.add("max_candidates", &roi.max_candidates, 1, 64, "1", "RoIs tried in area order");
    list.add("escape_point", &roi.escape_point, {"in_roi", "centroid"},
             "escape point: in_roi = the RoI pixel nearest its centre of mass (default), centroid = the centre of mass (paper)");
  }
  {
    ScopedPrefix s(list, "control");
    list.add("kp_surge", &control.kp_surge, 0.0, 10.0, "1/D", "K_ps of Eq. 9");
    list.add("kp_yaw", &control.kp_yaw, 0.0, 10.0, "1", "K_py of Eq. 9");
    list.add("kp_heave", &control.kp_heave, 0.0, 10.0, "1", "K_ph of Eq. 9");
    list.add("stable_escape", &control.stable_escape, "average current and previous valid escape point");
    list.add("fallback", &control.fallback, {"up", "turn"},
             "no valid RoI: up = escape upward (paper), turn = turn in place towards the last escape side, no heave");
    list.add("fallback_yaw", &control.fallback_yaw, 0.0, 1.0, "1", "yaw setpoint |u_y| of the turn fallback");
    list.add("fallback_surge", &control.fallback_surge, -1.0, 0.0, "1",
             "surge setpoint of the turn fallback (< 0 backs away while turning)");
  }
  {
    ScopedPrefix s(list, "thrusters");
    thrusters.describe(list);
  }
}

void UnderwaterConfig::validate() const {
  thrusters.validate();
  if (segmentation.free_fraction_of_A >= 1.0 - udcp.t_min) {
    throw ConfigError("segmentation.free_fraction_of_A = " + std::to_string(segmentation.free_fraction_of_A) +
                      ": expected < 1 - udcp.t_min = " + std::to_string(1.0 - udcp.t_min) +
                      " (no pixel could ever be free)");
  }
  if (segmentation.split_floor > segmentation.free_fraction_of_A) {
    throw ConfigError("segmentation.split_floor = " + std::to_string(segmentation.split_floor) +
                      ": expected <= segmentation.free_fraction_of_A = " + std::to_string(segmentation.free_fraction_of_A));
  }
  if (filter.median_size_px % 2 == 0) {
    throw ConfigError("filter.median_size_px = " + std::to_string(filter.median_size_px) + ": expected odd (1, 3 or 5)");
  }
}

std::vector<Preset> UnderwaterConfig::presets() {
  return {{"paper",
           "paper 000 as published: A is the brightest dark-channel pixel, free space a fixed fraction of A, no structure check",
           {"udcp.global_light=brightest", "segmentation.rule=fraction_of_A", "segmentation.min_contrast=0",
            "roi.escape_point=centroid"}}};
}

namespace {
int odd_at_least_one(double v) {
  int n = static_cast<int>(std::lround(v));
  if (n < 1) n = 1;
  if (n % 2 == 0) ++n;
  return n;
}
}  // namespace

ScaledSizes scaled_sizes(const UnderwaterConfig& config, int width_px) {
  const double s = static_cast<double>(width_px) / kReferenceWidthPx;
  ScaledSizes out{};
  out.patch_px = odd_at_least_one(config.udcp.patch_size_px * s);
  out.median_px = config.filter.median_size_px;
  out.gaussian_px = config.filter.gaussian_size_px > 0 ? odd_at_least_one(config.filter.gaussian_size_px * s)
                                                       : out.patch_px;
  out.radius_px = config.roi.radius_px * s;
  out.guided_radius_px = config.filter.guided_radius_px * s;
  const int step = std::max(1, config.frame.analysis_step);
  const auto odd_floor = [](double v) { return std::max(1, 2 * static_cast<int>(std::floor(v / 2.0)) + 1); };
  out.analysis_step = step;
  out.analysis_median_px = step == 1 ? out.median_px : odd_floor(static_cast<double>(out.median_px) / step);
  out.analysis_gaussian_px = step == 1 ? out.gaussian_px : odd_floor(static_cast<double>(out.gaussian_px) / step);
  out.analysis_radius_px = out.radius_px / step;
  return out;
}

}  // namespace tidewatch::underwater
