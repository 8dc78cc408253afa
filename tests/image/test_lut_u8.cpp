// Row table lookups against a plain loop, over lengths around the 64-byte block and random tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <random>
#include <vector>

#include "tidewatch/image/lut_u8.hpp"

namespace tidewatch::image {
namespace {

TEST(LutU8, EqualsPlainLookupsAtEveryLength) {
  std::cout << "[ lookup path: " << lut_u8_isa() << " ]\n";
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int n : {0, 1, 5, 63, 64, 65, 127, 128, 200, 640, 1279}) {
    std::vector<std::uint8_t> a(static_cast<std::size_t>(n)), b(a.size()), ta(256), tb(256), out(a.size()), out2(a.size());
    for (auto& v : a) v = static_cast<std::uint8_t>(byte(rng));
    for (auto& v : b) v = static_cast<std::uint8_t>(byte(rng));
    for (auto& v : ta) v = static_cast<std::uint8_t>(byte(rng));
    for (auto& v : tb) v = static_cast<std::uint8_t>(byte(rng));
    if (n > 3) a[0] = 0, a[1] = 127, a[2] = 128, a[3] = 255;  // the two halves' edges
    lut_u8(a.data(), n, ta.data(), out.data());
    lut_min2_u8(a.data(), b.data(), n, ta.data(), tb.data(), out2.data());
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      ASSERT_EQ(out[k], ta[a[k]]) << "n " << n << " i " << i;
      ASSERT_EQ(out2[k], std::min(ta[a[k]], tb[b[k]])) << "n " << n << " i " << i;
    }
  }
}

}  // namespace
}  // namespace tidewatch::image
