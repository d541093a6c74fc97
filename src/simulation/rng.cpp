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

constexpr int kAcross = PhiloxStream::kAcross;

// The round keys of Philox4x32-10 for a key.
struct RoundKeys {
  std::uint32_t k0[10], k1[10];
  RoundKeys(std::uint32_t key0, std::uint32_t key1) {
    for (int r = 0; r < 10; ++r) {
      k0[r] = key0, k1[r] = key1;
      key0 += 0x9E3779B9u, key1 += 0xBB67AE85u;
    }
  }
};

// Counter words 2 and 3 (the path) of the kAcross paths path, path + 1, ..., in the lane order
// of vectors of `width` 32-bit lanes: the 32-bit unpacks that pair words 0, 1 (2, 3) of a block
// take lanes 0, 1 of every 128-bit chunk into their low half and lanes 2, 3 into their high
// half, so lane 4c + r (r < 4) of a vector holds the path whose words land in place 2c + r
// (r < 2) or width/2 + 2c + r - 2 of the unpacked ones: they come out in path order.
struct PathWords {
  alignas(64) std::uint32_t lo[kAcross], hi[kAcross];
  PathWords(std::uint64_t path, int width) {
    for (int i = 0; i < kAcross; ++i) {
      const int k = i % width, c = k / 4, r = k % 4;
      const std::uint64_t at = path + static_cast<std::uint64_t>(
                                          i - k + (r < 2 ? 2 * c + r : width / 2 + 2 * c + r - 2));
      lo[i] = static_cast<std::uint32_t>(at);
      hi[i] = static_cast<std::uint32_t>(at >> 32);
    }
  }
};

// Counter word 1 of block b of the stream whose tag is in bits 28-31 of `tag` (as block()).
inline std::uint32_t counter1(std::uint32_t tag, std::uint64_t b) {
  return static_cast<std::uint32_t>((b >> 32) & 0x0fffffffu) | tag;
}

#ifdef OVM_RNG_SSE2
// Four 32 x 32 -> 64 bit products at once: the low and high halves, lane by lane.
inline __m128i mulhilo(__m128i a, __m128i m, __m128i& hi) {
  const __m128i even = _mm_mul_epu32(a, m);                     // lanes 0 and 2
  const __m128i odd = _mm_mul_epu32(_mm_srli_epi64(a, 32), m);  // lanes 1 and 3
  const __m128i low32 = _mm_set_epi32(0, -1, 0, -1);
  hi = _mm_or_si128(_mm_srli_epi64(even, 32), _mm_andnot_si128(low32, odd));
  return _mm_or_si128(_mm_and_si128(even, low32), _mm_slli_epi64(odd, 32));
}

// Philox4x32-10 on four counters (x0, x1, x2, x3) at once, with the round keys k0[r], k1[r]
// broadcast.
inline void philox4_rounds(__m128i& x0, __m128i& x1, __m128i& x2, __m128i& x3, const __m128i* k0,
                           const __m128i* k1) {
  const __m128i m0 = _mm_set1_epi32(static_cast<int>(0xD2511F53u));
  const __m128i m1 = _mm_set1_epi32(static_cast<int>(0xCD9E8D57u));
#pragma GCC unroll 10
  for (int r = 0; r < 10; ++r) {
    __m128i hi0, hi1;
    const __m128i lo0 = mulhilo(x0, m0, hi0);
    const __m128i lo1 = mulhilo(x2, m1, hi1);
    x0 = _mm_xor_si128(_mm_xor_si128(hi1, x1), k0[r]);
    x1 = lo1;
    x2 = _mm_xor_si128(_mm_xor_si128(hi0, x3), k1[r]);
    x3 = lo0;
  }
}

// The words (0, 1) of the four paths of a vector to w01, (2, 3) to w23, in path order.
inline void store4(__m128i x0, __m128i x1, __m128i x2, __m128i x3, std::uint64_t* w01,
                   std::uint64_t* w23) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(w01), _mm_unpacklo_epi32(x0, x1));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(w01 + 2), _mm_unpackhi_epi32(x0, x1));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(w23), _mm_unpacklo_epi32(x2, x3));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(w23 + 2), _mm_unpackhi_epi32(x2, x3));
}

// Blocks first .. first + count - 1 of the kAcross paths of pw (PhiloxStream::blocks_across),
// four paths a vector, two independent vectors at a time to keep the multipliers busy.
void philox4_across(const PathWords& pw, std::uint32_t tag, std::uint64_t first, int count,
                    const RoundKeys& rk, std::uint64_t (*out)[kAcross]) {
  __m128i k0[10], k1[10];
  for (int r = 0; r < 10; ++r) {
    k0[r] = _mm_set1_epi32(static_cast<int>(rk.k0[r]));
    k1[r] = _mm_set1_epi32(static_cast<int>(rk.k1[r]));
  }
  const __m128i* const lo = reinterpret_cast<const __m128i*>(pw.lo);
  const __m128i* const hi = reinterpret_cast<const __m128i*>(pw.hi);
  for (int i = 0; i < count; ++i) {
    const std::uint64_t b = first + static_cast<std::uint64_t>(i);
    const __m128i c0 = _mm_set1_epi32(static_cast<int>(b)), c1 = _mm_set1_epi32(counter1(tag, b));
    for (int g = 0; g < kAcross / 4; g += 2) {
      __m128i x0 = c0, x1 = c1, x2 = _mm_load_si128(lo + g), x3 = _mm_load_si128(hi + g);
      __m128i z0 = c0, z1 = c1, z2 = _mm_load_si128(lo + g + 1), z3 = _mm_load_si128(hi + g + 1);
      philox4_rounds(x0, x1, x2, x3, k0, k1);
      philox4_rounds(z0, z1, z2, z3, k0, k1);
      store4(x0, x1, x2, x3, out[2 * i] + 4 * g, out[2 * i + 1] + 4 * g);
      store4(z0, z1, z2, z3, out[2 * i] + 4 * g + 4, out[2 * i + 1] + 4 * g + 4);
    }
  }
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

__attribute__((target("avx2"), always_inline)) inline void store8(__m256i x0, __m256i x1,
                                                                  __m256i x2, __m256i x3,
                                                                  std::uint64_t* w01,
                                                                  std::uint64_t* w23) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(w01), _mm256_unpacklo_epi32(x0, x1));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(w01 + 4), _mm256_unpackhi_epi32(x0, x1));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(w23), _mm256_unpacklo_epi32(x2, x3));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(w23 + 4), _mm256_unpackhi_epi32(x2, x3));
}

// Eight paths a vector, both vectors of the sixteen paths at a time.
__attribute__((target("avx2"))) void philox8_across(const PathWords& pw, std::uint32_t tag,
                                                    std::uint64_t first, int count,
                                                    const RoundKeys& rk,
                                                    std::uint64_t (*out)[kAcross]) {
  __m256i k0[10], k1[10];
  for (int r = 0; r < 10; ++r) {
    k0[r] = _mm256_set1_epi32(static_cast<int>(rk.k0[r]));
    k1[r] = _mm256_set1_epi32(static_cast<int>(rk.k1[r]));
  }
  const __m256i* const lo = reinterpret_cast<const __m256i*>(pw.lo);
  const __m256i* const hi = reinterpret_cast<const __m256i*>(pw.hi);
  for (int i = 0; i < count; ++i) {
    const std::uint64_t b = first + static_cast<std::uint64_t>(i);
    const __m256i c0 = _mm256_set1_epi32(static_cast<int>(b));
    const __m256i c1 = _mm256_set1_epi32(static_cast<int>(counter1(tag, b)));
    __m256i x0 = c0, x1 = c1, x2 = _mm256_load_si256(lo), x3 = _mm256_load_si256(hi);
    __m256i z0 = c0, z1 = c1, z2 = _mm256_load_si256(lo + 1), z3 = _mm256_load_si256(hi + 1);
    philox8_rounds(x0, x1, x2, x3, k0, k1);
    philox8_rounds(z0, z1, z2, z3, k0, k1);
    store8(x0, x1, x2, x3, out[2 * i], out[2 * i + 1]);
    store8(z0, z1, z2, z3, out[2 * i] + 8, out[2 * i + 1] + 8);
  }
}

// The same on sixteen counters a vector (AVX-512 F).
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

__attribute__((target("avx512f"), always_inline)) inline void store16(__m512i x0, __m512i x1,
                                                                      __m512i x2, __m512i x3,
                                                                      std::uint64_t* w01,
                                                                      std::uint64_t* w23) {
  _mm512_storeu_si512(w01, _mm512_unpacklo_epi32(x0, x1));
  _mm512_storeu_si512(w01 + 8, _mm512_unpackhi_epi32(x0, x1));
  _mm512_storeu_si512(w23, _mm512_unpacklo_epi32(x2, x3));
  _mm512_storeu_si512(w23 + 8, _mm512_unpackhi_epi32(x2, x3));
}

// Sixteen paths a vector, two blocks at a time (for an odd count the last one twice).
__attribute__((target("avx512f"))) void philox16_across(const PathWords& pw, std::uint32_t tag,
                                                        std::uint64_t first, int count,
                                                        const RoundKeys& rk,
                                                        std::uint64_t (*out)[kAcross]) {
  __m512i k0[10], k1[10];
  for (int r = 0; r < 10; ++r) {
    k0[r] = _mm512_set1_epi32(static_cast<int>(rk.k0[r]));
    k1[r] = _mm512_set1_epi32(static_cast<int>(rk.k1[r]));
  }
  const __m512i lo = _mm512_load_si512(pw.lo), hi = _mm512_load_si512(pw.hi);
  for (int i = 0; i < count; i += 2) {
    const int i2 = i + 1 < count ? i + 1 : i;
    const std::uint64_t b = first + static_cast<std::uint64_t>(i);
    const std::uint64_t b2 = first + static_cast<std::uint64_t>(i2);
    __m512i x0 = _mm512_set1_epi32(static_cast<int>(b));
    __m512i x1 = _mm512_set1_epi32(static_cast<int>(counter1(tag, b))), x2 = lo, x3 = hi;
    __m512i z0 = _mm512_set1_epi32(static_cast<int>(b2));
    __m512i z1 = _mm512_set1_epi32(static_cast<int>(counter1(tag, b2))), z2 = lo, z3 = hi;
    philox16_rounds(x0, x1, x2, x3, k0, k1);
    philox16_rounds(z0, z1, z2, z3, k0, k1);
    store16(x0, x1, x2, x3, out[2 * i], out[2 * i + 1]);
    store16(z0, z1, z2, z3, out[2 * i2], out[2 * i2 + 1]);
  }
}
#endif

}  // namespace

void PhiloxStream::blocks_across(StreamTag tag, std::uint64_t first, int count,
                                 std::uint64_t (*out)[kAcross], simd::Isa isa) const {
#ifdef OVM_RNG_SSE2
  // Philox4x32-10 (Salmon et al. 2011, as in Random123's philox.h) on the paths' counters at
  // once: they differ in words 2 and 3 only.
  const RoundKeys rk(key_[0], key_[1]);
  const std::uint32_t t = static_cast<std::uint32_t>(tag) << 28;
#ifdef OVM_RNG_AVX2
  static const simd::Isa widest = simd::resolve_isa(simd::Isa::automatic);
  isa = isa == simd::Isa::automatic ? widest : simd::resolve_isa(isa);
  if (isa == simd::Isa::avx512)
    return philox16_across(PathWords(path_, 16), t, first, count, rk, out);
  if (isa == simd::Isa::avx2) return philox8_across(PathWords(path_, 8), t, first, count, rk, out);
#else
  (void)isa;
#endif
  philox4_across(PathWords(path_, 4), t, first, count, rk, out);
#else
  (void)isa;
  for (int l = 0; l < kAcross; ++l) {
    PhiloxStream s = *this;
    s.path_ += static_cast<std::uint64_t>(l);
    for (int i = 0; i < count; ++i) {
      const std::array<std::uint32_t, 4> b = s.block(tag, first + static_cast<std::uint64_t>(i));
      out[2 * i][l] = join(b[0], b[1]);
      out[2 * i + 1][l] = join(b[2], b[3]);
    }
  }
#endif
}

}  // namespace ovm
