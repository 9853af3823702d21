// atan2DegArray (math.hpp): atan2Deg over arrays, in SIMD lanes on x86-64 (atan2_lanes.hpp): 4 lanes
// with AVX2 where the CPU has it (math_avx2.cpp), else the 2 of SSE2, which every x86-64 CPU has.
// Measured: about 20 ns per scalar atan2Deg, 11 per SSE2 lane, 6 per AVX2 lane (docs/benchmarks/casebase.md).
#include "mforge/runtime/math.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MFORGE_ATAN2_LANES 1
#include "atan2_lanes.hpp"
#endif

namespace mforge::runtime {

#ifdef MFORGE_ATAN2_LANES
namespace simd {
void atan2DegAvx2(const double* y, const double* x, double* out, int n);  // math_avx2.cpp
}  // namespace simd

namespace {
using Atan2Array = void (*)(const double*, const double*, double*, int);
void atan2DegScalar(const double* y, const double* x, double* out, int n) {
  for (int i = 0; i < n; ++i) out[i] = atan2Deg(y[i], x[i]);
}
void atan2DegSse2(const double* y, const double* x, double* out, int n) { simd::atan2DegLoop<simd::Sse2>(y, x, out, n); }
Atan2Array pickAtan2Array() { return detail::atan2DegArrayLanes() == 4 ? simd::atan2DegAvx2 : atan2DegSse2; }
}  // namespace

void atan2DegArray(const double* y, const double* x, double* out, int n) {
  static const Atan2Array impl = pickAtan2Array();
  impl(y, x, out, n);
}

int detail::atan2DegArrayLanes() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") ? 4 : 2;
}

void detail::atan2DegArrayWith(int lanes, const double* y, const double* x, double* out, int n) {
  if (lanes == 4 && atan2DegArrayLanes() == 4) simd::atan2DegAvx2(y, x, out, n);
  else if (lanes == 2) atan2DegSse2(y, x, out, n);
  else atan2DegScalar(y, x, out, n);
}

#else

void atan2DegArray(const double* y, const double* x, double* out, int n) {
  for (int i = 0; i < n; ++i) out[i] = atan2Deg(y[i], x[i]);
}

int detail::atan2DegArrayLanes() { return 1; }

void detail::atan2DegArrayWith(int, const double* y, const double* x, double* out, int n) { atan2DegArray(y, x, out, n); }

#endif

}  // namespace mforge::runtime
