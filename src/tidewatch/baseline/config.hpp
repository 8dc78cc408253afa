#pragma once
// Parameters of the superpixel baseline (Rodriguez-Teiles et al., ICRA 2014; reference [12] of paper 000),
// as paper 000 describes it in sections II-B/C and III: SLIC superpixels on CIE Lab, a colour model of free
// water learned offline, superpixels classified free/obstacle, the escape point at the centre of mass of the
// free region, an upward escape when there is none. Every choice the papers leave open is in docs/baseline.md.
//
// Like the main method, pixel sizes are given at the reference width of 640 px and scaled with the working
// width (see scaled_radius_px); region_size_px refers to the image SLIC actually runs on (see slic.scale).
#include <cstdint>
#include <string>

#include "tidewatch/core/params.hpp"

namespace tidewatch::baseline {

/// Reference width at which escape.radius_px is given (the same as underwater::kReferenceWidthPx).
inline constexpr int kReferenceWidthPx = 640;

struct FrameOptions {
  int width_px = 640;   ///< working width; frames are resized to it (paper 000: 640x360 for both methods)
  int height_px = 360;  ///< working height
};

/// SLIC superpixels (Achanta et al., reference [13] of paper 000) from OpenCV contrib ximgproc.
struct SlicOptions {
  std::string algorithm = "SLICO";  ///< "SLIC", "SLICO" (adaptive compactness) or "MSLIC" (manifold SLIC)
  /// Share of the working size SLIC runs on, in (0, 1]: 1 = the full 640x360 frame; the original [12] ran
  /// SLIC on a low-resolution image, e.g. 0.5 = 320x180. Labels are upsampled (nearest) to the working size.
  double scale = 1.0;
  /// Gaussian pre-smoothing kernel (odd px, 0 = off) of the SLIC image before the Lab conversion, as the
  /// OpenCV SLIC documentation recommends for colour images (3x3). Range [0, 15].
  int presmooth_px = 3;
  int region_size_px = 20;  ///< average superpixel side S, in pixels of the SLIC image; range [4, 200]
  double ruler = 10.0;      ///< compactness m of SLIC (ignored by SLICO, which adapts it); range [0.1, 100]
  int iterations = 10;      ///< SLIC k-means iterations; range [1, 50]
  /// enforceLabelConnectivity: superpixels smaller than this share (in percent) of the average superpixel
  /// are merged into a neighbour; 0 disables the step. Range [0, 100].
  int min_element_size_percent = 25;
};

/// Features of one superpixel: the mean colour in CIE Lab (L in [0, 100], a and b in [-127, 127]).
struct FeatureOptions {
  /// Weight w_L on L before the squared distance: f = (w_L L, a, b). 1 = plain CIE Lab SSD ([12]); smaller
  /// values make the colour model less sensitive to brightness (sun flicker, vignetting). Range [0, 2].
  double lightness_weight = 1.0;
};

/// Per-frame classification: free if min_k ||f - c_k||^2 <= tau * ssd_threshold_scale.
struct ClassifyOptions {
  /// Multiplies the trained threshold tau of the model: < 1 calls fewer superpixels free (more cautious),
  /// > 1 more. 1 = the threshold chosen on the training data. Range [0.1, 10].
  double ssd_threshold_scale = 1.0;
};

/// Training: labels from masks instead of the paper's user clicks.
struct TrainingOptions {
  double free_share_min = 0.9;      ///< a superpixel is a free example if at least this share of it is free
  double obstacle_share_max = 0.1;  ///< ... an obstacle example if at most this share is free; others unused
  int prototypes = 8;               ///< k: free-water appearance prototypes (k-means centres of free features)
  int kmeans_iterations = 50;       ///< Lloyd iterations at most (stops earlier when assignments settle)
  int seed = 1;                     ///< seed of the k-means++ initialisation (std::mt19937)
};

/// Escape point: centre of mass of the free region ([12]), checked with the safety circle of radius r.
struct EscapeOptions {
  /// Safety circle radius r at 640 px width (same meaning as roi.radius_px of the underwater config): a free
  /// region smaller than pi r^2 is no candidate, and the circle at the centre of mass must lie in free pixels.
  double radius_px = 20.0;
  std::string region = "largest";  ///< "largest": connected free regions by area; "all": every free pixel
  int max_candidates = 8;          ///< regions tried in area order before the upward escape
  bool require_circle_free = true; ///< reject a centre of mass whose circle (inside the image) is not all free
  /// e_x of Eq. 8 handed to the controller for a valid escape. The baseline has no depth map, so the surge
  /// error is this constant; 1.609 = -log(0.2), the smallest relative depth D the main method calls free.
  double surge_error = 1.609;
};

struct SuperpixelConfig {
  FrameOptions frame;
  SlicOptions slic;
  FeatureOptions features;
  TrainingOptions training;
  ClassifyOptions classify;
  EscapeOptions escape;

  void describe(ParamList& list);
  /// Cross-field checks the per-key ranges cannot express; throws ConfigError.
  void validate() const;
};

/// r in pixels at a working width.
double scaled_radius_px(const SuperpixelConfig& config, int width_px);

}  // namespace tidewatch::baseline
