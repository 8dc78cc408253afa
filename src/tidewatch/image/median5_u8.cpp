#include "tidewatch/image/median5_u8.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace tidewatch::image {
namespace {

struct Comparator {
  int first, second;
};
struct Network {
  std::array<Comparator, 200> c{};
  int size = 0;
};

// Batcher's odd-even merge sort for n a power of two (comparators in execution order).
constexpr void odd_even_merge(Network& net, int lo, int n, int r) {
  const int step = r * 2;
  if (step < n) {
    odd_even_merge(net, lo, n, step);
    odd_even_merge(net, lo + r, n, step);
    for (int i = lo + r; i + r < lo + n; i += step) net.c[net.size++] = {i, i + r};
  } else {
    net.c[net.size++] = {lo, lo + r};
  }
}
constexpr void odd_even_sort(Network& net, int lo, int n) {
  if (n > 1) {
    odd_even_sort(net, lo, n / 2);
    odd_even_sort(net, lo + n / 2, n / 2);
    odd_even_merge(net, lo, n, 1);
  }
}

// Sort 32, drop comparators that touch inputs 25..31 (treated as +infinity, they never move a value
// below them), then keep, going backwards, only comparators that feed position 12.
constexpr Network median_of_25() {
  Network sort32;
  odd_even_sort(sort32, 0, 32);
  bool needed[25] = {};
  needed[12] = true;
  Network backwards;
  for (int k = sort32.size - 1; k >= 0; --k) {
    const Comparator c = sort32.c[static_cast<std::size_t>(k)];
    if (c.second >= 25) continue;
    if (needed[c.first] || needed[c.second]) {
      backwards.c[static_cast<std::size_t>(backwards.size++)] = c;
      needed[c.first] = needed[c.second] = true;
    }
  }
  Network out;
  for (int k = backwards.size - 1; k >= 0; --k) out.c[static_cast<std::size_t>(out.size++)] = backwards.c[static_cast<std::size_t>(k)];
  return out;
}

constexpr Network kMedian25 = median_of_25();
static_assert(kMedian25.size == 113, "the pruned median-of-25 network has 113 comparators");

template <int A, int B>
__attribute__((always_inline)) inline void order(std::uint8_t* v) {
  const std::uint8_t a = v[A], b = v[B];
  v[A] = std::min(a, b);
  v[B] = std::max(a, b);
}
template <std::size_t... K>
__attribute__((always_inline)) inline void run_network(std::uint8_t* v, std::index_sequence<K...>) {
  (order<kMedian25.c[K].first, kMedian25.c[K].second>(v), ...);
}

// One output row from the padded image (row y of the output = padded rows y..y+4).
__attribute__((always_inline)) inline void median_row_body(const std::uint8_t* p, long stride, int n, std::uint8_t* out) {
  for (int x = 0; x < n; ++x) {
    std::uint8_t v[25];
    for (int dy = 0; dy < 5; ++dy)
      for (int dx = 0; dx < 5; ++dx) v[dy * 5 + dx] = p[dy * stride + x + dx];
    run_network(v, std::make_index_sequence<static_cast<std::size_t>(kMedian25.size)>{});
    out[x] = v[12];
  }
}

using RowFn = void (*)(const std::uint8_t*, long, int, std::uint8_t*);

void median_row_sse2(const std::uint8_t* p, long stride, int n, std::uint8_t* out) { median_row_body(p, stride, n, out); }
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target("avx2"))) void median_row_avx2(const std::uint8_t* p, long stride, int n, std::uint8_t* out) {
  median_row_body(p, stride, n, out);
}
__attribute__((target("avx512bw,avx512vl"))) void median_row_avx512(const std::uint8_t* p, long stride, int n,
                                                                    std::uint8_t* out) {
  median_row_body(p, stride, n, out);
}
#endif

struct Dispatch {
  RowFn fn;
  const char* isa;
};
// Chosen once from the CPU (like an ifunc; target_clones cannot name AVX-512BW on GCC 12).
Dispatch pick() {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl")) return {median_row_avx512, "avx512bw"};
  if (__builtin_cpu_supports("avx2")) return {median_row_avx2, "avx2"};
#endif
  return {median_row_sse2, "sse2"};
}
const Dispatch& dispatch() {
  static const Dispatch d = pick();
  return d;
}

}  // namespace

std::vector<std::pair<int, int>> median25_network() {
  std::vector<std::pair<int, int>> out;
  for (int k = 0; k < kMedian25.size; ++k) out.emplace_back(kMedian25.c[static_cast<std::size_t>(k)].first, kMedian25.c[static_cast<std::size_t>(k)].second);
  return out;
}

const char* median_5x5_isa() { return dispatch().isa; }

void median_5x5_u8(const cv::Mat& src, cv::Mat& dst, Median5Buffers* buffers) {
  if (src.type() != CV_8UC1) throw std::invalid_argument("median_5x5_u8: expected CV_8UC1 input");
  if (src.empty()) {
    dst.release();
    return;
  }
  Median5Buffers local;
  Median5Buffers& b = buffers ? *buffers : local;
  cv::copyMakeBorder(src, b.padded, 2, 2, 2, 2, cv::BORDER_REPLICATE);
  dst.create(src.size(), CV_8UC1);
  const RowFn fn = dispatch().fn;
  const long stride = static_cast<long>(b.padded.step);
  for (int y = 0; y < src.rows; ++y) fn(b.padded.ptr<std::uint8_t>(y), stride, src.cols, dst.ptr<std::uint8_t>(y));
}

}  // namespace tidewatch::image
