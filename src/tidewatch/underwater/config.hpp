#pragma once
// Parameters of the monocular underwater pipeline (paper 000, section II).
//
// Pixel sizes are given at the paper's reference width of 640 px and scaled with the working
// width (ScaledSizes below): at 1280x720 the 15 px patch becomes 31 px, r = 20 px becomes 40 px.
#include <string>
#include <vector>

#include "tidewatch/core/params.hpp"
#include "tidewatch/core/thruster_mixer.hpp"

namespace tidewatch::underwater {

/// Reference width at which every *_px parameter is specified (the paper's 640x360).
inline constexpr int kReferenceWidthPx = 640;

struct FrameOptions {
  int width_px = 640;   ///< working resolution; frames are resized to it (paper: 640x360)
  int height_px = 360;
  /// 1 (paper): every stage at the working resolution. N = 2 or 4: the stages after the patch minimum
  /// (filters, segmentation, erosion, RoIs, ellipse) run on every N-th pixel of the patch-minimum
  /// image with their sizes divided by N -- for slow on-board computers. Results are reported in
  /// working-resolution pixels; the depth and mask images are then at the coarse grid.
  int analysis_step = 1;
};

struct UdcpOptions {
  int patch_size_px = 15;             ///< side of the square patch Omega of Eq. 5/6, odd, at 640 px width
  std::string global_light = "robust";  ///< "robust" (default: top fraction, unsaturated) or "brightest" (paper)
  double robust_top_fraction = 0.001;  ///< share of brightest dark-channel pixels averaged by "robust"
  int saturation_level = 250;          ///< "robust" ignores pixels with any channel >= this value
  double t_min = 0.1;                  ///< lower clamp of the transmission t_r (Eq. 6); D_max = -log t_min
  /// 0 or 1 (paper): A from this frame only. N > 1 (option, docs/courses.md): A is the per-channel median
  /// of the estimates of the last N frames (the current one included), so a view without open water (a
  /// wall filling the frame for less than N/2 frames) is not measured against a global light taken from
  /// the wall itself.
  int global_light_hold_frames = 0;
};

struct FilterOptions {
  /// "median_gaussian" (paper): the 5x5 median and the Gaussian of the patch size on D. "guided": He et
  /// al.'s guided filter (OpenCV ximgproc) on the patch-minimum transmission with min(G, B) of the frame
  /// as the guide, which moves the blocky patch edges back onto the image's edges (option: its cost).
  std::string refine = "median_gaussian";
  int median_size_px = 5;    ///< median kernel on the depth map, odd (paper: 5x5); not scaled
  int gaussian_size_px = 0;  ///< Gaussian kernel, odd; 0 = same as the scaled patch size (paper)
  double guided_radius_px = 30;  ///< guided filter window radius at 640 px width (He et al.: 4x the patch)
  double guided_eps = 0.001;     ///< guided filter regularisation, in (intensity / 255)^2 (He et al.: 1e-3)
};

struct SegmentationOptions {
  /// "split" (default): the free-space threshold adapts to the frame: Otsu's split of this frame's
  /// histogram of the filtered depth D, as a fraction of A (N = 1 - exp(-D) = 1 - t_r) kept within
  /// [split_floor, free_fraction_of_A]. "fraction_of_A" (paper): the fixed threshold N >= free_fraction_of_A.
  std::string rule = "split";
  /// Fixed rule: a pixel is free when its (filtered) normalised dark channel, i.e. the UDCP dark channel
  /// as a fraction of the global light A, is at least this value (t_r <= 1 - k, D >= -log(1 - k)). Split
  /// rule: the highest threshold the split may take. See docs/underwater.md.
  double free_fraction_of_A = 0.80;
  /// Split rule: the lowest threshold, so that a frame without open water is still refused.
  double split_floor = 0.5;
  /// A frame whose N varies by less than this over the frame (2nd to 98th percentile) has no structure:
  /// it is not trusted and the command is neutral. 0 (paper) never refuses a frame for this.
  double min_contrast = 0.05;
};

struct RoiOptions {
  double radius_px = 20.0;  ///< safety circle radius r at 640 px width (erosion disk, min RoI area pi r^2)
  int max_candidates = 8;   ///< RoIs tried in area order before giving up
  /// "centroid" (paper): the escape point is the RoI's centre of mass, which for a RoI wrapped around an
  /// obstacle can lie on the obstacle. "in_roi" (default): the RoI pixel nearest to the centre of mass,
  /// so the safety circle lies in free space (every RoI pixel is r away from any obstacle pixel).
  std::string escape_point = "in_roi";
};

struct ControlOptions {
  double kp_surge = 0.5;  ///< K_ps of Eq. 9 (u_s = K_ps e_x, e_x = mean relative depth D of the RoI)
  double kp_yaw = 0.8;    ///< K_py (u_y = K_py e_y)
  double kp_heave = 0.6;  ///< K_ph (u_h = K_ph e_z)
  bool stable_escape = true;  ///< average the current and the previous valid escape point (section II-C)
  /// What to do when no RoI is valid. "up" (paper 000, [12]): escape upward, heave K_ph, no surge, no yaw.
  /// "turn" (option, docs/courses.md): turn in place at fallback_yaw towards the side of the last valid
  /// escape point (right if none), no surge, no heave -- for scenes where up is no way out (obstacles
  /// reaching the surface, a shallow pool).
  std::string fallback = "up";
  double fallback_yaw = 0.5;  ///< |u_y| of the "turn" fallback, in [0, 1]
  double fallback_surge = 0.0;  ///< u_s of the "turn" fallback, in [-1, 0] (< 0 backs away while turning)
};

struct UnderwaterConfig {
  FrameOptions frame;
  UdcpOptions udcp;
  FilterOptions filter;
  SegmentationOptions segmentation;
  RoiOptions roi;
  ControlOptions control;
  ThrusterOptions thrusters;

  void describe(ParamList& list);
  /// Cross-field checks the per-key ranges cannot express; throws ConfigError.
  void validate() const;
  /// "paper": section II exactly as published (the brightest dark-channel pixel as A).
  static std::vector<Preset> presets();
};

/// The pixel sizes actually used at a working width.
struct ScaledSizes {
  int patch_px;     ///< odd, working resolution
  int median_px;    ///< odd, working resolution
  int gaussian_px;  ///< odd, working resolution
  double radius_px; ///< working resolution
  double guided_radius_px = 0;  ///< working resolution
  int analysis_step = 1;           ///< grid step of the stages after the patch minimum
  int analysis_median_px = 1;      ///< median on that grid (odd)
  int analysis_gaussian_px = 1;    ///< Gaussian on that grid (odd)
  double analysis_radius_px = 1;   ///< r on that grid
};
ScaledSizes scaled_sizes(const UnderwaterConfig& config, int width_px);

}  // namespace tidewatch::underwater
