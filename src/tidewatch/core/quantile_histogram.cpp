#include "tidewatch/core/quantile_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tidewatch {

QuantileHistogram::QuantileHistogram(double min_value, double max_value, double relative_resolution)
    : min_value_(min_value), max_value_(max_value) {
  if (!(min_value > 0.0) || !(max_value > min_value) || !std::isfinite(max_value) ||
      !(relative_resolution > 0.0 && relative_resolution <= 1.0)) {
    throw std::invalid_argument("quantile histogram: expected 0 < min_value < max_value and a resolution in (0, 1]; got " +
                                std::to_string(min_value) + ", " + std::to_string(max_value) + ", " +
                                std::to_string(relative_resolution));
  }
  log_step_ = std::log1p(relative_resolution);
  const auto steps = static_cast<std::size_t>(std::ceil(std::log(max_value / min_value) / log_step_));
  bins_.assign(steps + 2, 0);  // underflow, the logarithmic bins, overflow
}

void QuantileHistogram::add(double value) {
  if (!std::isfinite(value) || value < 0.0) {
    ++rejected_;
    return;
  }
  std::size_t bin = 0;
  if (value >= max_value_) {
    bin = bins_.size() - 1;
  } else if (value >= min_value_) {
    const double i = std::floor(std::log(value / min_value_) / log_step_);
    bin = std::min(bins_.size() - 2, static_cast<std::size_t>(i) + 1);
  }
  ++bins_[bin];
  ++count_;
}

double QuantileHistogram::quantile(double q) const {
  if (count_ == 0) return 0.0;
  const double qc = std::clamp(std::isfinite(q) ? q : 0.5, 0.0, 1.0);
  const auto rank = std::min(count_ - 1, static_cast<std::uint64_t>(std::floor(qc * static_cast<double>(count_))));
  return value_at_rank(rank);
}

double QuantileHistogram::value_at_rank(std::uint64_t rank) const {
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen <= rank) continue;
    if (i == 0) return 0.0;
    if (i == bins_.size() - 1) return max_value_;
    // Bin i spans [min (1+r)^(i-1), min (1+r)^i): its geometric centre.
    return min_value_ * std::exp((static_cast<double>(i) - 0.5) * log_step_);
  }
  return max_value_;
}

}  // namespace tidewatch
