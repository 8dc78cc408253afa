#pragma once
// Byte-to-byte table lookups over a row. With AVX-512 VBMI (checked at run time) 64 lookups take four
// instructions (two 128-entry permutes, a sign-bit mask, a blend); elsewhere a plain loop.
#include <cstdint>

namespace tidewatch::image {

/// dst[i] = table[src[i]], i < n.
void lut_u8(const std::uint8_t* src, int n, const std::uint8_t* table, std::uint8_t* dst);

/// dst[i] = min(table_a[a[i]], table_b[b[i]]), i < n.
void lut_min2_u8(const std::uint8_t* a, const std::uint8_t* b, int n, const std::uint8_t* table_a,
                 const std::uint8_t* table_b, std::uint8_t* dst);

/// "avx512vbmi" or "scalar": the path the two functions take on this CPU.
const char* lut_u8_isa();

}  // namespace tidewatch::image
