// atan2Deg in SIMD lanes (math_simd.cpp, math_avx2.cpp; x86-64 only). Private to the runtime's sources.
//
// Each lane performs exactly the IEEE operations atan2Deg (math.hpp) performs, in the same order — the
// same divisions, the same 13-step Horner series of atanKernel, the same additions of the reduction
// constants — so the results are bit-identical (runtime/tests/math_test.cpp compares them). Only the
// control flow differs: atan2Deg's branches (which argument is larger, whether the argument needs the
// tan(30 deg) reduction, the signs of x and y) become selects, so every lane pays for the reduction's
// division. That is still much cheaper than the scalar code, whose long dependent chains keep few
// atan2Deg in flight at once. Requires that no multiply-add is contracted into an FMA: the runtime
// builds with -ffp-contract=off, and neither instruction set used here has FMA.
#pragma once

#include <immintrin.h>

#include "mforge/runtime/math.hpp"

namespace mforge::runtime::simd {
// Internal linkage: each including source gets its own copies, so the -mavx2 source cannot lend its
// code to the other.
namespace {

using detail::kAtanSeries;
using detail::kSqrt3;
using detail::kTan15;

// One vector of atan2Deg, written once for every width: Ops names the vector type V and its operations.
template <class Ops>
inline typename Ops::V atan2DegLanes(typename Ops::V y, typename Ops::V x) {
  using V = typename Ops::V;
  const V zero = Ops::set(0.0), sign = Ops::set(-0.0);
  const V ax = Ops::andnot(sign, x), ay = Ops::andnot(sign, y);
  const V swap = Ops::gt(ay, ax);
  const V num = Ops::select(swap, ax, ay);
  // atan2Deg returns 0 for (0, 0) before dividing; here the lane divides by 1 instead (no 0 / 0) and
  // is set to 0 at the end.
  const V both_zero = Ops::band(Ops::eq(ax, zero), Ops::eq(ay, zero));
  const V den = Ops::select(both_zero, Ops::set(1.0), Ops::select(swap, ay, ax));
  const V t = Ops::div(num, den);
  const V reduce = Ops::gt(t, Ops::set(kTan15));
  const V reduced = Ops::div(Ops::sub(Ops::mul(Ops::set(kSqrt3), t), Ops::set(1.0)), Ops::add(Ops::set(kSqrt3), t));
  const V arg = Ops::select(reduce, reduced, t);
  // atanKernel, coefficient by coefficient.
  const V minus_z = Ops::bxor(Ops::mul(arg, arg), sign);
  V p = Ops::set(kAtanSeries[0]);
#pragma GCC unroll 12
  for (int k = 1; k < 13; ++k) p = Ops::add(Ops::mul(p, minus_z), Ops::set(kAtanSeries[k]));
  const V kernel = Ops::mul(arg, p);
  V a = Ops::select(reduce, Ops::add(Ops::set(kPi / 6.0), kernel), kernel);
  a = Ops::select(swap, Ops::sub(Ops::set(kPi / 2.0), a), a);
  a = Ops::select(Ops::lt(x, zero), Ops::sub(Ops::set(kPi), a), a);
  a = Ops::select(Ops::lt(y, zero), Ops::bxor(a, sign), a);
  return Ops::andnot(both_zero, Ops::mul(a, Ops::set(kRadToDeg)));
}

// The instruction sets' adapters: one row per operation atan2DegLanes uses, nothing else.
struct Sse2 {
  using V = __m128d;
  static constexpr int kWidth = 2;
  static V set(double v) { return _mm_set1_pd(v); }
  static V load(const double* p) { return _mm_loadu_pd(p); }
  static void store(double* p, V v) { _mm_storeu_pd(p, v); }
  static V add(V a, V b) { return _mm_add_pd(a, b); }
  static V sub(V a, V b) { return _mm_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm_mul_pd(a, b); }
  static V div(V a, V b) { return _mm_div_pd(a, b); }
  static V band(V a, V b) { return _mm_and_pd(a, b); }
  static V bxor(V a, V b) { return _mm_xor_pd(a, b); }
  static V andnot(V mask, V a) { return _mm_andnot_pd(mask, a); }
  static V gt(V a, V b) { return _mm_cmpgt_pd(a, b); }
  static V lt(V a, V b) { return _mm_cmplt_pd(a, b); }
  static V eq(V a, V b) { return _mm_cmpeq_pd(a, b); }
  static V select(V mask, V a, V b) { return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b)); }
};

// The same operations on 4 lanes. Only math_avx2.cpp, which compiles for AVX2, defines
// MFORGE_ATAN2_AVX2.
#ifdef MFORGE_ATAN2_AVX2
struct Avx2 {
  using V = __m256d;
  static constexpr int kWidth = 4;
  static V set(double v) { return _mm256_set1_pd(v); }
  static V load(const double* p) { return _mm256_loadu_pd(p); }
  static void store(double* p, V v) { _mm256_storeu_pd(p, v); }
  static V add(V a, V b) { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  static V div(V a, V b) { return _mm256_div_pd(a, b); }
  static V band(V a, V b) { return _mm256_and_pd(a, b); }
  static V bxor(V a, V b) { return _mm256_xor_pd(a, b); }
  static V andnot(V mask, V a) { return _mm256_andnot_pd(mask, a); }
  static V gt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static V lt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static V eq(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
  static V select(V mask, V a, V b) { return _mm256_blendv_pd(b, a, mask); }
};

#endif

// Full vectors; the last n % width values go through one more vector, padded with (0, 1).
template <class Ops>
inline void atan2DegLoop(const double* y, const double* x, double* out, int n) {
  int i = 0;
  for (; i + Ops::kWidth <= n; i += Ops::kWidth) Ops::store(out + i, atan2DegLanes<Ops>(Ops::load(y + i), Ops::load(x + i)));
  if (i == n) return;
  double ty[Ops::kWidth], tx[Ops::kWidth], to[Ops::kWidth];
  for (int k = 0; k < Ops::kWidth; ++k) {
    ty[k] = i + k < n ? y[i + k] : 0.0;
    tx[k] = i + k < n ? x[i + k] : 1.0;
  }
  Ops::store(to, atan2DegLanes<Ops>(Ops::load(ty), Ops::load(tx)));
  for (int k = 0; i + k < n; ++k) out[i + k] = to[k];
}

}  // namespace
}  // namespace mforge::runtime::simd
