#pragma once
// TIDEWATCH_CLONE_AVX2: put before a hot, auto-vectorisable function to have GCC compile it twice, for
// the x86-64 baseline (SSE2, what Debian's packages target) and for AVX2, and pick one at load time from
// the CPU (an ifunc resolver). AVX2 alone does not enable FMA contraction, so both versions give
// bit-identical floating-point results; only the vector width differs. Elsewhere (other compilers or
// CPUs) the macro is empty and the one portable version is built.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define TIDEWATCH_CLONE_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define TIDEWATCH_CLONE_AVX2
#endif
