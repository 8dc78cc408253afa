#include "tidewatch/tracking/fingerprint.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tidewatch::tracking {

int FingerprintOptions::bin_count() const {
  const double n = std::ceil(2.0 * range_m / bin_width_m - 1e-9);
  return std::max(1, static_cast<int>(n));
}

void FingerprintOptions::validate() const {
  if (!(bin_width_m > 0.0) || !std::isfinite(bin_width_m)) {
    throw std::invalid_argument("fingerprint.bin_width_m = " + std::to_string(bin_width_m) + ": expected > 0");
  }
  if (!(range_m > 0.0) || !std::isfinite(range_m)) {
    throw std::invalid_argument("fingerprint.range_m = " + std::to_string(range_m) + ": expected > 0");
  }
  if (2.0 * range_m / bin_width_m > 100000.0) {
    throw std::invalid_argument("fingerprint: 2 range_m / bin_width_m = " +
                                std::to_string(2.0 * range_m / bin_width_m) + " bins; expected at most 100000");
  }
}

DepthFingerprint make_depth_fingerprint(const std::vector<float>& point_depths_m, const FingerprintOptions& options) {
  options.validate();
  DepthFingerprint fp;
  const int n_bins = options.bin_count();
  fp.bins.assign(static_cast<std::size_t>(n_bins), 0.0);
  fp.bin_width_m = options.bin_width_m;
  fp.range_m = options.range_m;

  double sum = 0.0;
  int finite = 0;
  for (float z : point_depths_m) {
    if (std::isfinite(z)) {
      sum += z;
      ++finite;
    }
  }
  if (finite == 0) return fp;
  fp.mean_depth_m = sum / finite;

  for (float z : point_depths_m) {
    if (!std::isfinite(z)) continue;
    const double rel = static_cast<double>(z) - fp.mean_depth_m;
    if (!options.clamp_outside && (rel < -options.range_m || rel > options.range_m)) continue;
    int bin = static_cast<int>(std::floor((rel + options.range_m) / options.bin_width_m));
    bin = std::clamp(bin, 0, n_bins - 1);
    fp.bins[static_cast<std::size_t>(bin)] += 1.0;
    ++fp.point_count;
  }
  if (fp.point_count > 0) {
    for (double& b : fp.bins) b /= fp.point_count;
  }
  return fp;
}

double hellinger_distance(const DepthFingerprint& a, const DepthFingerprint& b) {
  if (a.bins.size() != b.bins.size() || a.bin_width_m != b.bin_width_m || a.range_m != b.range_m) {
    throw std::invalid_argument("hellinger_distance: fingerprints have different layouts (" +
                                std::to_string(a.bins.size()) + " vs " + std::to_string(b.bins.size()) +
                                " bins); build both with the same FingerprintOptions");
  }
  if (a.empty() && b.empty()) return 0.0;
  if (a.empty() || b.empty()) return 1.0;
  double s = 0.0;
  for (std::size_t i = 0; i < a.bins.size(); ++i) {
    const double d = std::sqrt(a.bins[i]) - std::sqrt(b.bins[i]);
    s += d * d;
  }
  return std::clamp(std::sqrt(s) / std::sqrt(2.0), 0.0, 1.0);
}

}  // namespace tidewatch::tracking
