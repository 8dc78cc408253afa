#pragma once
// Test-only scene for the stages that read the disparity image (upright_points, flank_growth): a
// rectified 640 x 480 pair (f = 500 px, b = 0.2 m) 0.7 m above level water, with upright faces, drawn
// as a CV_16S disparity image (16 x px) by plain per-pixel geometry, independent of the code under test.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace tidewatch::surface::testing {

constexpr int kWidth = 640, kHeight = 480;
constexpr double kFocal = 500.0, kCx = 320.0, kCy = 240.0, kBaseline = 0.2,
                 kCameraHeight = 0.7;

/// An upright face at camera depth z_m, lateral [x0, x1], height above the water [h0, h1], metres.
struct Face {
  double z_m, x0, x1, h0, h1;
};

/// The disparity of the nearest face on each pixel's ray, else of the water within max_range_m, else
/// invalid (-16, as StereoBM marks it with min_disparity 0).
inline cv::Mat draw_disparity(const std::vector<Face>& faces, double max_range_m = 25.0) {
  cv::Mat d(kHeight, kWidth, CV_16S, cv::Scalar(-16));
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      double z = 1e9;
      for (const Face& f : faces) {
        const double x = (u - kCx) * f.z_m / kFocal;
        const double height = kCameraHeight - (v - kCy) * f.z_m / kFocal;
        if (x >= f.x0 && x <= f.x1 && height >= f.h0 && height <= f.h1) z = std::min(z, f.z_m);
      }
      if (z > 1e8 && v > kCy) z = kCameraHeight * kFocal / (v - kCy);  // the water
      if (z <= max_range_m) d.at<short>(v, u) = static_cast<short>(std::lround(16.0 * kFocal * kBaseline / z));
    }
  }
  return d;
}

}  // namespace tidewatch::surface::testing
