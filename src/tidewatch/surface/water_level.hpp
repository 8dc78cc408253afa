#pragma once
// The local water level (not in the paper): how high the visible water stands above the fitted plane,
// as a function of the distance ahead.
//
// Algorithm 1 fits one plane per frame and cuts at epsilon above it everywhere. The plane is fitted
// mostly on the near water, where most of the points are. In a swell the far water seen by a camera
// 0.7 m up is not at that level: at a grazing view the troughs are hidden behind the crests, so the
// visible far water is mostly crest faces and stands higher than the plane, and a small tilt error of
// the plane grows with the distance. Patches of far crests then clear epsilon and come through as
// small obstacles at 15-20 m (docs/surface.md, "The local water level").
//
// The level is measured per band of forward distance (band_m) on a plane-frame sample of the cloud
// (the support test's, drawn in step 7's pass): per band, a histogram of the heights of the points
// within window_m of the plane, and the band's level is the mean height in the peak_window_m window
// that holds the most of them -- the water's peak. The lower parts of obstacles spread over the whole
// window and do not move the peak (they would move a median: a boat filling a band's view did, in a
// test scene). A quadratic in the forward distance is fitted to the band levels by least squares,
// weighted by the band's point count (capped at max_band_weight, so that the near bands, with most of
// the points, do not decide the far level alone). The points above epsilon are then cut again at
// epsilon + level(forward), with forward clamped to the fitted bands' range and the level to
// [0, max_level_m]: the level raises the cut where the water stands higher, it never lowers it. The
// floating rule (objects.max_base_height_m) measures an object's base from the same level.
#include <Eigen/Core>

#include <algorithm>
#include <string>
#include <vector>

namespace tidewatch::surface {

struct WaterLevelOptions {
  bool enabled = true;           ///< cut at epsilon above the measured local water level
  double band_m = 2.0;           ///< width of a forward-distance band, m
  double window_m = 0.3;         ///< points within this of the plane are water for the level, m
  double peak_window_m = 0.06;   ///< a band's level: the mean in the window this tall that holds most points, m
  int min_band_points = 12;      ///< a band with fewer water points is not used
  int max_points = 30000;        ///< read every k-th sample point, k = max(1, n / max_points) (0: all)
  double max_band_weight = 200;  ///< cap on a band's weight (its point count) in the fit
  double max_level_m = 0.25;     ///< the level is clamped to [0, max_level_m], m
};

struct WaterLevelBand {
  double forward_m = 0;  ///< mean forward distance of the band's water points
  double level_m = 0;    ///< the height above the plane of their peak
  int points = 0;
};

struct WaterLevelResult {
  bool applied = false;           ///< a level was fitted (enabled and at least two bands)
  double c0 = 0, c1 = 0, c2 = 0;  ///< level(f) = c0 + c1 f + c2 f^2, f in [forward_lo, forward_hi]
  double forward_lo = 0, forward_hi = 0;
  double max_level_m = 0;         ///< the clamp
  std::vector<WaterLevelBand> bands;

  /// The level at forward distance f (m), in [0, max_level_m]; 0 when not applied.
  double level_at(double forward_m) const;
};

/// The second cut in float, for the per-point loops: keeps(forward, height) is
/// height > epsilon(forward) + level_at(forward), up to float rounding, where epsilon(f) =
/// clamp(slope f, near_epsilon_m, epsilon_m) (AboveSurfaceOptions::epsilon_at, slope = epsilon_m /
/// epsilon_range_m). With one epsilon and no level applied it is height > epsilon.
struct WaterLevelCut {
  float epsilon_m = 0;       ///< epsilon far ahead (the largest)
  float near_epsilon_m = 0;  ///< the least epsilon, near the camera
  float epsilon_slope = 0;   ///< epsilon per metre ahead between the two
  float max_level_m = 0;     ///< the level's clamp
  float c0 = 0, c1 = 0, c2 = 0, forward_lo = 0, forward_hi = 0;

  /// One epsilon everywhere.
  static WaterLevelCut of(const WaterLevelResult& level, double epsilon_m);
  /// epsilon(f) from near_epsilon_m up to epsilon_m, reached at epsilon_range_m ahead.
  static WaterLevelCut of(const WaterLevelResult& level, double epsilon_m, double near_epsilon_m,
                          double epsilon_range_m);
  /// Branch-free: the clamps are selects between members (a literal 0 bound compiles to a branch).
  bool keeps(float forward_m, float height_m) const {
    float e = epsilon_slope * forward_m;
    e = e < near_epsilon_m ? near_epsilon_m : e;
    e = e > epsilon_m ? epsilon_m : e;
    float f = forward_m < forward_lo ? forward_lo : forward_m;
    f = f > forward_hi ? forward_hi : f;
    float level = c0 + f * (c1 + f * c2);
    level = level < zero_ ? zero_ : level;
    level = level > max_level_m ? max_level_m : level;
    return height_m > e + level;
  }

 private:
  float zero_ = 0;  // a member, not a literal: see keeps()
};

/// "Clearly above the water" (not in the paper), for the stages that read back from the disparity image
/// what step 7's cut removed (upright_points.hpp, flank_growth.hpp): a point at depth Z stands at least
/// clearance_m(Z) = max(min_height_m, height_noise_sigmas * sigma_h(Z)) above the local level, where
/// sigma_h(Z) = h Z sigma_d / (f b) is the height spread of a water point seen from the camera's height h.
struct WaterClearance {
  double min_height_m = 0.05;        ///< m, [0, 10]
  double height_noise_sigmas = 3.0;  ///< [0, 100]

  /// height_spread_per_m = h sigma_d / (f b), so that sigma_h(Z) = height_spread_per_m * Z.
  double clearance_m(double depth_m, double height_spread_per_m) const {
    return std::max(min_height_m, height_noise_sigmas * height_spread_per_m * depth_m);
  }
};

/// Throws std::invalid_argument naming `section`.min_height_m or `section`.height_noise_sigmas.
void validate(const WaterClearance& clearance, const std::string& section);

/// Fits the level on `plane_points` (plane frame: lateral, forward, height; see plane_frame.hpp), in
/// bands from 0 to `max_forward_m` ahead. Throws std::invalid_argument on invalid options.
WaterLevelResult fit_water_level(const std::vector<Eigen::Vector3f>& plane_points, double max_forward_m,
                                 const WaterLevelOptions& options);

void validate(const WaterLevelOptions& options);

}  // namespace tidewatch::surface
