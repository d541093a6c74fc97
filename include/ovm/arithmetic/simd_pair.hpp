// The hardware vector ("pair") of the path simulation and its lane-wise operations: SSE2
// (2 lanes) by default on x86-64, AVX2 (4 lanes) in a build for AVX2 machines, or a portable
// struct of 2 doubles (elsewhere, or with OVM_SIMD_PORTABLE). Every operation is lane by lane
// and IEEE (correctly rounded +, -, *, /, sqrt; exact comparisons, selections and bit
// operations), so a lane's result is the same in every variant. The same operations exist on
// plain doubles, with the same semantics (masks are doubles with all bits set or clear), so
// that code written once on a lane type runs on either (simd_math.hpp).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#if defined(__x86_64__) && defined(__SSE2__) && !defined(OVM_SIMD_PORTABLE)
#include <immintrin.h>
#define OVM_SIMD_SSE2 1
#if defined(__AVX2__)
#define OVM_SIMD_AVX2 1  // a build for AVX2 machines (e.g. -mavx2): 4 lanes a pair
#endif
#endif

namespace ovm::simd {

// The operations on one lane (a plain double).
inline double mask_of(bool c) {
  return std::bit_cast<double>(c ? ~std::uint64_t{0} : std::uint64_t{0});
}
inline std::uint64_t bits_of(double a) {
  return std::bit_cast<std::uint64_t>(a);
}
inline double padd(double a, double b) {
  return a + b;
}
inline double psub(double a, double b) {
  return a - b;
}
inline double pmul(double a, double b) {
  return a * b;
}
inline double pdiv(double a, double b) {
  return a / b;
}
// min and max as minpd and maxpd: the second operand when the comparison fails (NaN).
inline double pmin(double a, double b) {
  return a < b ? a : b;
}
inline double pmax(double a, double b) {
  return a > b ? a : b;
}
inline double plt(double a, double b) {
  return mask_of(a < b);
}
inline double ple(double a, double b) {
  return mask_of(a <= b);
}
inline double pnle(double a, double b) {
  return mask_of(!(a <= b));
}  // also where a or b is NaN
inline double psel(double m, double a, double b) {
  return bits_of(m) ? a : b;
}
inline double pand(double a, double b) {
  return std::bit_cast<double>(bits_of(a) & bits_of(b));
}
inline double por(double a, double b) {
  return std::bit_cast<double>(bits_of(a) | bits_of(b));
}
inline double pandnot(double a, double b) {
  return std::bit_cast<double>(~bits_of(a) & bits_of(b));
}  // ~a & b
inline int pbits(double m) {
  return static_cast<int>(bits_of(m) >> 63);
}
inline double psqrt(double a) {
  return std::sqrt(a);
}
inline double pabs(double a) {
  return std::fabs(a);
}
// Integer operations on the bits of a lane (two's complement 64-bit words), and a table
// lookup by the integer in a lane.
inline double pi_add(double a, std::int64_t c) {
  return std::bit_cast<double>(bits_of(a) + static_cast<std::uint64_t>(c));
}
inline double pi_add(double a, double b) {
  return std::bit_cast<double>(bits_of(a) + bits_of(b));
}
inline double pi_sub(double a, double b) {
  return std::bit_cast<double>(bits_of(a) - bits_of(b));
}
inline double pi_and(double a, std::int64_t c) {
  return std::bit_cast<double>(bits_of(a) & static_cast<std::uint64_t>(c));
}
inline double pi_or(double a, std::int64_t c) {
  return std::bit_cast<double>(bits_of(a) | static_cast<std::uint64_t>(c));
}
template <int N>
double pi_srl(double a) {
  return std::bit_cast<double>(bits_of(a) >> N);
}
template <int N>
double pi_sll(double a) {
  return std::bit_cast<double>(bits_of(a) << N);
}
inline double pgather(const double* table, double index) {
  return table[bits_of(index)];
}

#if defined(OVM_SIMD_AVX2)
using Pair = __m256d;  // a "pair" is the hardware vector: 4 lanes here
inline constexpr int kPairLanes = 4;
inline Pair pset(double a) {
  return _mm256_set1_pd(a);
}
inline Pair pload(const double* p) {
  return _mm256_loadu_pd(p);
}
inline Pair pload_bits(const std::uint64_t* p) {  // words as the bits of the lanes
  return _mm256_castsi256_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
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
inline Pair pnle(Pair a, Pair b) {
  return _mm256_cmp_pd(a, b, _CMP_NLE_UQ);
}  // also where a or b is NaN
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
inline __m256i pi_bits(Pair a) {
  return _mm256_castpd_si256(a);
}
inline Pair pi_add(Pair a, std::int64_t c) {
  return _mm256_castsi256_pd(_mm256_add_epi64(pi_bits(a), _mm256_set1_epi64x(c)));
}
inline Pair pi_add(Pair a, Pair b) {
  return _mm256_castsi256_pd(_mm256_add_epi64(pi_bits(a), pi_bits(b)));
}
inline Pair pi_sub(Pair a, Pair b) {
  return _mm256_castsi256_pd(_mm256_sub_epi64(pi_bits(a), pi_bits(b)));
}
inline Pair pi_and(Pair a, std::int64_t c) {
  return _mm256_castsi256_pd(_mm256_and_si256(pi_bits(a), _mm256_set1_epi64x(c)));
}
inline Pair pi_or(Pair a, std::int64_t c) {
  return _mm256_castsi256_pd(_mm256_or_si256(pi_bits(a), _mm256_set1_epi64x(c)));
}
template <int N>
Pair pi_srl(Pair a) {
  return _mm256_castsi256_pd(_mm256_srli_epi64(pi_bits(a), N));
}
template <int N>
Pair pi_sll(Pair a) {
  return _mm256_castsi256_pd(_mm256_slli_epi64(pi_bits(a), N));
}
inline Pair pgather(const double* table, Pair index) {
  return _mm256_i64gather_pd(table, pi_bits(index), 8);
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
inline Pair pload_bits(const std::uint64_t* p) {  // words as the bits of the lanes
  return _mm_castsi128_pd(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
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
inline Pair pnle(Pair a, Pair b) {
  return _mm_cmpnle_pd(a, b);
}  // also where a or b is NaN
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
inline __m128i pi_bits(Pair a) {
  return _mm_castpd_si128(a);
}
inline Pair pi_add(Pair a, std::int64_t c) {
  return _mm_castsi128_pd(_mm_add_epi64(pi_bits(a), _mm_set1_epi64x(c)));
}
inline Pair pi_add(Pair a, Pair b) {
  return _mm_castsi128_pd(_mm_add_epi64(pi_bits(a), pi_bits(b)));
}
inline Pair pi_sub(Pair a, Pair b) {
  return _mm_castsi128_pd(_mm_sub_epi64(pi_bits(a), pi_bits(b)));
}
inline Pair pi_and(Pair a, std::int64_t c) {
  return _mm_castsi128_pd(_mm_and_si128(pi_bits(a), _mm_set1_epi64x(c)));
}
inline Pair pi_or(Pair a, std::int64_t c) {
  return _mm_castsi128_pd(_mm_or_si128(pi_bits(a), _mm_set1_epi64x(c)));
}
template <int N>
Pair pi_srl(Pair a) {
  return _mm_castsi128_pd(_mm_srli_epi64(pi_bits(a), N));
}
template <int N>
Pair pi_sll(Pair a) {
  return _mm_castsi128_pd(_mm_slli_epi64(pi_bits(a), N));
}
inline Pair pgather(const double* table, Pair index) {
  const __m128i i = pi_bits(index);
  return _mm_loadh_pd(_mm_load_sd(table + _mm_cvtsi128_si64(i)),
                      table + _mm_cvtsi128_si64(_mm_unpackhi_epi64(i, i)));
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
inline Pair pload_bits(const std::uint64_t* p) {  // words as the bits of the lanes
  return {{std::bit_cast<double>(p[0]), std::bit_cast<double>(p[1])}};
}
inline void pstore(double* p, Pair a) {
  p[0] = a.v[0], p[1] = a.v[1];
}
// The lane operations, lane by lane.
#define OVM_SIMD_LANEWISE1(name)           \
  inline Pair name(Pair a) {               \
    return {{name(a.v[0]), name(a.v[1])}}; \
  }
#define OVM_SIMD_LANEWISE2(name)                           \
  inline Pair name(Pair a, Pair b) {                       \
    return {{name(a.v[0], b.v[0]), name(a.v[1], b.v[1])}}; \
  }
OVM_SIMD_LANEWISE2(padd)
OVM_SIMD_LANEWISE2(psub)
OVM_SIMD_LANEWISE2(pmul)
OVM_SIMD_LANEWISE2(pdiv)
OVM_SIMD_LANEWISE2(pmin)
OVM_SIMD_LANEWISE2(pmax)
OVM_SIMD_LANEWISE2(plt)
OVM_SIMD_LANEWISE2(ple)
OVM_SIMD_LANEWISE2(pand)
OVM_SIMD_LANEWISE2(por)
OVM_SIMD_LANEWISE2(pandnot)
OVM_SIMD_LANEWISE1(psqrt)
OVM_SIMD_LANEWISE1(pabs)
OVM_SIMD_LANEWISE2(pi_sub)
OVM_SIMD_LANEWISE2(pi_add)
OVM_SIMD_LANEWISE2(pnle)
#undef OVM_SIMD_LANEWISE1
#undef OVM_SIMD_LANEWISE2
inline Pair psel(Pair m, Pair a, Pair b) {
  return {{psel(m.v[0], a.v[0], b.v[0]), psel(m.v[1], a.v[1], b.v[1])}};
}
inline int pbits(Pair m) {
  return pbits(m.v[0]) | pbits(m.v[1]) << 1;
}
inline Pair pi_add(Pair a, std::int64_t c) {
  return {{pi_add(a.v[0], c), pi_add(a.v[1], c)}};
}
inline Pair pi_and(Pair a, std::int64_t c) {
  return {{pi_and(a.v[0], c), pi_and(a.v[1], c)}};
}
inline Pair pi_or(Pair a, std::int64_t c) {
  return {{pi_or(a.v[0], c), pi_or(a.v[1], c)}};
}
template <int N>
Pair pi_srl(Pair a) {
  return {{pi_srl<N>(a.v[0]), pi_srl<N>(a.v[1])}};
}
template <int N>
Pair pi_sll(Pair a) {
  return {{pi_sll<N>(a.v[0]), pi_sll<N>(a.v[1])}};
}
inline Pair pgather(const double* table, Pair index) {
  return {{pgather(table, index.v[0]), pgather(table, index.v[1])}};
}
#endif

}  // namespace ovm::simd
