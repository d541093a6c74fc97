// GCC 12 reports its own AVX-512 intrinsics' undefined source operands as uninitialized
// (GCC bug 105593) where they are inlined: silenced for the intrinsics headers' lines only,
// which rng.hpp includes first (through Random123).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "ovm/simulation/rng.hpp"

#if defined(__x86_64__) && defined(__SSE2__)
#include <immintrin.h>
#define OVM_RNG_SSE2 1
#if defined(__GNUC__)
#define OVM_RNG_AVX2 1  // functions with the avx2 and avx512f targets, used where the CPU has them
#endif
#endif
#pragma GCC diagnostic pop

namespace ovm {

namespace {

#ifdef OVM_RNG_SSE2
// Four 32 x 32 -> 64 bit products at once: the low and high halves, lane by lane.
inline __m128i mulhilo(__m128i a, __m128i m, __m128i& hi) {
  const __m128i even = _mm_mul_epu32(a, m);                     // lanes 0 and 2
  const __m128i odd = _mm_mul_epu32(_mm_srli_epi64(a, 32), m);  // lanes 1 and 3
  const __m128i low32 = _mm_set_epi32(0, -1, 0, -1);
  hi = _mm_or_si128(_mm_srli_epi64(even, 32), _mm_andnot_si128(low32, odd));
  return _mm_or_si128(_mm_and_si128(even, low32), _mm_slli_epi64(odd, 32));
}

// Philox4x32-10 on four counters (b, b + 1, b + 2, b + 3, c1, c2, c3) at once, for blocks
// b0 .. b0 + count - 1 four at a time; returns how many (a multiple of 4).
int philox4(std::uint32_t b0, std::uint32_t c1, std::uint32_t c2, std::uint32_t c3,
            std::uint32_t key0, std::uint32_t key1, int count, std::uint64_t* out) {
  const __m128i m0 = _mm_set1_epi32(static_cast<int>(0xD2511F53u));
  const __m128i m1 = _mm_set1_epi32(static_cast<int>(0xCD9E8D57u));
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    const std::uint32_t b = b0 + static_cast<std::uint32_t>(i);
    __m128i x0 = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(b)), _mm_set_epi32(3, 2, 1, 0));
    __m128i x1 = _mm_set1_epi32(static_cast<int>(c1));
    __m128i x2 = _mm_set1_epi32(static_cast<int>(c2));
    __m128i x3 = _mm_set1_epi32(static_cast<int>(c3));
    std::uint32_t k0 = key0, k1 = key1;
    for (int r = 0; r < 10; ++r) {
      if (r > 0) k0 += 0x9E3779B9u, k1 += 0xBB67AE85u;
      __m128i hi0, hi1;
      const __m128i lo0 = mulhilo(x0, m0, hi0);
      const __m128i lo1 = mulhilo(x2, m1, hi1);
      x0 = _mm_xor_si128(_mm_xor_si128(hi1, x1), _mm_set1_epi32(static_cast<int>(k0)));
      x1 = lo1;
      x2 = _mm_xor_si128(_mm_xor_si128(hi0, x3), _mm_set1_epi32(static_cast<int>(k1)));
      x3 = lo0;
    }
    const __m128i e01 = _mm_unpacklo_epi32(x0, x1), o01 = _mm_unpacklo_epi32(x2, x3);
    const __m128i e23 = _mm_unpackhi_epi32(x0, x1), o23 = _mm_unpackhi_epi32(x2, x3);
    __m128i* const o = reinterpret_cast<__m128i*>(out + 2 * i);
    _mm_storeu_si128(o, _mm_unpacklo_epi64(e01, o01));
    _mm_storeu_si128(o + 1, _mm_unpackhi_epi64(e01, o01));
    _mm_storeu_si128(o + 2, _mm_unpacklo_epi64(e23, o23));
    _mm_storeu_si128(o + 3, _mm_unpackhi_epi64(e23, o23));
  }
  return i;
}
#endif

#ifdef OVM_RNG_AVX2
// The same on eight counters (only integer instructions: the words are identical).
__attribute__((target("avx2"))) inline __m256i mulhilo8(__m256i a, __m256i m, __m256i& hi) {
  const __m256i even = _mm256_mul_epu32(a, m);
  const __m256i odd = _mm256_mul_epu32(_mm256_srli_epi64(a, 32), m);
  hi = _mm256_blend_epi32(_mm256_srli_epi64(even, 32), odd, 0xaa);  // odd lanes from odd
  return _mm256_mullo_epi32(a, m);
}

// Philox4x32-10 on eight counters (b, b + 1, ..., b + 7, c1, c2, c3) in (x0, x1, x2, x3), with
// the round keys k0[r], k1[r] broadcast; rounds fully unrolled.
__attribute__((target("avx2"), always_inline)) inline void philox8_rounds(__m256i& x0, __m256i& x1,
                                                                          __m256i& x2, __m256i& x3,
                                                                          const __m256i* k0,
                                                                          const __m256i* k1) {
  const __m256i m0 = _mm256_set1_epi32(static_cast<int>(0xD2511F53u));
  const __m256i m1 = _mm256_set1_epi32(static_cast<int>(0xCD9E8D57u));
#pragma GCC unroll 10
  for (int r = 0; r < 10; ++r) {
    __m256i hi0, hi1;
    const __m256i lo0 = mulhilo8(x0, m0, hi0);
    const __m256i lo1 = mulhilo8(x2, m1, hi1);
    x0 = _mm256_xor_si256(_mm256_xor_si256(hi1, x1), k0[r]);
    x1 = lo1;
    x2 = _mm256_xor_si256(_mm256_xor_si256(hi0, x3), k1[r]);
    x3 = lo0;
  }
}

// Words (0, 1) and (2, 3) of each of the eight blocks as two 64-bit words, block after block
// (the unpacks work within 128-bit halves: blocks 0, 1, 4, 5 and 2, 3, 6, 7).
__attribute__((target("avx2"), always_inline)) inline void store8(__m256i x0, __m256i x1,
                                                                  __m256i x2, __m256i x3,
                                                                  std::uint64_t* out) {
  const __m256i e01 = _mm256_unpacklo_epi32(x0, x1), o01 = _mm256_unpacklo_epi32(x2, x3);
  const __m256i e23 = _mm256_unpackhi_epi32(x0, x1), o23 = _mm256_unpackhi_epi32(x2, x3);
  const __m256i blk[4] = {_mm256_unpacklo_epi64(e01, o01), _mm256_unpackhi_epi64(e01, o01),
                          _mm256_unpacklo_epi64(e23, o23), _mm256_unpackhi_epi64(e23, o23)};
  for (int k = 0; k < 4; ++k) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k), _mm256_castsi256_si128(blk[k]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * (k + 4)),
                     _mm256_extracti128_si256(blk[k], 1));
  }
}

// Blocks b0 .. b0 + count - 1 (a multiple of 8 of them; returns how many), sixteen at a time
// where it can: two independent groups of eight keep the multipliers busy.
__attribute__((target("avx2"))) int philox8(std::uint32_t b0, std::uint32_t c1, std::uint32_t c2,
                                            std::uint32_t c3, std::uint32_t key0,
                                            std::uint32_t key1, int count, std::uint64_t* out) {
  __m256i k0[10], k1[10];
  std::uint32_t a0 = key0, a1 = key1;
  for (int r = 0; r < 10; ++r) {
    k0[r] = _mm256_set1_epi32(static_cast<int>(a0));
    k1[r] = _mm256_set1_epi32(static_cast<int>(a1));
    a0 += 0x9E3779B9u, a1 += 0xBB67AE85u;
  }
  const __m256i lane = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  const __m256i y1 = _mm256_set1_epi32(static_cast<int>(c1));
  const __m256i y2 = _mm256_set1_epi32(static_cast<int>(c2));
  const __m256i y3 = _mm256_set1_epi32(static_cast<int>(c3));
  int i = 0;
  for (; i + 16 <= count; i += 16) {
    const std::uint32_t b = b0 + static_cast<std::uint32_t>(i);
    __m256i x0 = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(b)), lane), x1 = y1, x2 = y2,
            x3 = y3;
    __m256i z0 = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(b + 8)), lane), z1 = y1,
            z2 = y2, z3 = y3;
    philox8_rounds(x0, x1, x2, x3, k0, k1);
    philox8_rounds(z0, z1, z2, z3, k0, k1);
    store8(x0, x1, x2, x3, out + 2 * i);
    store8(z0, z1, z2, z3, out + 2 * (i + 8));
  }
  for (; i + 8 <= count; i += 8) {
    const std::uint32_t b = b0 + static_cast<std::uint32_t>(i);
    __m256i x0 = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(b)), lane), x1 = y1, x2 = y2,
            x3 = y3;
    philox8_rounds(x0, x1, x2, x3, k0, k1);
    store8(x0, x1, x2, x3, out + 2 * i);
  }
  return i;
}

// The same on sixteen counters a vector (AVX-512 F), thirty-two at a time.
__attribute__((target("avx512f"), always_inline)) inline __m512i mulhilo16(__m512i a, __m512i m,
                                                                           __m512i& hi) {
  const __m512i even = _mm512_mul_epu32(a, m);
  const __m512i odd = _mm512_mul_epu32(_mm512_srli_epi64(a, 32), m);
  hi = _mm512_mask_blend_epi32(0xaaaa, _mm512_srli_epi64(even, 32), odd);
  return _mm512_mask_blend_epi32(0xaaaa, even, _mm512_slli_epi64(odd, 32));
}

__attribute__((target("avx512f"), always_inline)) inline void philox16_rounds(
    __m512i& x0, __m512i& x1, __m512i& x2, __m512i& x3, const __m512i* k0, const __m512i* k1) {
  const __m512i m0 = _mm512_set1_epi32(static_cast<int>(0xD2511F53u));
  const __m512i m1 = _mm512_set1_epi32(static_cast<int>(0xCD9E8D57u));
#pragma GCC unroll 10
  for (int r = 0; r < 10; ++r) {
    __m512i hi0, hi1;
    const __m512i lo0 = mulhilo16(x0, m0, hi0);
    const __m512i lo1 = mulhilo16(x2, m1, hi1);
    x0 = _mm512_xor_si512(_mm512_xor_si512(hi1, x1), k0[r]);
    x1 = lo1;
    x2 = _mm512_xor_si512(_mm512_xor_si512(hi0, x3), k1[r]);
    x3 = lo0;
  }
}

// The sixteen blocks' words in order (the unpacks work within 128-bit quarters: quarter q of
// the k-th unpacked vector is block 4 q + k).
__attribute__((target("avx512f"), always_inline)) inline void store16(__m512i x0, __m512i x1,
                                                                      __m512i x2, __m512i x3,
                                                                      std::uint64_t* out) {
  const __m512i e01 = _mm512_unpacklo_epi32(x0, x1), o01 = _mm512_unpacklo_epi32(x2, x3);
  const __m512i e23 = _mm512_unpackhi_epi32(x0, x1), o23 = _mm512_unpackhi_epi32(x2, x3);
  const __m512i blk[4] = {_mm512_unpacklo_epi64(e01, o01), _mm512_unpackhi_epi64(e01, o01),
                          _mm512_unpacklo_epi64(e23, o23), _mm512_unpackhi_epi64(e23, o23)};
  for (int k = 0; k < 4; ++k) {
    __m128i* const o = reinterpret_cast<__m128i*>(out);
    _mm_storeu_si128(o + k, _mm512_castsi512_si128(blk[k]));
    _mm_storeu_si128(o + 4 + k, _mm512_extracti32x4_epi32(blk[k], 1));
    _mm_storeu_si128(o + 8 + k, _mm512_extracti32x4_epi32(blk[k], 2));
    _mm_storeu_si128(o + 12 + k, _mm512_extracti32x4_epi32(blk[k], 3));
  }
}

__attribute__((target("avx512f"))) int philox16(std::uint32_t b0, std::uint32_t c1,
                                                std::uint32_t c2, std::uint32_t c3,
                                                std::uint32_t key0, std::uint32_t key1, int count,
                                                std::uint64_t* out) {
  __m512i k0[10], k1[10];
  std::uint32_t a0 = key0, a1 = key1;
  for (int r = 0; r < 10; ++r) {
    k0[r] = _mm512_set1_epi32(static_cast<int>(a0));
    k1[r] = _mm512_set1_epi32(static_cast<int>(a1));
    a0 += 0x9E3779B9u, a1 += 0xBB67AE85u;
  }
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i y1 = _mm512_set1_epi32(static_cast<int>(c1));
  const __m512i y2 = _mm512_set1_epi32(static_cast<int>(c2));
  const __m512i y3 = _mm512_set1_epi32(static_cast<int>(c3));
  int i = 0;
  for (; i + 32 <= count; i += 32) {
    const std::uint32_t b = b0 + static_cast<std::uint32_t>(i);
    __m512i x0 = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(b)), lane), x1 = y1, x2 = y2,
            x3 = y3;
    __m512i z0 = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(b + 16)), lane), z1 = y1,
            z2 = y2, z3 = y3;
    philox16_rounds(x0, x1, x2, x3, k0, k1);
    philox16_rounds(z0, z1, z2, z3, k0, k1);
    store16(x0, x1, x2, x3, out + 2 * i);
    store16(z0, z1, z2, z3, out + 2 * (i + 16));
  }
  for (; i + 16 <= count; i += 16) {
    const std::uint32_t b = b0 + static_cast<std::uint32_t>(i);
    __m512i x0 = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(b)), lane), x1 = y1, x2 = y2,
            x3 = y3;
    philox16_rounds(x0, x1, x2, x3, k0, k1);
    store16(x0, x1, x2, x3, out + 2 * i);
  }
  return i;
}
#endif

}  // namespace

void PhiloxStream::blocks(StreamTag tag, std::uint64_t first, int count, std::uint64_t* out,
                          simd::Isa isa) const {
  int i = 0;
#ifdef OVM_RNG_SSE2
  // Philox4x32-10 (Salmon et al. 2011, as in Random123's philox.h) on several counters at once;
  // the counters differ in word 0 only, so word 0 must not wrap within the run.
  if ((first & 0xffffffffu) + static_cast<std::uint64_t>(count) <= 0x100000000u) {
    const std::uint32_t b0 = static_cast<std::uint32_t>(first);
    const std::uint32_t c1 = static_cast<std::uint32_t>((first >> 32) & 0x0fffffffu) |
                             (static_cast<std::uint32_t>(tag) << 28);
    const std::uint32_t c2 = static_cast<std::uint32_t>(path_);
    const std::uint32_t c3 = static_cast<std::uint32_t>(path_ >> 32);
#ifdef OVM_RNG_AVX2
    static const simd::Isa widest = simd::resolve_isa(simd::Isa::automatic);
    isa = isa == simd::Isa::automatic ? widest : simd::resolve_isa(isa);
    if (isa == simd::Isa::avx512) i = philox16(b0, c1, c2, c3, key_[0], key_[1], count, out);
    if ((isa == simd::Isa::avx512 || isa == simd::Isa::avx2) && i + 8 <= count) {
      i += philox8(b0 + static_cast<std::uint32_t>(i), c1, c2, c3, key_[0], key_[1], count - i,
                   out + 2 * i);
    }
#else
    (void)isa;
#endif
    i += philox4(b0 + static_cast<std::uint32_t>(i), c1, c2, c3, key_[0], key_[1], count - i,
                 out + 2 * i);
  }
#endif
  for (; i < count; ++i) {
    const std::array<std::uint32_t, 4> b = block(tag, first + static_cast<std::uint64_t>(i));
    out[2 * i] = join(b[0], b[1]);
    out[2 * i + 1] = join(b[2], b[3]);
  }
}

}  // namespace ovm
