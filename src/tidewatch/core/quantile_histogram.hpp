#pragma once
// Quantiles (the median of per-frame times, say) of an endless stream of non-negative values in fixed
// memory. A run over a camera never ends, so keeping every per-frame time to take the median at the end
// grows without bound (100,000 frames x 9 stage timers = 7 MB); this histogram does not grow at all.
//
// Bins are logarithmic: bin i >= 1 holds [min_value (1 + r)^(i-1), min_value (1 + r)^i), so a reported
// quantile (the geometric centre of its bin) is within a factor (1 + r)^(1/2) of the exact order
// statistic -- 0.25 % for the default r = 0.005. Values below min_value go to bin 0 and are reported as
// 0; values at or above max_value go to the last bin and are reported as max_value. Non-finite and
// negative values are counted apart (rejected()) and never reported.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tidewatch {

class QuantileHistogram {
 public:
  /// Throws std::invalid_argument unless 0 < min_value < max_value and 0 < relative_resolution <= 1.
  explicit QuantileHistogram(double min_value = 1e-4, double max_value = 1e6, double relative_resolution = 0.005);

  void add(double value);
  /// The element of rank min(floor(q count), count - 1) (0-based) of the sorted values, q in [0, 1]
  /// (clamped); 0 when empty.
  double quantile(double q) const;
  /// quantile(0.5): the upper median, the element std::nth_element(v.begin(), v.begin() + v.size() / 2,
  /// v.end()) picks.
  double median() const { return quantile(0.5); }
  std::uint64_t count() const { return count_; }
  std::uint64_t rejected() const { return rejected_; }
  std::size_t bin_count() const { return bins_.size(); }

 private:
  double value_at_rank(std::uint64_t rank) const;
  double min_value_;
  double max_value_;
  double log_step_;
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace tidewatch
