// The AVX2 instantiation of atan2_lanes.hpp. math_simd.cpp calls it only on CPUs that report AVX2.
//
// The instruction set is enabled here by a pragma rather than by a compiler flag, so the emitted
// robot project (one compiler line for every source) builds it too. Everything included before the
// pragma — the standard and intrinsic headers and math.hpp with its inline functions — is compiled
// for the baseline as everywhere else; only the lanes below, in an unnamed namespace, are AVX2 code.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#include "mforge/runtime/math.hpp"

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif

#define MFORGE_ATAN2_AVX2 1
#include "atan2_lanes.hpp"

namespace mforge::runtime::simd {
void atan2DegAvx2(const double* y, const double* x, double* out, int n) { atan2DegLoop<Avx2>(y, x, out, n); }
}  // namespace mforge::runtime::simd

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif
