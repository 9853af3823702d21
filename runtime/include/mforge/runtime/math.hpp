// Portable, deterministic math for the runtime: a 2-D vector and sin/cos/atan2 in degrees implemented
// here (not libm), so every platform that follows IEEE-754 double arithmetic (x86-64, aarch64) computes
// bit-identical results. Only IEEE-exact operations are taken from the standard library: sqrt, floor,
// fabs. Build with -ffp-contract=off (the runtime target does) so no fused multiply-add changes rounding.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace mforge::runtime {

// MissionLab's constants (PRIMITIVES.md §0).
constexpr double kGtInfinity = 1e12;
constexpr double kEpsZero = 1e-5;
constexpr int kIntInfinity = 10000000;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  constexpr Vec2() = default;
  constexpr Vec2(double ax, double ay) : x(ax), y(ay) {}
  constexpr Vec2 operator+(Vec2 o) const { return Vec2(x + o.x, y + o.y); }
  constexpr Vec2 operator-(Vec2 o) const { return Vec2(x - o.x, y - o.y); }
  constexpr Vec2 operator-() const { return Vec2(-x, -y); }
  constexpr Vec2 operator*(double k) const { return Vec2(x * k, y * k); }
  Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  constexpr bool operator==(Vec2 o) const { return x == o.x && y == o.y; }
  constexpr bool operator!=(Vec2 o) const { return !(*this == o); }
};

inline bool isFinite(double v) { return v - v == 0.0; }  // false for NaN and +-inf
inline bool isFinite(Vec2 v) { return isFinite(v.x) && isFinite(v.y); }

// Plain Euclidean length (IEEE sqrt).
inline double norm(Vec2 v) { return std::sqrt(v.x * v.x + v.y * v.y); }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }

// MissionLab's 2-D length helper: 0 whenever the squared length is below EPS_ZERO (|v| < ~0.0032).
inline double mlLength(Vec2 v) {
  double sq = v.x * v.x + v.y * v.y;
  return sq < kEpsZero ? 0.0 : std::sqrt(sq);
}

// MissionLab's 2-D normaliser: (0, 0) for vectors the length helper calls 0.
inline Vec2 mlUnit(Vec2 v) {
  double l = mlLength(v);
  if (l == 0.0) return Vec2();
  return Vec2(v.x / l, v.y / l);
}

namespace detail {
// sin and cos on [-pi/4, pi/4] (Taylor series to x^17 / x^18; truncation error < 1e-19).
inline double sinKernel(double x) {
  double z = x * x;
  double p = -1.0 / 355687428096000.0;                 // -1/17!
  p = p * z + 1.0 / 1307674368000.0;                   // 1/15!
  p = p * z - 1.0 / 6227020800.0;                      // -1/13!
  p = p * z + 1.0 / 39916800.0;                        // 1/11!
  p = p * z - 1.0 / 362880.0;                          // -1/9!
  p = p * z + 1.0 / 5040.0;                            // 1/7!
  p = p * z - 1.0 / 120.0;                             // -1/5!
  p = p * z + 1.0 / 6.0;                               // 1/3!
  return x - x * z * p;
}
inline double cosKernel(double x) {
  double z = x * x;
  double p = 1.0 / 6402373705728000.0;                 // 1/18!
  p = p * z - 1.0 / 20922789888000.0;                  // -1/16!
  p = p * z + 1.0 / 87178291200.0;                     // 1/14!
  p = p * z - 1.0 / 479001600.0;                       // -1/12!
  p = p * z + 1.0 / 3628800.0;                         // 1/10!
  p = p * z - 1.0 / 40320.0;                           // -1/8!
  p = p * z + 1.0 / 720.0;                             // 1/6!
  p = p * z - 1.0 / 24.0;                              // -1/4!
  p = p * z + 0.5;                                     // 1/2!
  return 1.0 - z * p;
}
// atan on [0, tan(15 deg)] (series to x^25; error < 3e-16): t * p(-t^2) with p's coefficients
// 1/25, 1/23, ..., 1/3, 1 in Horner order. atan2Deg reduces larger arguments with
// atan(t) = pi/6 + atan((sqrt(3) t - 1) / (sqrt(3) + t)). atan2_lanes.hpp runs the same steps in SIMD.
constexpr double kAtanSeries[13] = {1.0 / 25.0, 1.0 / 23.0, 1.0 / 21.0, 1.0 / 19.0, 1.0 / 17.0, 1.0 / 15.0, 1.0 / 13.0,
                                    1.0 / 11.0, 1.0 / 9.0,  1.0 / 7.0,  1.0 / 5.0,  1.0 / 3.0,  1.0};
constexpr double kTan15 = 0.26794919243112270;
constexpr double kSqrt3 = 1.7320508075688772;
inline double atanKernel(double t) {
  const double minus_z = -(t * t);
  double p = kAtanSeries[0];
#pragma GCC unroll 12
  for (int k = 1; k < 13; ++k) p = p * minus_z + kAtanSeries[k];
  return t * p;
}
// Reduces degrees to [0, 360) and then to a quadrant q in 0..3 and a remainder in [-45, 45].
inline void reduceDegrees(double deg, int& q, double& rem) {
  double r = deg - std::floor(deg / 360.0) * 360.0;
  if (r >= 360.0) r -= 360.0;
  if (r < 0.0) r += 360.0;
  double k = std::floor((r + 45.0) / 90.0);
  rem = r - k * 90.0;
  q = static_cast<int>(k) & 3;
}
}  // namespace detail

// sin/cos of an angle in degrees; exact (0, +-1) at multiples of 90 degrees.
inline double sinDeg(double deg) {
  int q = 0;
  double rem = 0.0;
  detail::reduceDegrees(deg, q, rem);
  double x = rem * kDegToRad;
  switch (q) {
    case 0: return detail::sinKernel(x);
    case 1: return detail::cosKernel(x);
    case 2: return -detail::sinKernel(x);
    default: return -detail::cosKernel(x);
  }
}
inline double cosDeg(double deg) {
  int q = 0;
  double rem = 0.0;
  detail::reduceDegrees(deg, q, rem);
  double x = rem * kDegToRad;
  switch (q) {
    case 0: return detail::cosKernel(x);
    case 1: return -detail::sinKernel(x);
    case 2: return -detail::cosKernel(x);
    default: return detail::sinKernel(x);
  }
}

// atan2 in degrees, in [-180, 180]; atan2Deg(0, 0) = 0.
inline double atan2Deg(double y, double x) {
  double ax = std::fabs(x), ay = std::fabs(y);
  if (ax == 0.0 && ay == 0.0) return 0.0;
  bool swap = ay > ax;
  double t = swap ? ax / ay : ay / ax;  // in [0, 1]
  double a;
  if (t > detail::kTan15) a = kPi / 6.0 + detail::atanKernel((detail::kSqrt3 * t - 1.0) / (detail::kSqrt3 + t));
  else a = detail::atanKernel(t);
  if (swap) a = kPi / 2.0 - a;
  if (x < 0.0) a = kPi - a;
  if (y < 0.0) a = -a;
  return a * kRadToDeg;
}

// atan2Deg over arrays: out[i] = atan2Deg(y[i], x[i]) for i < n, bit for bit (a NaN where atan2Deg
// gives one; math_simd.cpp). On x86-64 it runs the same IEEE operations in SIMD lanes (4 with AVX2
// where the CPU has it, else 2 with SSE2), branches turned into selects; elsewhere it loops over
// atan2Deg. out may alias neither input.
void atan2DegArray(const double* y, const double* x, double* out, int n);
namespace detail {
// For the tests: the lane count atan2DegArray uses here (1 = the scalar loop, 2 = SSE2, 4 = AVX2), and
// the same computation at a given count (one of 1, 2 and that count; anything else runs the scalar loop).
int atan2DegArrayLanes();
void atan2DegArrayWith(int lanes, const double* y, const double* x, double* out, int n);
}  // namespace detail

// Rotates v counter-clockwise by deg degrees.
inline Vec2 rotateDeg(Vec2 v, double deg) {
  double c = cosDeg(deg), s = sinDeg(deg);
  return Vec2(v.x * c - v.y * s, v.x * s + v.y * c);
}

// World point -> egocentric (x along the heading, y to its left): rotate(world - robot, -heading).
inline Vec2 worldToEgo(Vec2 world, Vec2 robot, double heading_deg) {
  return rotateDeg(world - robot, -heading_deg);
}

// exp and the natural log by range reduction (ldexp / frexp, exact in IEEE) and fixed Taylor series,
// so they round the same everywhere (CBR's selection weights and Gaussian draws; relative error < 1e-15).
inline double expOwn(double x) {
  constexpr double kLn2 = 0.69314718055994530942;
  if (!(x > -745.0)) return 0.0;  // also NaN -> 0
  if (x > 709.0) return HUGE_VAL;
  double k = std::floor(x / kLn2 + 0.5);
  double r = x - k * kLn2;  // |r| <= ~0.347
  double p = 1.0;
  for (int i = 22; i >= 1; --i) p = 1.0 + p * r / static_cast<double>(i);
  return std::ldexp(p, static_cast<int>(k));
}
// log(x) for x > 0 (-inf for 0, NaN for negative or NaN).
inline double logOwn(double x) {
  constexpr double kLn2 = 0.69314718055994530942;
  constexpr double kSqrtHalf = 0.70710678118654752440;
  if (!(x >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -HUGE_VAL;
  if (x > 1.7976931348623157e308) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // x = m * 2^e, m in [0.5, 1)
  if (m < kSqrtHalf) { m *= 2.0; --e; }
  double t = (m - 1.0) / (m + 1.0);  // |t| < 0.172
  double z = t * t;
  double s = 0.0;
  for (int i = 23; i >= 1; i -= 2) s = 1.0 / static_cast<double>(i) + s * z;
  return static_cast<double>(e) * kLn2 + 2.0 * t * s;
}

}  // namespace mforge::runtime
