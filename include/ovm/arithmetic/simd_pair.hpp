// The hardware vector ("pair") of the path simulation and its lane-wise operations: on x86-64
// SSE2 (2 lanes, __m128d), AVX2 (4 lanes, __m256d) and AVX-512 (8 lanes, __m512d), the last two
// compiled for their instruction sets in every build and run only where the CPU has them
// (simd_dispatch.hpp); elsewhere (or with OVM_SIMD_PORTABLE) a
// portable struct of 2 doubles. Pair is the build's default: AVX2 in a build for AVX2 machines
// (-mavx2), else SSE2. Every operation is lane by lane and IEEE (correctly rounded +, -, *, /,
// sqrt, never fused; exact comparisons, selections and bit operations), so a lane's result is
// the same in every variant. The same operations exist on plain doubles, with the same
// semantics (masks are doubles with all bits set or clear), so that code written once on a
// lane type runs on either (simd_math.hpp).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#if defined(__x86_64__) && defined(__SSE2__) && !defined(OVM_SIMD_PORTABLE)
// GCC 12 reports its own AVX-512 intrinsics' undefined source operands as uninitialized
// (GCC bug 105593) where they are inlined; the pragma covers the header's lines only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#define OVM_SIMD_SSE2 1  // SSE2 pairs, and AVX2 ones for the code that checked the CPU
#if defined(__AVX2__)
#define OVM_SIMD_AVX2 1  // a build for AVX2 machines (e.g. -mavx2): 4 lanes a default pair
#endif
// A function on AVX2 (AVX-512) pairs: compiled for AVX2 (AVX-512 F and DQ) whatever the
// build's flags, and called only from functions compiled for it (simd_dispatch.hpp).
#define OVM_TARGET_AVX2 __attribute__((target("avx2")))
#define OVM_TARGET_AVX512 __attribute__((target("avx512f,avx512dq")))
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

// pset_as(a, (P*)0), pload_as(p, (P*)0) and pload_bits_as(p, (P*)0): the pair of type P with
// every lane a, with the lanes p[0], p[1], ..., or with the words p[0], p[1], ... as the bits
// of the lanes (see lanes<P> below: the type is an argument, not a template argument, which
// would lose a vector type's attributes).
inline double pset_as(double a, double*) {
  return a;
}
inline double pload_as(const double* p, double*) {
  return *p;
}
inline double pload_bits_as(const std::uint64_t* p, double*) {
  return std::bit_cast<double>(*p);
}

#if defined(OVM_SIMD_SSE2)
// SSE2, 2 lanes (every x86-64 machine).
inline __m128d pset_as(double a, __m128d*) {
  return _mm_set1_pd(a);
}
inline __m128d pload_as(const double* p, __m128d*) {
  return _mm_loadu_pd(p);
}
inline __m128d pload_bits_as(const std::uint64_t* p, __m128d*) {  // words as the bits of the lanes
  return _mm_castsi128_pd(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
inline void pstore(double* p, __m128d a) {
  _mm_storeu_pd(p, a);
}
inline __m128d padd(__m128d a, __m128d b) {
  return _mm_add_pd(a, b);
}
inline __m128d psub(__m128d a, __m128d b) {
  return _mm_sub_pd(a, b);
}
inline __m128d pmul(__m128d a, __m128d b) {
  return _mm_mul_pd(a, b);
}
inline __m128d pdiv(__m128d a, __m128d b) {
  return _mm_div_pd(a, b);
}
inline __m128d psqrt(__m128d a) {
  return _mm_sqrt_pd(a);
}
// min/max with std::fmin/fmax semantics are not needed: no lane is NaN where these are used.
inline __m128d pmin(__m128d a, __m128d b) {
  return _mm_min_pd(a, b);
}
inline __m128d pmax(__m128d a, __m128d b) {
  return _mm_max_pd(a, b);
}
inline __m128d plt(__m128d a, __m128d b) {
  return _mm_cmplt_pd(a, b);
}
inline __m128d ple(__m128d a, __m128d b) {
  return _mm_cmple_pd(a, b);
}
inline __m128d pnle(__m128d a, __m128d b) {
  return _mm_cmpnle_pd(a, b);
}  // also where a or b is NaN
inline __m128d pand(__m128d a, __m128d b) {
  return _mm_and_pd(a, b);
}
inline __m128d por(__m128d a, __m128d b) {
  return _mm_or_pd(a, b);
}
inline __m128d pandnot(__m128d a, __m128d b) {
  return _mm_andnot_pd(a, b);
}  // ~a & b
inline __m128d psel(__m128d m, __m128d a, __m128d b) {
  return por(pand(m, a), pandnot(m, b));
}
inline int pbits(__m128d m) {
  return _mm_movemask_pd(m);
}
inline __m128d pabs(__m128d a) {
  return _mm_andnot_pd(_mm_set1_pd(-0.0), a);
}
inline __m128i pi_bits(__m128d a) {
  return _mm_castpd_si128(a);
}
inline __m128d pi_add(__m128d a, std::int64_t c) {
  return _mm_castsi128_pd(_mm_add_epi64(pi_bits(a), _mm_set1_epi64x(c)));
}
inline __m128d pi_add(__m128d a, __m128d b) {
  return _mm_castsi128_pd(_mm_add_epi64(pi_bits(a), pi_bits(b)));
}
inline __m128d pi_sub(__m128d a, __m128d b) {
  return _mm_castsi128_pd(_mm_sub_epi64(pi_bits(a), pi_bits(b)));
}
inline __m128d pi_and(__m128d a, std::int64_t c) {
  return _mm_castsi128_pd(_mm_and_si128(pi_bits(a), _mm_set1_epi64x(c)));
}
inline __m128d pi_or(__m128d a, std::int64_t c) {
  return _mm_castsi128_pd(_mm_or_si128(pi_bits(a), _mm_set1_epi64x(c)));
}
template <int N>
__m128d pi_srl(__m128d a) {
  return _mm_castsi128_pd(_mm_srli_epi64(pi_bits(a), N));
}
template <int N>
__m128d pi_sll(__m128d a) {
  return _mm_castsi128_pd(_mm_slli_epi64(pi_bits(a), N));
}
inline __m128d pgather(const double* table, __m128d index) {
  const __m128i i = pi_bits(index);
  return _mm_loadh_pd(_mm_load_sd(table + _mm_cvtsi128_si64(i)),
                      table + _mm_cvtsi128_si64(_mm_unpackhi_epi64(i, i)));
}

// AVX2, 4 lanes.
OVM_TARGET_AVX2 inline __m256d pset_as(double a, __m256d*) {
  return _mm256_set1_pd(a);
}
OVM_TARGET_AVX2 inline __m256d pload_as(const double* p, __m256d*) {
  return _mm256_loadu_pd(p);
}
OVM_TARGET_AVX2 inline __m256d pload_bits_as(const std::uint64_t* p,
                                             __m256d*) {  // words as the bits of the lanes
  return _mm256_castsi256_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}
OVM_TARGET_AVX2 inline void pstore(double* p, __m256d a) {
  _mm256_storeu_pd(p, a);
}
OVM_TARGET_AVX2 inline __m256d padd(__m256d a, __m256d b) {
  return _mm256_add_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d psub(__m256d a, __m256d b) {
  return _mm256_sub_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d pmul(__m256d a, __m256d b) {
  return _mm256_mul_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d pdiv(__m256d a, __m256d b) {
  return _mm256_div_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d psqrt(__m256d a) {
  return _mm256_sqrt_pd(a);
}
OVM_TARGET_AVX2 inline __m256d pmin(__m256d a, __m256d b) {
  return _mm256_min_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d pmax(__m256d a, __m256d b) {
  return _mm256_max_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d plt(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_LT_OQ);
}
OVM_TARGET_AVX2 inline __m256d ple(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_LE_OQ);
}
OVM_TARGET_AVX2 inline __m256d pnle(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_NLE_UQ);
}  // also where a or b is NaN
OVM_TARGET_AVX2 inline __m256d pand(__m256d a, __m256d b) {
  return _mm256_and_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d por(__m256d a, __m256d b) {
  return _mm256_or_pd(a, b);
}
OVM_TARGET_AVX2 inline __m256d pandnot(__m256d a, __m256d b) {
  return _mm256_andnot_pd(a, b);
}  // ~a & b
OVM_TARGET_AVX2 inline __m256d psel(__m256d m, __m256d a, __m256d b) {
  return _mm256_blendv_pd(b, a, m);
}
OVM_TARGET_AVX2 inline int pbits(__m256d m) {
  return _mm256_movemask_pd(m);
}
OVM_TARGET_AVX2 inline __m256d pabs(__m256d a) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a);
}
OVM_TARGET_AVX2 inline __m256i pi_bits(__m256d a) {
  return _mm256_castpd_si256(a);
}
OVM_TARGET_AVX2 inline __m256d pi_add(__m256d a, std::int64_t c) {
  return _mm256_castsi256_pd(_mm256_add_epi64(pi_bits(a), _mm256_set1_epi64x(c)));
}
OVM_TARGET_AVX2 inline __m256d pi_add(__m256d a, __m256d b) {
  return _mm256_castsi256_pd(_mm256_add_epi64(pi_bits(a), pi_bits(b)));
}
OVM_TARGET_AVX2 inline __m256d pi_sub(__m256d a, __m256d b) {
  return _mm256_castsi256_pd(_mm256_sub_epi64(pi_bits(a), pi_bits(b)));
}
OVM_TARGET_AVX2 inline __m256d pi_and(__m256d a, std::int64_t c) {
  return _mm256_castsi256_pd(_mm256_and_si256(pi_bits(a), _mm256_set1_epi64x(c)));
}
OVM_TARGET_AVX2 inline __m256d pi_or(__m256d a, std::int64_t c) {
  return _mm256_castsi256_pd(_mm256_or_si256(pi_bits(a), _mm256_set1_epi64x(c)));
}
template <int N>
OVM_TARGET_AVX2 __m256d pi_srl(__m256d a) {
  return _mm256_castsi256_pd(_mm256_srli_epi64(pi_bits(a), N));
}
template <int N>
OVM_TARGET_AVX2 __m256d pi_sll(__m256d a) {
  return _mm256_castsi256_pd(_mm256_slli_epi64(pi_bits(a), N));
}
OVM_TARGET_AVX2 inline __m256d pgather(const double* table, __m256d index) {
  return _mm256_i64gather_pd(table, pi_bits(index), 8);
}

// AVX-512 (F and DQ), 8 lanes; masks are pairs with all bits set or clear, as above.
OVM_TARGET_AVX512 inline __m512d pset_as(double a, __m512d*) {
  return _mm512_set1_pd(a);
}
OVM_TARGET_AVX512 inline __m512d pload_as(const double* p, __m512d*) {
  return _mm512_loadu_pd(p);
}
OVM_TARGET_AVX512 inline __m512d pload_bits_as(const std::uint64_t* p, __m512d*) {
  return _mm512_castsi512_pd(_mm512_loadu_si512(p));
}
OVM_TARGET_AVX512 inline void pstore(double* p, __m512d a) {
  _mm512_storeu_pd(p, a);
}
OVM_TARGET_AVX512 inline __m512d padd(__m512d a, __m512d b) {
  return _mm512_add_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d psub(__m512d a, __m512d b) {
  return _mm512_sub_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d pmul(__m512d a, __m512d b) {
  return _mm512_mul_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d pdiv(__m512d a, __m512d b) {
  return _mm512_div_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d psqrt(__m512d a) {
  return _mm512_sqrt_pd(a);
}
OVM_TARGET_AVX512 inline __m512d pmin(__m512d a, __m512d b) {
  return _mm512_min_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d pmax(__m512d a, __m512d b) {
  return _mm512_max_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d mask_pair(__mmask8 m) {
  return _mm512_castsi512_pd(_mm512_movm_epi64(m));
}
OVM_TARGET_AVX512 inline __mmask8 pair_mask(__m512d m) {
  return _mm512_movepi64_mask(_mm512_castpd_si512(m));
}
OVM_TARGET_AVX512 inline __m512d plt(__m512d a, __m512d b) {
  return mask_pair(_mm512_cmp_pd_mask(a, b, _CMP_LT_OQ));
}
OVM_TARGET_AVX512 inline __m512d ple(__m512d a, __m512d b) {
  return mask_pair(_mm512_cmp_pd_mask(a, b, _CMP_LE_OQ));
}
OVM_TARGET_AVX512 inline __m512d pnle(__m512d a, __m512d b) {
  return mask_pair(_mm512_cmp_pd_mask(a, b, _CMP_NLE_UQ));
}  // also where a or b is NaN
OVM_TARGET_AVX512 inline __m512d pand(__m512d a, __m512d b) {
  return _mm512_and_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d por(__m512d a, __m512d b) {
  return _mm512_or_pd(a, b);
}
OVM_TARGET_AVX512 inline __m512d pandnot(__m512d a, __m512d b) {
  return _mm512_andnot_pd(a, b);
}  // ~a & b
OVM_TARGET_AVX512 inline __m512d psel(__m512d m, __m512d a, __m512d b) {
  return _mm512_mask_blend_pd(pair_mask(m), b, a);
}
OVM_TARGET_AVX512 inline int pbits(__m512d m) {
  return pair_mask(m);
}
OVM_TARGET_AVX512 inline __m512d pabs(__m512d a) {
  return _mm512_andnot_pd(_mm512_set1_pd(-0.0), a);
}
OVM_TARGET_AVX512 inline __m512i pi_bits(__m512d a) {
  return _mm512_castpd_si512(a);
}
OVM_TARGET_AVX512 inline __m512d pi_add(__m512d a, std::int64_t c) {
  return _mm512_castsi512_pd(_mm512_add_epi64(pi_bits(a), _mm512_set1_epi64(c)));
}
OVM_TARGET_AVX512 inline __m512d pi_add(__m512d a, __m512d b) {
  return _mm512_castsi512_pd(_mm512_add_epi64(pi_bits(a), pi_bits(b)));
}
OVM_TARGET_AVX512 inline __m512d pi_sub(__m512d a, __m512d b) {
  return _mm512_castsi512_pd(_mm512_sub_epi64(pi_bits(a), pi_bits(b)));
}
OVM_TARGET_AVX512 inline __m512d pi_and(__m512d a, std::int64_t c) {
  return _mm512_castsi512_pd(_mm512_and_si512(pi_bits(a), _mm512_set1_epi64(c)));
}
OVM_TARGET_AVX512 inline __m512d pi_or(__m512d a, std::int64_t c) {
  return _mm512_castsi512_pd(_mm512_or_si512(pi_bits(a), _mm512_set1_epi64(c)));
}
template <int N>
OVM_TARGET_AVX512 __m512d pi_srl(__m512d a) {
  return _mm512_castsi512_pd(_mm512_srli_epi64(pi_bits(a), N));
}
template <int N>
OVM_TARGET_AVX512 __m512d pi_sll(__m512d a) {
  return _mm512_castsi512_pd(_mm512_slli_epi64(pi_bits(a), N));
}
OVM_TARGET_AVX512 inline __m512d pgather(const double* table, __m512d index) {
  return _mm512_i64gather_pd(pi_bits(index), table, 8);
}

#if defined(OVM_SIMD_AVX2)
using Pair = __m256d;  // the build's default pair
#else
using Pair = __m128d;
#endif
#else
struct Pair {
  double v[2];
};
inline Pair pset_as(double a, Pair*) {
  return {{a, a}};
}
inline Pair pload_as(const double* p, Pair*) {
  return {{p[0], p[1]}};
}
inline Pair pload_bits_as(const std::uint64_t* p, Pair*) {  // words as the bits of the lanes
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

// The pair of type P from a double, doubles or words.
template <class P>
P lanes(double a) {
  return pset_as(a, static_cast<P*>(nullptr));
}
template <class P>
P lanes_load(const double* p) {
  return pload_as(p, static_cast<P*>(nullptr));
}
template <class P>
P lanes_load_bits(const std::uint64_t* p) {
  return pload_bits_as(p, static_cast<P*>(nullptr));
}

// The pair type of W lanes, and the lanes of a pair type.
template <int W>
struct PairOfWidth;
template <>
struct PairOfWidth<1> {
  using type = double;
};
#if defined(OVM_SIMD_SSE2)
template <>
struct PairOfWidth<2> {
  using type = __m128d;
};
template <>
struct PairOfWidth<4> {
  using type = __m256d;
};
template <>
struct PairOfWidth<8> {
  using type = __m512d;
};
#else
template <>
struct PairOfWidth<2> {
  using type = Pair;
};
#endif
template <class P>
inline constexpr int kWidth = static_cast<int>(sizeof(P) / sizeof(double));
inline constexpr int kPairLanes = static_cast<int>(sizeof(Pair) / sizeof(double));  // default

inline Pair pset(double a) {
  return pset_as(a, static_cast<Pair*>(nullptr));
}
inline Pair pload(const double* p) {
  return pload_as(p, static_cast<Pair*>(nullptr));
}
inline Pair pload_bits(const std::uint64_t* p) {  // words as the bits of the lanes
  return pload_bits_as(p, static_cast<Pair*>(nullptr));
}

}  // namespace ovm::simd
