// Depth fingerprint (section 3.4) and Hellinger distance (Eq. 2).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "tidewatch/tracking/fingerprint.hpp"

namespace tidewatch::tracking {
namespace {

/// Obvious reference: explicit bin edges, linear search.
std::vector<double> reference_histogram(const std::vector<float>& depths, double w, double range, bool clamp) {
  const int n = std::max(1, static_cast<int>(std::ceil(2.0 * range / w - 1e-9)));
  std::vector<double> h(static_cast<std::size_t>(n), 0.0);
  double mean = 0.0;
  int finite = 0;
  for (float z : depths) {
    if (std::isfinite(z)) {
      mean += z;
      ++finite;
    }
  }
  if (finite == 0) return h;
  mean /= finite;
  int used = 0;
  for (float z : depths) {
    if (!std::isfinite(z)) continue;
    const double rel = z - mean;
    if (!clamp && (rel < -range || rel > range)) continue;
    int bin = -1;
    for (int i = 0; i < n; ++i) {
      const double lo = -range + i * w;
      const double hi = lo + w;
      if (rel >= lo && rel < hi) bin = i;
    }
    if (bin < 0) bin = rel < 0 ? 0 : n - 1;  // beyond the outer edges: clamp
    h[static_cast<std::size_t>(bin)] += 1.0;
    ++used;
  }
  if (used > 0) {
    for (double& v : h) v /= used;
  }
  return h;
}

DepthFingerprint from_bins(std::vector<double> bins) {
  DepthFingerprint f;
  f.bins = std::move(bins);
  f.bin_width_m = 1.0;
  f.range_m = static_cast<double>(f.bins.size()) / 2.0;
  f.point_count = 10;
  return f;
}

TEST(DepthFingerprint, HandComputedBins) {
  FingerprintOptions o;
  o.bin_width_m = 1.0;
  o.range_m = 2.0;
  // Mean 10; relative depths -1, 0, 1 -> bins [-2,-1) [-1,0) [0,1) [1,2).
  const DepthFingerprint f = make_depth_fingerprint({9.0f, 10.0f, 11.0f}, o);
  ASSERT_EQ(f.bins.size(), 4u);
  EXPECT_DOUBLE_EQ(f.bins[0], 0.0);
  EXPECT_DOUBLE_EQ(f.bins[1], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.bins[2], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.bins[3], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.mean_depth_m, 10.0);
  EXPECT_EQ(f.point_count, 3);
}

TEST(DepthFingerprint, ClampOrIgnoreOutsideRange) {
  FingerprintOptions o;
  o.bin_width_m = 1.0;
  o.range_m = 2.0;
  std::vector<float> d(9, 10.0f);
  d.push_back(20.0f);  // mean 11: nine points at -1, one at +9
  const DepthFingerprint clamped = make_depth_fingerprint(d, o);
  EXPECT_DOUBLE_EQ(clamped.bins[1], 0.9);
  EXPECT_DOUBLE_EQ(clamped.bins[3], 0.1);
  EXPECT_EQ(clamped.point_count, 10);
  o.clamp_outside = false;
  const DepthFingerprint ignored = make_depth_fingerprint(d, o);
  EXPECT_DOUBLE_EQ(ignored.bins[1], 1.0);
  EXPECT_DOUBLE_EQ(ignored.bins[3], 0.0);
  EXPECT_EQ(ignored.point_count, 9);
}

TEST(DepthFingerprint, MatchesReferenceOverGrid) {
  std::mt19937 rng(7);
  for (double w : {0.05, 0.1, 0.25, 0.3, 1.0}) {
    for (double range : {0.5, 1.0, 2.0, 3.7}) {
      for (bool clamp : {true, false}) {
        for (int trial = 0; trial < 5; ++trial) {
          std::normal_distribution<float> depth(15.0f, 0.3f + 0.5f * trial);
          std::vector<float> d(1 + 40 * trial);
          for (float& z : d) z = depth(rng);
          FingerprintOptions o;
          o.bin_width_m = w;
          o.range_m = range;
          o.clamp_outside = clamp;
          const DepthFingerprint f = make_depth_fingerprint(d, o);
          const std::vector<double> ref = reference_histogram(d, w, range, clamp);
          ASSERT_EQ(f.bins.size(), ref.size());
          for (std::size_t i = 0; i < ref.size(); ++i) {
            ASSERT_NEAR(f.bins[i], ref[i], 1e-12) << "w " << w << " range " << range << " bin " << i;
          }
          const double sum = std::accumulate(f.bins.begin(), f.bins.end(), 0.0);
          if (f.empty()) {
            EXPECT_EQ(sum, 0.0);
          } else {
            EXPECT_NEAR(sum, 1.0, 1e-12);
          }
        }
      }
    }
  }
}

TEST(DepthFingerprint, ShiftInvariant) {
  FingerprintOptions o;
  o.bin_width_m = 0.2;
  o.range_m = 1.5;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> near_obj, far_obj;
  for (int i = 0; i < 200; ++i) {
    // Multiples of 1/8 so both sets have exactly the same relative depths in float.
    const float rel = std::round(u(rng) * 8.0f) / 8.0f;
    near_obj.push_back(4.0f + rel);
    far_obj.push_back(16.0f + rel);
  }
  const DepthFingerprint a = make_depth_fingerprint(near_obj, o);
  const DepthFingerprint b = make_depth_fingerprint(far_obj, o);
  EXPECT_NEAR(a.mean_depth_m + 12.0, b.mean_depth_m, 1e-9);
  ASSERT_EQ(a.bins.size(), b.bins.size());
  for (std::size_t i = 0; i < a.bins.size(); ++i) EXPECT_NEAR(a.bins[i], b.bins[i], 1e-12) << i;
  EXPECT_NEAR(hellinger_distance(a, b), 0.0, 1e-9);
}

TEST(DepthFingerprint, EmptyAndNonFinite) {
  FingerprintOptions o;
  const DepthFingerprint e = make_depth_fingerprint({}, o);
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(e.bins.size(), static_cast<std::size_t>(o.bin_count()));
  const DepthFingerprint nan_only = make_depth_fingerprint({std::nanf(""), INFINITY}, o);
  EXPECT_TRUE(nan_only.empty());
  const DepthFingerprint some = make_depth_fingerprint({std::nanf(""), 5.0f, 5.0f}, o);
  EXPECT_EQ(some.point_count, 2);
  EXPECT_DOUBLE_EQ(some.mean_depth_m, 5.0);
  EXPECT_DOUBLE_EQ(hellinger_distance(e, nan_only), 0.0);
  EXPECT_DOUBLE_EQ(hellinger_distance(e, some), 1.0);
  EXPECT_DOUBLE_EQ(hellinger_distance(some, e), 1.0);
}

TEST(DepthFingerprint, BinCountAndValidation) {
  FingerprintOptions o;
  o.bin_width_m = 0.3;
  o.range_m = 1.0;
  EXPECT_EQ(o.bin_count(), 7);  // ceil(2 / 0.3)
  o.bin_width_m = 0.5;
  EXPECT_EQ(o.bin_count(), 4);
  o.bin_width_m = 0.0;
  EXPECT_THROW(make_depth_fingerprint({1.0f}, o), std::invalid_argument);
  o.bin_width_m = 0.1;
  o.range_m = -1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(Hellinger, IdenticalDisjointAndHandComputed) {
  EXPECT_DOUBLE_EQ(hellinger_distance(from_bins({0.25, 0.25, 0.5, 0.0}), from_bins({0.25, 0.25, 0.5, 0.0})), 0.0);
  EXPECT_DOUBLE_EQ(hellinger_distance(from_bins({0.5, 0.5, 0.0, 0.0}), from_bins({0.0, 0.0, 0.3, 0.7})), 1.0);
  // (sqrt .36 - sqrt .64)^2 * 2 = 0.08; H = sqrt(0.08) / sqrt(2) = 0.2.
  EXPECT_NEAR(hellinger_distance(from_bins({0.36, 0.64}), from_bins({0.64, 0.36})), 0.2, 1e-12);
  // 0 + 0.5 + 0.5 = 1; H = 1 / sqrt(2).
  EXPECT_NEAR(hellinger_distance(from_bins({0.5, 0.5, 0.0, 0.0}), from_bins({0.5, 0.0, 0.5, 0.0})),
              1.0 / std::sqrt(2.0), 1e-12);
}

TEST(Hellinger, SymmetricBoundedAndLayoutChecked) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int t = 0; t < 200; ++t) {
    std::vector<double> p(6), q(6);
    for (auto* v : {&p, &q}) {
      double s = 0;
      for (double& x : *v) s += (x = u(rng) < 0.3 ? 0.0 : u(rng));
      if (s == 0) (*v)[0] = s = 1.0;
      for (double& x : *v) x /= s;
    }
    const double h = hellinger_distance(from_bins(p), from_bins(q));
    EXPECT_GE(h, 0.0);
    EXPECT_LE(h, 1.0);
    EXPECT_DOUBLE_EQ(h, hellinger_distance(from_bins(q), from_bins(p)));
    // Eq. 2 equals sqrt(1 - Bhattacharyya coefficient) for normalised histograms.
    double bc = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) bc += std::sqrt(p[i] * q[i]);
    EXPECT_NEAR(h, std::sqrt(std::max(0.0, 1.0 - bc)), 1e-9);
  }
  EXPECT_THROW(hellinger_distance(from_bins({1.0, 0.0}), from_bins({1.0, 0.0, 0.0, 0.0})), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::tracking
