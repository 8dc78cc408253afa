#pragma once
// Deterministic hashing, value noise and fast sin/cos shared by the maritime renderer's scene, tracing and
// drawing (internal to src/tidewatch/sim; every texture is a function of a point and a seed).
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace tidewatch::sim::maritime {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGravity = 9.81;

// ---- deterministic hashing and value noise -------------------------------------------------------
inline std::uint32_t mix32(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352dU;
  h ^= h >> 15;
  h *= 0x846ca68bU;
  h ^= h >> 16;
  return h;
}
inline std::uint32_t hash2(std::int32_t x, std::int32_t y, std::uint32_t seed) {
  return mix32((static_cast<std::uint32_t>(x) * 0x8da6b343U) ^ (static_cast<std::uint32_t>(y) * 0xd8163841U) ^ seed);
}
inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t seed) {
  return hash2(x, y, mix32(static_cast<std::uint32_t>(z) * 0xc2b2ae3dU ^ seed));
}
inline double unit(std::uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }
inline double fade(double t) { return t * t * (3.0 - 2.0 * t); }


/// Value noise in [0, 1) on the unit lattice.
inline double value_noise2(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  const double tx = fade(x - fx), ty = fade(y - fy);
  const double a = unit(hash2(ix, iy, seed)), b = unit(hash2(ix + 1, iy, seed));
  const double c = unit(hash2(ix, iy + 1, seed)), d = unit(hash2(ix + 1, iy + 1, seed));
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

inline double value_noise3(double x, double y, double z, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy), iz = static_cast<std::int32_t>(fz);
  const double tx = fade(x - fx), ty = fade(y - fy), tz = fade(z - fz);
  double layer[2];
  for (int k = 0; k < 2; ++k) {
    const double a = unit(hash3(ix, iy, iz + k, seed)), b = unit(hash3(ix + 1, iy, iz + k, seed));
    const double c = unit(hash3(ix, iy + 1, iz + k, seed)), d = unit(hash3(ix + 1, iy + 1, iz + k, seed));
    const double ab = a + (b - a) * tx, cd = c + (d - c) * tx;
    layer[k] = ab + (cd - ab) * ty;
  }
  return layer[0] + (layer[1] - layer[0]) * tz;
}


/// sin and cos to about 1e-9 (range reduction to [-pi/2, pi/2] and Taylor polynomials); the waves call
/// this a dozen times per pixel, where libm's sincos dominated the render time.
inline void fast_sincos(double x, double& s, double& c) {
  constexpr double kTwoPi = 2.0 * kPi, kInvTwoPi = 1.0 / (2.0 * kPi), kHalfPi = 0.5 * kPi;
  x -= kTwoPi * std::nearbyint(x * kInvTwoPi);  // [-pi, pi]
  double sign_c = 1.0;
  if (x > kHalfPi) {
    x = kPi - x;
    sign_c = -1.0;
  } else if (x < -kHalfPi) {
    x = -kPi - x;
    sign_c = -1.0;
  }
  const double x2 = x * x;
  s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 + x2 / 6227020800.0))))));
  c = sign_c * (1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 + x2 / 479001600.0))))));
}

inline double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

inline cv::Vec3d lerp(const cv::Vec3d& a, const cv::Vec3d& b, double t) { return a + (b - a) * t; }

}  // namespace tidewatch::sim::maritime
