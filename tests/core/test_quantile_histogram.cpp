// QuantileHistogram against the exact order statistics of the same values (sorted copies).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tidewatch/core/quantile_histogram.hpp"

namespace tidewatch {
namespace {

double exact_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size()))));
  return v[rank];
}

TEST(QuantileHistogram, WithinHalfABinOfTheExactOrderStatistic) {
  std::mt19937_64 rng(7);
  for (double r : {0.005, 0.02}) {
    for (int n : {1, 2, 3, 10, 101, 5000}) {
      std::lognormal_distribution<double> times_ms(std::log(20.0), 0.8);
      QuantileHistogram h(1e-4, 1e6, r);
      std::vector<double> v;
      for (int i = 0; i < n; ++i) {
        v.push_back(times_ms(rng));
        h.add(v.back());
      }
      ASSERT_EQ(h.count(), static_cast<std::uint64_t>(n));
      for (double q : {0.0, 0.1, 0.5, 0.9, 0.99, 1.0}) {
        const double exact = exact_quantile(v, q);
        const double got = h.quantile(q);
        EXPECT_LE(std::abs(std::log(got / exact)), 0.5 * std::log1p(r) + 1e-9)
            << "n " << n << " q " << q << " r " << r << ": " << got << " vs " << exact;
      }
      // The median is the upper median, as std::nth_element at size / 2 picks it.
      std::vector<double> w = v;
      std::nth_element(w.begin(), w.begin() + static_cast<long>(w.size() / 2), w.end());
      EXPECT_LE(std::abs(std::log(h.median() / w[w.size() / 2])), 0.5 * std::log1p(r) + 1e-9);
    }
  }
}

TEST(QuantileHistogram, FixedMemoryWhateverTheCount) {
  QuantileHistogram h;
  const std::size_t bins = h.bin_count();
  EXPECT_LT(bins * sizeof(std::uint64_t), 64u * 1024u);
  for (int i = 0; i < 1000000; ++i) h.add(0.01 * (i % 5000));
  EXPECT_EQ(h.bin_count(), bins);
  EXPECT_EQ(h.count(), 1000000u);
}

TEST(QuantileHistogram, EdgesAndBadValues) {
  QuantileHistogram h(1.0, 100.0, 0.01);
  EXPECT_EQ(h.median(), 0.0);  // empty
  h.add(0.0);
  h.add(0.5);
  EXPECT_EQ(h.median(), 0.0);  // below min_value: reported as 0
  h.add(1e9);
  h.add(1e9);
  h.add(1e9);
  EXPECT_EQ(h.median(), 100.0);  // at or above max_value: reported as max_value
  h.add(std::numeric_limits<double>::quiet_NaN());
  h.add(-1.0);
  h.add(std::numeric_limits<double>::infinity());
  EXPECT_EQ(h.count(), 5u);
  EXPECT_EQ(h.rejected(), 3u);
  EXPECT_THROW(QuantileHistogram(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(QuantileHistogram(2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(QuantileHistogram(1.0, 2.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch
