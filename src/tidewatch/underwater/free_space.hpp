#pragma once
// Free-space segmentation (paper 000, section II-B): which pixels of the filtered depth map are open
// water, and whether the frame has enough structure to be trusted at all.
//
// Both decisions read one 256-bin histogram of the filtered depth code (D in steps of -log(t_min) / 255,
// the image the pipeline thresholds), so the rule is a single level on that code whatever it is.
#include <opencv2/core.hpp>

#include <array>
#include <string>

#include "tidewatch/underwater/config.hpp"

namespace tidewatch::underwater {

/// The decision for one frame.
struct FreeSpaceLevel {
  bool trusted = false;        ///< false: the frame has no structure; the command must be neutral
  std::string reason;          ///< why not trusted
  int level = 256;             ///< free where the depth code >= level (256: nothing is free)
  double threshold_N = 1.0;    ///< the same threshold as a fraction of A: N = 1 - exp(-D)
  double split_N = 0.0;        ///< the histogram split before floor and ceiling ("split" rule), else 0
  double contrast_N = 0.0;     ///< spread of N over the frame: N at the 98th minus N at the 2nd percentile
};

/// 256-bin histogram of a CV_8UC1 image.
std::array<long, 256> histogram_u8(const cv::Mat& image);

/// Otsu's threshold on a histogram whose bin b holds values `value[b]`: the bin t maximising the
/// between-class variance of {b < t} and {b >= t}. Returns 0 for a histogram with fewer than two
/// occupied bins.
int otsu_level(const std::array<long, 256>& hist, const std::array<double, 256>& value);

/// The free-space level for the filtered depth code `depth_code` (CV_8UC1, D = code * depth_scale), with
/// `depth_scale` = -log(t_min) / 255. Rule "fraction_of_A" (paper): N >= free_fraction_of_A. Rule "split"
/// (default): Otsu's split of this frame's D histogram, as N kept within [split_floor, free_fraction_of_A].
/// Either way, a frame whose N spread is below min_contrast is not trusted.
FreeSpaceLevel decide_free_space(const cv::Mat& depth_code, double depth_scale, const SegmentationOptions& options);

}  // namespace tidewatch::underwater
