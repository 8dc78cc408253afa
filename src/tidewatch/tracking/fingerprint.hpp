#pragma once
// Depth fingerprint of an obstacle (paper 002, section 3.4) and the Hellinger distance (Eq. 2).
//
// The fingerprint is a histogram of the member points' depth Z (as seen from the vessel) minus
// their mean depth, so it describes the obstacle's relative depth profile and not where it is.
#include <vector>

namespace tidewatch::tracking {

struct FingerprintOptions {
  /// Width of one histogram bin, metres, > 0. The paper chose it "heuristically by evaluating all
  /// dataset sequences at different histogram sizes" and does not give the value; 1 m won the sweep
  /// 0.1-2 m on the 20-sequence synthetic benchmark at 640x480 (docs/tracking.md): finer bins follow
  /// the stereo depth noise, and the 0.2 Hellinger gate then rejects the same object frame to frame.
  double bin_width_m = 1.0;
  /// Half-width of the histogram, metres, > 0: relative depths in [-range_m, +range_m] are binned.
  double range_m = 2.0;
  /// Relative depths outside +-range_m go to the first/last bin (true) or are ignored (false).
  bool clamp_outside = true;

  /// Number of bins: ceil(2 range / bin width) (at least 1). The last bin may reach past +range_m.
  int bin_count() const;
  /// Throws std::invalid_argument naming the offending field when a value is not usable.
  void validate() const;
};

/// Normalised histogram of relative depth. An empty fingerprint (no usable points) has all bins 0.
struct DepthFingerprint {
  std::vector<double> bins;    ///< bin i covers [-range + i w, -range + (i+1) w); sums to 1 unless empty
  double bin_width_m = 0.0;    ///< layout it was built with (two fingerprints compare only if equal)
  double range_m = 0.0;
  double mean_depth_m = 0.0;   ///< mean Z subtracted before binning (0 when no points)
  int point_count = 0;         ///< points that were binned (after ignoring out-of-range ones)

  bool empty() const { return point_count == 0; }
};

/// Builds the fingerprint from member depths (metres). Non-finite depths are skipped; the mean is
/// taken over the finite ones. Throws std::invalid_argument for invalid options.
DepthFingerprint make_depth_fingerprint(const std::vector<float>& point_depths_m, const FingerprintOptions& options);

/// Hellinger distance of Eq. 2, H = 1/sqrt(2) * sqrt(sum_i (sqrt p_i - sqrt q_i)^2), in [0, 1]:
/// 0 for identical histograms, 1 for disjoint ones. Both empty -> 0; exactly one empty -> 1 (no
/// evidence of similarity). Throws std::invalid_argument when the bin layouts differ.
double hellinger_distance(const DepthFingerprint& a, const DepthFingerprint& b);

}  // namespace tidewatch::tracking
