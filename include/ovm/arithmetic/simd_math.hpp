// exp and log for the path simulation (not for proofs: the enclosures of interval.hpp take
// theirs from MPFR). Written once on a lane type L (a double, or a simd_pair.hpp pair) from
// the correctly rounded lane operations only, so every lane of every pair variant (SSE2, AVX2,
// portable) gives the bits the double version gives: the simulation's paths do not depend on
// the machine. Accuracy (tests/unit/test_simd_math.cpp, against MPFR at 256 bits): exp within
// 1.5 ulp (the table's rounding adds to the polynomial's), log within 1 ulp.
#pragma once

#include <cstdint>
#include <limits>

#include "ovm/arithmetic/simd_pair.hpp"

namespace ovm::simd {

// Whether any lane of the mask m is set.
template <class L>
bool pany(L m) {
  return pbits(m) != 0;
}

// Bit patterns of the exponent operations.
inline constexpr double kMagic = 0x1.8p52;  // adding it rounds to an integer, kept in the low bits
inline constexpr std::int64_t kMagicBits = 0x4338000000000000;     // 1.5 2^52
inline constexpr std::int64_t kTwo52Bits = 0x4330000000000000;     // 2^52
inline constexpr std::int64_t kOneBits = 0x3ff0000000000000;       // 1.0
inline constexpr std::int64_t kFractionMask = 0x000fffffffffffff;  // the 52 fraction bits

// For positive normal x = m 2^e, m in [1, 2): the exponent e (as a double) and m.
template <class L>
L pexponent(L x) {
  return psub(pi_or(pi_srl<52>(x), kTwo52Bits), lanes<L>(0x1p52 + 1023));
}
template <class L>
L psignificand(L x) {
  return pi_or(pi_and(x, kFractionMask), kOneBits);
}

// 2^(j/64), j = 0, ..., 63, correctly rounded (checked against MPFR by the tests).
inline constexpr double kExp2Table[64] = {
    0x1.0000000000000p+0, 0x1.02c9a3e778061p+0, 0x1.059b0d3158574p+0, 0x1.0874518759bc8p+0,
    0x1.0b5586cf9890fp+0, 0x1.0e3ec32d3d1a2p+0, 0x1.11301d0125b51p+0, 0x1.1429aaea92de0p+0,
    0x1.172b83c7d517bp+0, 0x1.1a35beb6fcb75p+0, 0x1.1d4873168b9aap+0, 0x1.2063b88628cd6p+0,
    0x1.2387a6e756238p+0, 0x1.26b4565e27cddp+0, 0x1.29e9df51fdee1p+0, 0x1.2d285a6e4030bp+0,
    0x1.306fe0a31b715p+0, 0x1.33c08b26416ffp+0, 0x1.371a7373aa9cbp+0, 0x1.3a7db34e59ff7p+0,
    0x1.3dea64c123422p+0, 0x1.4160a21f72e2ap+0, 0x1.44e086061892dp+0, 0x1.486a2b5c13cd0p+0,
    0x1.4bfdad5362a27p+0, 0x1.4f9b2769d2ca7p+0, 0x1.5342b569d4f82p+0, 0x1.56f4736b527dap+0,
    0x1.5ab07dd485429p+0, 0x1.5e76f15ad2148p+0, 0x1.6247eb03a5585p+0, 0x1.6623882552225p+0,
    0x1.6a09e667f3bcdp+0, 0x1.6dfb23c651a2fp+0, 0x1.71f75e8ec5f74p+0, 0x1.75feb564267c9p+0,
    0x1.7a11473eb0187p+0, 0x1.7e2f336cf4e62p+0, 0x1.82589994cce13p+0, 0x1.868d99b4492edp+0,
    0x1.8ace5422aa0dbp+0, 0x1.8f1ae99157736p+0, 0x1.93737b0cdc5e5p+0, 0x1.97d829fde4e50p+0,
    0x1.9c49182a3f090p+0, 0x1.a0c667b5de565p+0, 0x1.a5503b23e255dp+0, 0x1.a9e6b5579fdbfp+0,
    0x1.ae89f995ad3adp+0, 0x1.b33a2b84f15fbp+0, 0x1.b7f76f2fb5e47p+0, 0x1.bcc1e904bc1d2p+0,
    0x1.c199bdd85529cp+0, 0x1.c67f12e57d14bp+0, 0x1.cb720dcef9069p+0, 0x1.d072d4a07897cp+0,
    0x1.d5818dcfba487p+0, 0x1.da9e603db3285p+0, 0x1.dfc97337b9b5fp+0, 0x1.e502ee78b3ff6p+0,
    0x1.ea4afa2a490dap+0, 0x1.efa1bee615a27p+0, 0x1.f50765b6e4540p+0, 0x1.fa7c1819e90d8p+0,
};

// e^x. x = (64 m + j) ln(2)/64 + r, k = 64 m + j = round(64 x / ln 2), |r| <= ln(2)/128 + tiny
// (Cody and Waite: k times the 32-bit head of ln(2)/64 is exact), e^r - 1 by its Taylor
// polynomial of degree 5 (remainder below 4e-17), and 2^(j/64) from the table. For |x| <= 708
// (all lanes) the result is normal and 2^m is added to its exponent; otherwise x is clamped to
// [-746, 710] (beyond, e^x rounds to 0 or overflows anyway) and 2^m applied as 2^m1 2^m2,
// m1 + m2 = m, so that overflow gives +inf and a subnormal result is rounded once; the two
// ways agree on normal results, so a lane's bits do not depend on the other lanes. NaN gives
// NaN (minpd and maxpd return their second operand for a NaN).
namespace detail {
inline constexpr std::int64_t kExpBias = 64 * 4096;  // k + kExpBias > 0; 4096 << 52 wraps to 0
template <class L>
[[gnu::always_inline]] inline L exp_core(const L& x, L& kb) {
  constexpr double kHi = 0x1.62e42fee00000p-7, kLo = 0x1.a39ef35793c76p-39;  // ln(2)/64
  const L t = padd(pmul(x, lanes<L>(0x1.71547652b82fep+6)), lanes<L>(kMagic));
  const L k = psub(t, lanes<L>(kMagic));
  const L r = psub(psub(x, pmul(k, lanes<L>(kHi))), pmul(k, lanes<L>(kLo)));
  const L r2 = pmul(r, r);
  const L c23 = padd(lanes<L>(0x1p-1), pmul(r, lanes<L>(0x1.5555555555555p-3)));
  const L c45 = padd(lanes<L>(0x1.5555555555555p-5), pmul(r, lanes<L>(0x1.1111111111111p-7)));
  const L q = padd(r, pmul(r2, padd(c23, pmul(r2, c45))));  // e^r - 1
  kb = pi_add(t, kExpBias - kMagicBits);                    // 64 (m + 4096) + j
  const L table = pgather(kExp2Table, pi_and(kb, 63));
  return padd(table, pmul(table, q));  // 2^(j/64) e^r
}
template <class L>
[[gnu::always_inline]] inline L exp_wide_body(const L& x0) {
  const L x = pmin(lanes<L>(710.0), pmax(lanes<L>(-746.0), x0));
  L kb;
  const L y = exp_core(x, kb);
  const L mb = pi_srl<6>(kb), mb1 = pi_srl<1>(mb);                        // m + 4096, m1 + 2048
  const L s1 = pi_sll<52>(pi_add(mb1, std::int64_t{-1025}));              // 2^m1, m1 = floor(m/2)
  const L s2 = pi_sll<52>(pi_add(pi_sub(mb, mb1), std::int64_t{-1025}));  // 2^m2, m2 = m - m1
  return pmul(pmul(y, s1), s2);
}
// Out of line: the rare branch of exp_lanes (one function per pair type, the AVX2 one compiled
// for AVX2 so that it keeps its lanes in registers).
template <class L>
[[gnu::noinline]] L exp_wide(L x) {
  return exp_wide_body(x);
}
#if defined(OVM_SIMD_SSE2)
[[gnu::noinline]] OVM_TARGET_AVX2 __m256d exp_wide(__m256d x);    // in simd_dispatch.cpp
[[gnu::noinline]] OVM_TARGET_AVX512 __m512d exp_wide(__m512d x);  // in simd_dispatch.cpp
#endif
}  // namespace detail

template <class L>
[[gnu::always_inline]] inline L exp_lanes(const L& x) {
  if (pany(pnle(pabs(x), lanes<L>(708.0)))) [[unlikely]]
    return detail::exp_wide(x);
  L kb;
  const L y = detail::exp_core(x, kb);
  return pi_add(y, pi_sll<46>(pi_and(kb, ~std::int64_t{63})));  // y 2^m
}

// log x. x = m 2^e with m in [sqrt(1/2), sqrt(2)) (subnormals scaled by 2^54 first), f = m - 1
// (exact), and log m = 2 atanh(s), s = f/(2 + f), |s| < 0.1716, as in fdlibm:
// log m = f - (f^2/2 - s (f^2/2 + R)), R = 2 s^2/3 + 2 s^4/5 + ... to s^18 (remainder below
// 3e-17 relative), so that the leading f is exact; e ln 2 in two parts. log 0 = -inf,
// log x = NaN for x < 0, log inf = inf, NaN gives NaN.
template <class L>
[[gnu::always_inline]] inline L log_lanes(const L& x) {
  constexpr double kLn2Hi = 0x1.62e42fee00000p-1, kLn2Lo = 0x1.a39ef35793c76p-33;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kCoef[9] = {
      // 2/(2j + 1), j = 9, ..., 1
      0x1.af286bca1af28p-4, 0x1.e1e1e1e1e1e1ep-4, 0x1.1111111111111p-3,
      0x1.3b13b13b13b14p-3, 0x1.745d1745d1746p-3, 0x1.c71c71c71c71cp-3,
      0x1.2492492492492p-2, 0x1.999999999999ap-2, 0x1.5555555555555p-1};
  const L subnormal = plt(x, lanes<L>(0x1p-1022));
  const L xs = psel(subnormal, pmul(x, lanes<L>(0x1p54)), x);
  L e = psub(pexponent(xs), psel(subnormal, lanes<L>(54.0), lanes<L>(0.0)));
  L m = psignificand(xs);
  const L big = plt(lanes<L>(0x1.6a09e667f3bcdp+0), m);  // m > sqrt 2: halve it
  m = psel(big, pmul(m, lanes<L>(0.5)), m);
  e = psel(big, padd(e, lanes<L>(1.0)), e);
  const L f = psub(m, lanes<L>(1.0));
  const L s = pdiv(f, padd(lanes<L>(2.0), f));
  const L z = pmul(s, s);
  L q = lanes<L>(kCoef[0]);
#pragma GCC unroll 16
  for (int i = 1; i < 9; ++i) q = padd(pmul(q, z), lanes<L>(kCoef[i]));
  const L hfsq = pmul(lanes<L>(0.5), pmul(f, f));
  const L corr = padd(pmul(s, padd(hfsq, pmul(z, q))), pmul(e, lanes<L>(kLn2Lo)));
  L y = psub(pmul(e, lanes<L>(kLn2Hi)), psub(psub(hfsq, corr), f));
  y = psel(ple(x, lanes<L>(0.0)), lanes<L>(-kInf), y);
  y = psel(plt(x, lanes<L>(0.0)), lanes<L>(std::numeric_limits<double>::quiet_NaN()), y);
  y = psel(ple(lanes<L>(kInf), x), lanes<L>(kInf), y);
  return psel(ple(x, lanes<L>(kInf)), y, x);  // a NaN x fails every comparison
}

}  // namespace ovm::simd
