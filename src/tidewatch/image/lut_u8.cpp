#include "tidewatch/image/lut_u8.hpp"

#include <algorithm>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#define TIDEWATCH_HAVE_VBMI_PATH 1
#endif

namespace tidewatch::image {
namespace {

#ifdef TIDEWATCH_HAVE_VBMI_PATH
// The 256-entry table as four 64-byte registers; a lookup = entries 0-127 and 128-255 by two permutes,
// chosen by the index's top bit.
struct Table512 {
  __m512i q0, q1, q2, q3;
};
__attribute__((target("avx512f,avx512bw,avx512vbmi"))) inline Table512 load_table(const std::uint8_t* t) {
  return {_mm512_loadu_si512(t), _mm512_loadu_si512(t + 64), _mm512_loadu_si512(t + 128), _mm512_loadu_si512(t + 192)};
}
__attribute__((target("avx512f,avx512bw,avx512vbmi"))) inline __m512i lookup(const Table512& t, __m512i idx) {
  const __m512i lo = _mm512_permutex2var_epi8(t.q0, idx, t.q1);
  const __m512i hi = _mm512_permutex2var_epi8(t.q2, idx, t.q3);
  return _mm512_mask_blend_epi8(_mm512_movepi8_mask(idx), lo, hi);
}
__attribute__((target("avx512f,avx512bw,avx512vbmi"))) void lut_vbmi(const std::uint8_t* src, int n, const std::uint8_t* table,
                                                                   std::uint8_t* dst) {
  const Table512 t = load_table(table);
  int i = 0;
  for (; i + 64 <= n; i += 64) _mm512_storeu_si512(dst + i, lookup(t, _mm512_loadu_si512(src + i)));
  for (; i < n; ++i) dst[i] = table[src[i]];
}
__attribute__((target("avx512f,avx512bw,avx512vbmi"))) void lut_min2_vbmi(const std::uint8_t* a, const std::uint8_t* b, int n,
                                                                        const std::uint8_t* ta, const std::uint8_t* tb,
                                                                        std::uint8_t* dst) {
  const Table512 qa = load_table(ta), qb = load_table(tb);
  int i = 0;
  for (; i + 64 <= n; i += 64) {
    const __m512i va = lookup(qa, _mm512_loadu_si512(a + i));
    const __m512i vb = lookup(qb, _mm512_loadu_si512(b + i));
    _mm512_storeu_si512(dst + i, _mm512_min_epu8(va, vb));
  }
  for (; i < n; ++i) dst[i] = std::min(ta[a[i]], tb[b[i]]);
}
#endif

bool have_vbmi() {
#ifdef TIDEWATCH_HAVE_VBMI_PATH
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vbmi");
  }();
  return yes;
#else
  return false;
#endif
}

}  // namespace

void lut_u8(const std::uint8_t* src, int n, const std::uint8_t* table, std::uint8_t* dst) {
#ifdef TIDEWATCH_HAVE_VBMI_PATH
  if (have_vbmi()) {
    lut_vbmi(src, n, table, dst);
    return;
  }
#endif
  for (int i = 0; i < n; ++i) dst[i] = table[src[i]];
}

void lut_min2_u8(const std::uint8_t* a, const std::uint8_t* b, int n, const std::uint8_t* table_a,
                 const std::uint8_t* table_b, std::uint8_t* dst) {
#ifdef TIDEWATCH_HAVE_VBMI_PATH
  if (have_vbmi()) {
    lut_min2_vbmi(a, b, n, table_a, table_b, dst);
    return;
  }
#endif
  for (int i = 0; i < n; ++i) dst[i] = std::min(table_a[a[i]], table_b[b[i]]);
}

const char* lut_u8_isa() { return have_vbmi() ? "avx512vbmi" : "scalar"; }

}  // namespace tidewatch::image
