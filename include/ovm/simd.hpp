// A packet of kLanes doubles for the path simulation (not for proofs): the model templates of
// model.hpp run on it unchanged (P = double, S = Vec), one lane per path. Arithmetic is IEEE
// lane by lane; the elementary functions come from glibc's vector math library (libmvec, a few
// ulp) on x86-64, and from <cmath> elsewhere. Every lane is computed independently, so a
// path's result does not depend on which packet or lane it runs in. SSE2 by default; a build
// with AVX2 enabled (-mavx2, -march=x86-64-v3) uses 4-lane vectors, about 1.4x faster.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

#if defined(__x86_64__) && defined(__SSE2__)
#include <immintrin.h>
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
#define OVM_SIMD_LIBMVEC 1
#endif
#define OVM_SIMD_SSE2 1
#if defined(__AVX2__)
#define OVM_SIMD_AVX2 1  // a build for AVX2 machines (e.g. -march=x86-64-v3): 4 lanes a pair
#endif
#endif

#ifdef OVM_SIMD_LIBMVEC
extern "C" {
#ifdef OVM_SIMD_AVX2
__m256d _ZGVdN4v_exp(__m256d);
__m256d _ZGVdN4v_log(__m256d);
#else
__m128d _ZGVbN2v_exp(__m128d);
__m128d _ZGVbN2v_log(__m128d);
#endif
}
#endif

namespace ovm::simd {

#if defined(OVM_SIMD_AVX2)
using Pair = __m256d;  // a "pair" is the hardware vector: 4 lanes here
inline constexpr int kPairLanes = 4;
inline Pair pset(double a) {
  return _mm256_set1_pd(a);
}
inline Pair pload(const double* p) {
  return _mm256_loadu_pd(p);
}
inline void pstore(double* p, Pair a) {
  _mm256_storeu_pd(p, a);
}
inline Pair padd(Pair a, Pair b) {
  return _mm256_add_pd(a, b);
}
inline Pair psub(Pair a, Pair b) {
  return _mm256_sub_pd(a, b);
}
inline Pair pmul(Pair a, Pair b) {
  return _mm256_mul_pd(a, b);
}
inline Pair pdiv(Pair a, Pair b) {
  return _mm256_div_pd(a, b);
}
inline Pair psqrt(Pair a) {
  return _mm256_sqrt_pd(a);
}
inline Pair pmin(Pair a, Pair b) {
  return _mm256_min_pd(a, b);
}
inline Pair pmax(Pair a, Pair b) {
  return _mm256_max_pd(a, b);
}
inline Pair plt(Pair a, Pair b) {
  return _mm256_cmp_pd(a, b, _CMP_LT_OQ);
}
inline Pair ple(Pair a, Pair b) {
  return _mm256_cmp_pd(a, b, _CMP_LE_OQ);
}
inline Pair pand(Pair a, Pair b) {
  return _mm256_and_pd(a, b);
}
inline Pair por(Pair a, Pair b) {
  return _mm256_or_pd(a, b);
}
inline Pair pandnot(Pair a, Pair b) {
  return _mm256_andnot_pd(a, b);
}  // ~a & b
inline Pair psel(Pair m, Pair a, Pair b) {
  return _mm256_blendv_pd(b, a, m);
}
inline int pbits(Pair m) {
  return _mm256_movemask_pd(m);
}
inline Pair pabs(Pair a) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a);
}
#elif defined(OVM_SIMD_SSE2)
using Pair = __m128d;
inline constexpr int kPairLanes = 2;
inline Pair pset(double a) {
  return _mm_set1_pd(a);
}
inline Pair pload(const double* p) {
  return _mm_loadu_pd(p);
}
inline void pstore(double* p, Pair a) {
  _mm_storeu_pd(p, a);
}
inline Pair padd(Pair a, Pair b) {
  return _mm_add_pd(a, b);
}
inline Pair psub(Pair a, Pair b) {
  return _mm_sub_pd(a, b);
}
inline Pair pmul(Pair a, Pair b) {
  return _mm_mul_pd(a, b);
}
inline Pair pdiv(Pair a, Pair b) {
  return _mm_div_pd(a, b);
}
inline Pair psqrt(Pair a) {
  return _mm_sqrt_pd(a);
}
// min/max with std::fmin/fmax semantics are not needed: no lane is NaN where these are used.
inline Pair pmin(Pair a, Pair b) {
  return _mm_min_pd(a, b);
}
inline Pair pmax(Pair a, Pair b) {
  return _mm_max_pd(a, b);
}
inline Pair plt(Pair a, Pair b) {
  return _mm_cmplt_pd(a, b);
}
inline Pair ple(Pair a, Pair b) {
  return _mm_cmple_pd(a, b);
}
inline Pair pand(Pair a, Pair b) {
  return _mm_and_pd(a, b);
}
inline Pair por(Pair a, Pair b) {
  return _mm_or_pd(a, b);
}
inline Pair pandnot(Pair a, Pair b) {
  return _mm_andnot_pd(a, b);
}  // ~a & b
inline Pair psel(Pair m, Pair a, Pair b) {
  return por(pand(m, a), pandnot(m, b));
}
inline int pbits(Pair m) {
  return _mm_movemask_pd(m);
}
inline Pair pabs(Pair a) {
  return _mm_andnot_pd(_mm_set1_pd(-0.0), a);
}
#else
inline constexpr int kPairLanes = 2;
struct Pair {
  double v[2];
};
inline Pair pset(double a) {
  return {{a, a}};
}
inline Pair pload(const double* p) {
  return {{p[0], p[1]}};
}
inline void pstore(double* p, Pair a) {
  p[0] = a.v[0], p[1] = a.v[1];
}
template <class F>
Pair pmap(Pair a, Pair b, F f) {
  return {{f(a.v[0], b.v[0]), f(a.v[1], b.v[1])}};
}
inline double mask_of(bool c) {
  return c ? -1.0 : 0.0;
}  // a lane mask: sign bit set when true
inline Pair padd(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return x + y; });
}
inline Pair psub(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return x - y; });
}
inline Pair pmul(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return x * y; });
}
inline Pair pdiv(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return x / y; });
}
inline Pair psqrt(Pair a) {
  return {{std::sqrt(a.v[0]), std::sqrt(a.v[1])}};
}
inline Pair pmin(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return x < y ? x : y; });
}
inline Pair pmax(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return x > y ? x : y; });
}
inline Pair plt(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return mask_of(x < y); });
}
inline Pair ple(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return mask_of(x <= y); });
}
inline Pair pand(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return mask_of(x < 0 && y < 0); });
}
inline Pair por(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return mask_of(x < 0 || y < 0); });
}
inline Pair pandnot(Pair a, Pair b) {
  return pmap(a, b, [](double x, double y) { return mask_of(!(x < 0) && y < 0); });
}
inline Pair psel(Pair m, Pair a, Pair b) {
  return {{m.v[0] < 0 ? a.v[0] : b.v[0], m.v[1] < 0 ? a.v[1] : b.v[1]}};
}
inline int pbits(Pair m) {
  return (m.v[0] < 0 ? 1 : 0) | (m.v[1] < 0 ? 2 : 0);
}
inline Pair pabs(Pair a) {
  return {{std::fabs(a.v[0]), std::fabs(a.v[1])}};
}
#endif

#if defined(OVM_SIMD_LIBMVEC) && defined(OVM_SIMD_AVX2)
inline Pair pexp(Pair a) {
  return _ZGVdN4v_exp(a);
}
inline Pair plog(Pair a) {
  return _ZGVdN4v_log(a);
}
#elif defined(OVM_SIMD_LIBMVEC)
inline Pair pexp(Pair a) {
  return _ZGVbN2v_exp(a);
}
inline Pair plog(Pair a) {
  return _ZGVbN2v_log(a);
}
#else
template <double (*F)(double)>
Pair papply(Pair a) {
  alignas(16) double v[2];
  pstore(v, a);
  v[0] = F(v[0]);
  v[1] = F(v[1]);
  return pload(v);
}
inline double exp1(double x) {
  return std::exp(x);
}
inline double log1(double x) {
  return std::log(x);
}
inline Pair pexp(Pair a) {
  return papply<exp1>(a);
}
inline Pair plog(Pair a) {
  return papply<log1>(a);
}
#endif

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
  return map(a, b, padd);
}
inline Vec operator-(const Vec& a, const Vec& b) {
  return map(a, b, psub);
}
inline Vec operator*(const Vec& a, const Vec& b) {
  return map(a, b, pmul);
}
inline Vec operator/(const Vec& a, const Vec& b) {
  return map(a, b, pdiv);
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
  return map(a, psqrt);
}
inline Vec abs(const Vec& a) {
  return map(a, pabs);
}
inline Vec min(const Vec& a, const Vec& b) {
  return map(a, b, pmin);
}
inline Vec max(const Vec& a, const Vec& b) {
  return map(a, b, pmax);
}
// tanh z = 1 - 2/(1 + exp(2z)): absolute error a few 1e-16 (all the model needs: V adds
// tanh 2), exact limits +-1, and faster than a vector tanh.
inline Vec tanh(const Vec& z) {
  return 1.0 - 2.0 / (1.0 + map(2.0 * z, pexp));
}
inline Vec exp(const Vec& a) {
  return map(a, pexp);
}
inline Vec log(const Vec& a) {
  return map(a, plog);
}
// log cosh x = |x| + log(1 + exp(-2|x|)) - log 2: the formula of the double version, with
// log(1 + e) for log1p(e) (e in (0, 1]: absolute error a few 1e-16, and log is faster).
inline Vec log_cosh(const Vec& x) {
  const Vec a = abs(x);
  return a + log(1.0 + exp(-2.0 * a)) - std::numbers::ln2;
}

// Masks and selection.
inline Vec operator<(const Vec& a, const Vec& b) {
  return map(a, b, plt);
}
inline Vec operator<=(const Vec& a, const Vec& b) {
  return map(a, b, ple);
}
inline Vec operator>(const Vec& a, const Vec& b) {
  return b < a;
}
inline Vec operator&(const Vec& a, const Vec& b) {
  return map(a, b, pand);
}
inline Vec operator|(const Vec& a, const Vec& b) {
  return map(a, b, por);
}
inline Vec andnot(const Vec& a, const Vec& b) {
  return map(a, b, pandnot);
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
