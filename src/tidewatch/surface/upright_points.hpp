#pragma once
// Points of upright surfaces below the cut (not in the paper; stereo input only).
//
// Step 7 keeps the points higher than epsilon above the water, and everything after it sees only those.
// An obstacle that rises little more than epsilon -- a swimmer's head, 0.18-0.21 m, against epsilon
// 0.12-0.2 m -- then brings only its top, too few points for the density test (docs/surface.md,
// "Upright points below the cut"). Its lower part is in the disparity image, and it differs from the
// water there in a way the heights alone do not show: it is upright.
//
// On the water the disparity grows steadily down the image. For a flat sea seen from height h, d(v) =
// (b / h) (v - v_horizon): b / h = 0.29 px per row for the 0.2 m pair 0.7 m up, at every range. A wave's
// back tilted away from the camera by theta lowers it to b cos(theta) / (h + Z sin(theta)); for the
// synthetic swell's steepest backs (theta about 0.08 rad) at 11 m, 0.13 px per row. On an upright surface
// it does not change at all. So a pixel is taken to be on an upright surface when the pixel rows_px rows
// above it has a disparity within max_disparity_change_px of its own (8 rows, 0.25 px: the water's
// change over 8 rows is at least 1 px there).
//
// Such a pixel's point is added to the points above the surface when it lies
//   - within the range limits and below step 7's cut (the points above the cut are already there);
//   - higher above the local water level than the clearance at its depth (WaterClearance:
//     max(min_height_m, height_noise_sigmas * sigma_h), sigma_h = h Z sigma_d / (f b));
//   - and is kept by step 7's thinning (thinning_keeps, by its pixel index v * width + u).
// Every point_stride_px-th pixel in x and y is read, as the cloud was reprojected.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/core/point_cloud.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace tidewatch::surface {

struct UprightOptions {
  bool enabled = true;                     ///< run the stage (stereo input only)
  int rows_px = 8;                         ///< the pixel compared with is this many rows above, [1, 1000]
  double max_disparity_change_px = 0.25;   ///< upright: disparities within this of each other, px, [0, 64]
  WaterClearance clearance;                ///< how far above the local water level, at the point's depth
};

void validate(const UprightOptions& options);  ///< throws std::invalid_argument naming the field

/// What the stage needs of the frame.
struct UprightInput {
  cv::Matx44d q;                              ///< disparity-to-depth matrix (cv::stereoRectify)
  PlaneFrame frame;                           ///< the water plane's frame
  WaterLevelCut cut;                          ///< step 7's cut: points it keeps are not added
  const WaterLevelResult* water_level = nullptr;  ///< the local level (null: 0)
  float min_range2 = 0.0f, max_range2 = 0.0f;  ///< squared range limits, m^2
  float thin2 = 0.0f;                         ///< squared thinning range Z0^2 (0: no thinning)
  int point_stride_px = 1;                    ///< read every n-th pixel in x and y
  int min_disparity = 0;                      ///< the matcher's; disparities at or below (min - 1) are invalid
  double height_spread_per_m = 0.0;           ///< h sigma_d / (f b), WaterClearance::clearance_m's
};

/// Appends the upright points below the cut (camera frame) of a CV_16S disparity image (16 x px) to
/// `out`. Returns how many were appended. Throws std::invalid_argument for another image type.
std::size_t upright_points_below_cut(const cv::Mat& disparity16, const UprightInput& input,
                                     const UprightOptions& options, std::vector<Point3f>& out);

}  // namespace tidewatch::surface
