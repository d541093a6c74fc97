// A packet of kLanes doubles for the path simulation (not for proofs): the model templates of
// model.hpp run on it unchanged (P = double, S = Vec), one lane per path. A packet is kPairs
// hardware vectors (simd_pair.hpp); arithmetic is IEEE lane by lane, and exp and log are
// simd_math.hpp's, built from those operations, so a path's result depends neither on which
// packet or lane it runs in nor on the pair variant (SSE2, AVX2 or portable) of the build.
#pragma once

#include <bit>
#include <cstdint>
#include <numbers>

#include "ovm/arithmetic/simd_math.hpp"
#include "ovm/arithmetic/simd_model.hpp"
#include "ovm/arithmetic/simd_pair.hpp"

namespace ovm::simd {

// The pair operation f (an overload set) as a function object for map.
#define OVM_SIMD_LIFT(f) [](auto... x) { return f(x...); }

// Hardware vectors per packet: enough to overlap latencies; 16 paths per packet.
inline constexpr int kPairs = 16 / kPairLanes;
inline constexpr int kLanes = kPairLanes * kPairs;  // paths per packet

// A packet of kLanes doubles; masks are packets whose lanes are all-ones or all-zeros.
struct Vec {
  Pair p[kPairs];

  Vec() = default;
  explicit Vec(double a) {
#pragma GCC unroll 16
    for (Pair& q : p) q = pset(a);
  }
  static Vec load(const double* v) {
    Vec r;
#pragma GCC unroll 16
    for (int i = 0; i < kPairs; ++i) r.p[i] = pload(v + kPairLanes * i);
    return r;
  }
  void store(double* v) const {
#pragma GCC unroll 16
    for (int i = 0; i < kPairs; ++i) pstore(v + kPairLanes * i, p[i]);
  }
  double lane(int i) const {
    alignas(16) double v[kLanes];
    store(v);
    return v[i];
  }
};

template <class F>
Vec map(const Vec& a, F f) {
  Vec r;
#pragma GCC unroll 16
  for (int i = 0; i < kPairs; ++i) r.p[i] = f(a.p[i]);
  return r;
}
template <class F>
Vec map(const Vec& a, const Vec& b, F f) {
  Vec r;
#pragma GCC unroll 16
  for (int i = 0; i < kPairs; ++i) r.p[i] = f(a.p[i], b.p[i]);
  return r;
}

inline Vec operator+(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(padd));
}
inline Vec operator-(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(psub));
}
inline Vec operator*(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(pmul));
}
inline Vec operator/(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(pdiv));
}
inline Vec operator-(const Vec& a) {
  return Vec(0.0) - a;
}
inline Vec operator+(const Vec& a, double b) {
  return a + Vec(b);
}
inline Vec operator+(double a, const Vec& b) {
  return Vec(a) + b;
}
inline Vec operator-(const Vec& a, double b) {
  return a - Vec(b);
}
inline Vec operator-(double a, const Vec& b) {
  return Vec(a) - b;
}
inline Vec operator*(const Vec& a, double b) {
  return a * Vec(b);
}
inline Vec operator*(double a, const Vec& b) {
  return Vec(a) * b;
}
// Division by a power of two is exact scaling, so multiplying by its (exact) reciprocal gives
// the same correctly rounded result; other divisors divide.
inline Vec operator/(const Vec& a, double b) {
  const std::uint64_t u = std::bit_cast<std::uint64_t>(b);
  const std::uint64_t exponent = (u >> 52) & 0x7ff;
  const bool power_of_two = (u & 0xfffffffffffffull) == 0 && exponent != 0 && exponent < 0x7fe;
  if (power_of_two) return a * Vec(1.0 / b);  // 1/b is exact and normal
  return a / Vec(b);
}
inline Vec operator/(double a, const Vec& b) {
  return Vec(a) / b;
}

// The names the model templates call (found by argument-dependent lookup).
inline Vec sqr(const Vec& a) {
  return a * a;
}
inline Vec sqrt(const Vec& a) {
  return map(a, OVM_SIMD_LIFT(psqrt));
}
inline Vec abs(const Vec& a) {
  return map(a, OVM_SIMD_LIFT(pabs));
}
inline Vec min(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(pmin));
}
inline Vec max(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(pmax));
}
inline Vec exp(const Vec& a) {
  return map(a, [](Pair x) { return exp_lanes(x); });
}
inline Vec log(const Vec& a) {
  return map(a, [](Pair x) { return log_lanes(x); });
}
inline Vec tanh(const Vec& z) {
  return tanh_by_exp(z);
}
inline Vec log_cosh(const Vec& x) {
  return log_cosh_by_exp(x);
}

// Masks and selection.
inline Vec operator<(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(plt));
}
inline Vec operator<=(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(ple));
}
inline Vec operator>(const Vec& a, const Vec& b) {
  return b < a;
}
inline Vec operator&(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(pand));
}
inline Vec operator|(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(por));
}
inline Vec andnot(const Vec& a, const Vec& b) {
  return map(a, b, OVM_SIMD_LIFT(pandnot));
}  // ~a & b
inline Vec select(const Vec& m, const Vec& a, const Vec& b) {
  Vec r;
#pragma GCC unroll 16
  for (int i = 0; i < kPairs; ++i) r.p[i] = psel(m.p[i], a.p[i], b.p[i]);
  return r;
}
// Bit i set when lane i of the mask is set.
inline unsigned bits(const Vec& m) {
  unsigned r = 0;
#pragma GCC unroll 16
  for (int i = 0; i < kPairs; ++i) r |= static_cast<unsigned>(pbits(m.p[i])) << (kPairLanes * i);
  return r;
}

}  // namespace ovm::simd
