#include "tidewatch/surface/water_level.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

void validate(const WaterLevelOptions& o) {
  auto bad = [](const char* field, double v, const char* range) {
    throw std::invalid_argument(std::string("level.") + field + " = " + std::to_string(v) + ", expected " +
                                range);
  };
  if (!(o.band_m >= 0.1 && o.band_m <= 100.0)) bad("band_m", o.band_m, "[0.1, 100]");
  if (!(o.window_m > 0.0 && o.window_m <= 10.0)) bad("window_m", o.window_m, "(0, 10]");
  if (!(o.peak_window_m >= 0.001 && o.peak_window_m <= 2.0 * o.window_m))
    bad("peak_window_m", o.peak_window_m, "[0.001, 2 window_m]");
  if (o.min_band_points < 3) bad("min_band_points", o.min_band_points, ">= 3");
  if (o.max_points < 0) bad("max_points", o.max_points, ">= 0 (0: all)");
  if (!(o.max_band_weight >= 1.0)) bad("max_band_weight", o.max_band_weight, ">= 1");
  if (!(o.max_level_m >= 0.0 && o.max_level_m <= 10.0)) bad("max_level_m", o.max_level_m, "[0, 10]");
}

void validate(const WaterClearance& c, const std::string& section) {
  if (!(std::isfinite(c.min_height_m) && c.min_height_m >= 0.0 && c.min_height_m <= 10.0))
    throw std::invalid_argument(section + ".min_height_m must be in [0, 10] m, got " + std::to_string(c.min_height_m));
  if (!(std::isfinite(c.height_noise_sigmas) && c.height_noise_sigmas >= 0.0 && c.height_noise_sigmas <= 100.0))
    throw std::invalid_argument(section + ".height_noise_sigmas must be in [0, 100], got " +
                                std::to_string(c.height_noise_sigmas));
}

double WaterLevelResult::level_at(double forward_m) const {
  if (!applied) return 0.0;
  const double f = std::clamp(forward_m, forward_lo, forward_hi);
  return std::clamp(c0 + f * (c1 + f * c2), 0.0, max_level_m);
}

WaterLevelCut WaterLevelCut::of(const WaterLevelResult& level, double epsilon_m) {
  return of(level, epsilon_m, epsilon_m, 1.0);
}

WaterLevelCut WaterLevelCut::of(const WaterLevelResult& level, double epsilon_m, double near_epsilon_m,
                                double epsilon_range_m) {
  WaterLevelCut cut;
  cut.epsilon_m = static_cast<float>(epsilon_m);
  cut.near_epsilon_m = static_cast<float>(std::min(near_epsilon_m, epsilon_m));
  cut.epsilon_slope = static_cast<float>(epsilon_m / epsilon_range_m);
  if (!level.applied) return cut;
  cut.c0 = static_cast<float>(level.c0);
  cut.c1 = static_cast<float>(level.c1);
  cut.c2 = static_cast<float>(level.c2);
  cut.forward_lo = static_cast<float>(level.forward_lo);
  cut.forward_hi = static_cast<float>(level.forward_hi);
  cut.max_level_m = static_cast<float>(level.max_level_m);
  return cut;
}

WaterLevelResult fit_water_level(const std::vector<Eigen::Vector3f>& plane_points, double max_forward_m,
                                 const WaterLevelOptions& options) {
  validate(options);
  WaterLevelResult result;
  result.max_level_m = options.max_level_m;
  if (!options.enabled || !(max_forward_m > 0.0)) return result;
  const auto n_bands = static_cast<std::size_t>(std::ceil(max_forward_m / options.band_m));
  // Per band, a histogram of the water points' heights in kBinM bins over (-window, window), in one pass.
  constexpr double kBinM = 0.001;
  const auto window = static_cast<float>(options.window_m);
  const auto n_bins = static_cast<std::size_t>(std::ceil(2.0 * options.window_m / kBinM));
  std::vector<std::uint32_t> histogram(n_bands * n_bins, 0);
  // Forward distances are summed in whole millimetres, in a register while consecutive points stay in one
  // band (they mostly do: a stereo cloud is in pixel order) and into the band's total when the band
  // changes. A running sum in the band's memory slot chained every point on the one before (store, load,
  // add: half the stage's time).
  std::vector<std::int64_t> forward_sum_mm(n_bands, 0);
  const auto inv_band = static_cast<float>(1.0 / options.band_m);
  const auto inv_bin = static_cast<float>(1.0 / kBinM);
  // Indices through int (both are small here): float -> unsigned 64-bit costs a branch and a fix-up on x86.
  const int bands_i = static_cast<int>(n_bands), bins_i = static_cast<int>(n_bins);
  int current = -1;
  std::int64_t run_mm = 0;
  const std::size_t step =
      options.max_points > 0 ? std::max<std::size_t>(1, plane_points.size() / static_cast<std::size_t>(options.max_points)) : 1;
  for (std::size_t i = 0; i < plane_points.size(); i += step) {
    const Eigen::Vector3f& q = plane_points[i];
    const float h = q.z(), f = q.y();
    if (!(std::abs(h) < window) || !(f >= 0.0f)) continue;
    const int b = static_cast<int>(f * inv_band);
    if (b >= bands_i) continue;
    const int bin = std::min(bins_i - 1, static_cast<int>((h + window) * inv_bin));
    ++histogram[static_cast<std::size_t>(b * bins_i + bin)];
    if (b != current) {
      if (current >= 0) forward_sum_mm[static_cast<std::size_t>(current)] += run_mm;
      current = b;
      run_mm = 0;
    }
    run_mm += static_cast<std::int64_t>(f * 1000.0f + 0.5f);
  }
  if (current >= 0) forward_sum_mm[static_cast<std::size_t>(current)] += run_mm;
  std::vector<int> count(n_bands, 0);
  for (std::size_t b = 0; b < n_bands; ++b) {
    for (std::size_t i = 0; i < n_bins; ++i) count[b] += static_cast<int>(histogram[b * n_bins + i]);
  }
  // The band's level: the mean height in the peak_window_m window that holds the most of its water
  // points (the water's peak). Obstacles' lower parts spread over the whole window_m and, unlike for a
  // median, do not shift it (a boat filling a band's view would).
  const auto peak_bins = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(options.peak_window_m / kBinM)), 1, n_bins);
  for (std::size_t b = 0; b < n_bands; ++b) {
    if (count[b] < options.min_band_points) continue;
    const std::uint32_t* hb = histogram.data() + b * n_bins;
    std::uint64_t in_window = 0, best = 0;
    std::size_t best_start = 0;
    for (std::size_t i = 0; i < n_bins; ++i) {
      in_window += hb[i];
      if (i >= peak_bins) in_window -= hb[i - peak_bins];
      if (i + 1 >= peak_bins && in_window > best) {
        best = in_window;
        best_start = i + 1 - peak_bins;
      }
    }
    double sum = 0.0;
    for (std::size_t i = best_start; i < best_start + peak_bins; ++i) sum += hb[i] * (static_cast<double>(i) + 0.5);
    const double level = -options.window_m + sum / static_cast<double>(std::max<std::uint64_t>(1, best)) * kBinM;
    result.bands.push_back({1e-3 * static_cast<double>(forward_sum_mm[b]) / count[b], level, count[b]});
  }
  if (result.bands.size() < 2) return result;
  // Weighted least squares, quadratic from three bands on (linear with two).
  const int terms = result.bands.size() >= 3 ? 3 : 2;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(result.bands.size()), terms);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(result.bands.size()));
  for (std::size_t i = 0; i < result.bands.size(); ++i) {
    const WaterLevelBand& band = result.bands[i];
    const double w = std::sqrt(std::min(static_cast<double>(band.points), options.max_band_weight));
    const auto r = static_cast<Eigen::Index>(i);
    a(r, 0) = w;
    a(r, 1) = w * band.forward_m;
    if (terms == 3) a(r, 2) = w * band.forward_m * band.forward_m;
    rhs(r) = w * band.level_m;
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(rhs);
  if (!c.allFinite()) return result;
  result.c0 = c(0);
  result.c1 = c(1);
  result.c2 = terms == 3 ? c(2) : 0.0;
  result.forward_lo = result.bands.front().forward_m;
  result.forward_hi = result.bands.back().forward_m;
  result.applied = true;
  return result;
}

}  // namespace tidewatch::surface
