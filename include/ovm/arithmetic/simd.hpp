// A packet of kLanes doubles for the path simulation (not for proofs): the model templates of
// model.hpp run on it unchanged (P = double, S = Vec), one lane per path. A packet is kPairs
// hardware vectors (simd_pair.hpp); arithmetic is IEEE lane by lane, and exp and log are
// simd_math.hpp's, built from those operations, so a path's result depends neither on which
// packet or lane it runs in nor on the pair type (SSE2, AVX2 or portable) it runs on.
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

// A packet of kLanes = 16 doubles, kPairs hardware vectors of W lanes (simd_pair.hpp); masks are
// packets whose lanes are all-ones or all-zeros. Vec is the packet of the build's default pair;
// the path kernel is also compiled on AVX2 pairs and chosen at run time (simd_dispatch.hpp).
inline constexpr int kLanes = 16;  // paths per packet
template <int W>
struct VecOf {
  using Pair = typename PairOfWidth<W>::type;
  static constexpr int kPairs = kLanes / W;  // enough to overlap latencies
  Pair p[kPairs];

  VecOf() = default;
  explicit VecOf(double a) {
#pragma GCC unroll 16
    for (Pair& q : p) q = lanes<Pair>(a);
  }
  static VecOf load(const double* v) {
    VecOf r;
#pragma GCC unroll 16
    for (int i = 0; i < kPairs; ++i) r.p[i] = lanes_load<Pair>(v + W * i);
    return r;
  }
  void store(double* v) const {
#pragma GCC unroll 16
    for (int i = 0; i < kPairs; ++i) pstore(v + W * i, p[i]);
  }
  double lane(int i) const {
    alignas(64) double v[kLanes];
    store(v);
    return v[i];
  }
};
using Vec = VecOf<kPairLanes>;
inline constexpr int kPairs = Vec::kPairs;

template <int W, class F>
VecOf<W> map(const VecOf<W>& a, F f) {
  VecOf<W> r;
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) r.p[i] = f(a.p[i]);
  return r;
}
template <int W, class F>
VecOf<W> map(const VecOf<W>& a, const VecOf<W>& b, F f) {
  VecOf<W> r;
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) r.p[i] = f(a.p[i], b.p[i]);
  return r;
}

template <int W>
VecOf<W> operator+(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(padd));
}
template <int W>
VecOf<W> operator-(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(psub));
}
template <int W>
VecOf<W> operator*(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(pmul));
}
template <int W>
VecOf<W> operator/(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(pdiv));
}
template <int W>
VecOf<W> operator-(const VecOf<W>& a) {
  return VecOf<W>(0.0) - a;
}
template <int W>
VecOf<W> operator+(const VecOf<W>& a, double b) {
  return a + VecOf<W>(b);
}
template <int W>
VecOf<W> operator+(double a, const VecOf<W>& b) {
  return VecOf<W>(a) + b;
}
template <int W>
VecOf<W> operator-(const VecOf<W>& a, double b) {
  return a - VecOf<W>(b);
}
template <int W>
VecOf<W> operator-(double a, const VecOf<W>& b) {
  return VecOf<W>(a) - b;
}
template <int W>
VecOf<W> operator*(const VecOf<W>& a, double b) {
  return a * VecOf<W>(b);
}
template <int W>
VecOf<W> operator*(double a, const VecOf<W>& b) {
  return VecOf<W>(a) * b;
}
// Division by a power of two is exact scaling, so multiplying by its (exact) reciprocal gives
// the same correctly rounded result; other divisors divide.
template <int W>
VecOf<W> operator/(const VecOf<W>& a, double b) {
  const std::uint64_t u = std::bit_cast<std::uint64_t>(b);
  const std::uint64_t exponent = (u >> 52) & 0x7ff;
  const bool power_of_two = (u & 0xfffffffffffffull) == 0 && exponent != 0 && exponent < 0x7fe;
  if (power_of_two) return a * VecOf<W>(1.0 / b);  // 1/b is exact and normal
  return a / VecOf<W>(b);
}
template <int W>
VecOf<W> operator/(double a, const VecOf<W>& b) {
  return VecOf<W>(a) / b;
}

// The names the model templates call (found by argument-dependent lookup).
template <int W>
VecOf<W> sqr(const VecOf<W>& a) {
  return a * a;
}
template <int W>
VecOf<W> sqrt(const VecOf<W>& a) {
  return map(a, OVM_SIMD_LIFT(psqrt));
}
template <int W>
VecOf<W> abs(const VecOf<W>& a) {
  return map(a, OVM_SIMD_LIFT(pabs));
}
template <int W>
VecOf<W> min(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(pmin));
}
template <int W>
VecOf<W> max(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(pmax));
}
template <int W>
VecOf<W> exp(const VecOf<W>& a) {
  return map(a, [](typename VecOf<W>::Pair x) { return exp_lanes(x); });
}
template <int W>
VecOf<W> log(const VecOf<W>& a) {
  return map(a, [](typename VecOf<W>::Pair x) { return log_lanes(x); });
}
template <int W>
VecOf<W> tanh(const VecOf<W>& z) {
  return tanh_by_exp(z);
}
template <int W>
VecOf<W> log_cosh(const VecOf<W>& x) {
  return log_cosh_by_exp(x);
}

// Masks and selection.
template <int W>
VecOf<W> operator<(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(plt));
}
template <int W>
VecOf<W> operator<=(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(ple));
}
template <int W>
VecOf<W> operator>(const VecOf<W>& a, const VecOf<W>& b) {
  return b < a;
}
template <int W>
VecOf<W> operator&(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(pand));
}
template <int W>
VecOf<W> operator|(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(por));
}
template <int W>
VecOf<W> andnot(const VecOf<W>& a, const VecOf<W>& b) {
  return map(a, b, OVM_SIMD_LIFT(pandnot));
}  // ~a & b
template <int W>
VecOf<W> select(const VecOf<W>& m, const VecOf<W>& a, const VecOf<W>& b) {
  VecOf<W> r;
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) r.p[i] = psel(m.p[i], a.p[i], b.p[i]);
  return r;
}
// Bit i set when lane i of the mask is set.
template <int W>
unsigned bits(const VecOf<W>& m) {
  unsigned r = 0;
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) r |= static_cast<unsigned>(pbits(m.p[i])) << (W * i);
  return r;
}

}  // namespace ovm::simd
