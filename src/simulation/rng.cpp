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

#ifdef OVM_RNG_SSE2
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

// Counter words 0 and 1 of block b of the stream whose tag is in bits 28-31 of `tag` (as
// block()), as one 64-bit word, word 1 high.
inline std::uint64_t counter01(std::uint32_t tag, std::uint64_t b) {
  return (b & 0x0fffffffffffffffu) | std::uint64_t{tag} << 32;
}

#define OVM_RNG_AVX2_TARGET __attribute__((target("avx2")))
#define OVM_RNG_AVX512_TARGET __attribute__((target("avx512f")))

// The operations on 64-bit lanes that Philox needs, for each vector type (the type is the
// argument V*, as in simd_pair.hpp): every lane a, lanes a, a + 1, ..., the product of the low
// halves, the halves exchanged, the high half shifted down, xor, and a store.
inline __m128i set64(__m128i*, std::uint64_t a) {
  return _mm_set1_epi64x(static_cast<long long>(a));
}
inline __m128i count64(__m128i*, std::uint64_t a) {
  return _mm_add_epi64(_mm_set1_epi64x(static_cast<long long>(a)), _mm_set_epi64x(1, 0));
}
inline __m128i mul32(__m128i a, __m128i b) {
  return _mm_mul_epu32(a, b);
}
inline __m128i swap32(__m128i a) {
  return _mm_shuffle_epi32(a, 0xb1);
}
inline __m128i high32(__m128i a) {
  return _mm_srli_epi64(a, 32);
}
inline __m128i vxor(__m128i a, __m128i b) {
  return _mm_xor_si128(a, b);
}
inline void store64(std::uint64_t* p, __m128i a) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), a);
}
#endif

#ifdef OVM_RNG_AVX2
OVM_RNG_AVX2_TARGET inline __m256i set64(__m256i*, std::uint64_t a) {
  return _mm256_set1_epi64x(static_cast<long long>(a));
}
OVM_RNG_AVX2_TARGET inline __m256i count64(__m256i*, std::uint64_t a) {
  return _mm256_add_epi64(_mm256_set1_epi64x(static_cast<long long>(a)),
                          _mm256_set_epi64x(3, 2, 1, 0));
}
OVM_RNG_AVX2_TARGET inline __m256i mul32(__m256i a, __m256i b) {
  return _mm256_mul_epu32(a, b);
}
OVM_RNG_AVX2_TARGET inline __m256i swap32(__m256i a) {
  return _mm256_shuffle_epi32(a, 0xb1);
}
OVM_RNG_AVX2_TARGET inline __m256i high32(__m256i a) {
  return _mm256_srli_epi64(a, 32);
}
OVM_RNG_AVX2_TARGET inline __m256i vxor(__m256i a, __m256i b) {
  return _mm256_xor_si256(a, b);
}
OVM_RNG_AVX2_TARGET inline void store64(std::uint64_t* p, __m256i a) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), a);
}

OVM_RNG_AVX512_TARGET inline __m512i set64(__m512i*, std::uint64_t a) {
  return _mm512_set1_epi64(static_cast<long long>(a));
}
OVM_RNG_AVX512_TARGET inline __m512i count64(__m512i*, std::uint64_t a) {
  return _mm512_add_epi64(_mm512_set1_epi64(static_cast<long long>(a)),
                          _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0));
}
OVM_RNG_AVX512_TARGET inline __m512i mul32(__m512i a, __m512i b) {
  return _mm512_mul_epu32(a, b);
}
OVM_RNG_AVX512_TARGET inline __m512i swap32(__m512i a) {
  return _mm512_shuffle_epi32(a, _MM_PERM_CDAB);
}
OVM_RNG_AVX512_TARGET inline __m512i high32(__m512i a) {
  return _mm512_srli_epi64(a, 32);
}
OVM_RNG_AVX512_TARGET inline __m512i vxor(__m512i a, __m512i b) {
  return _mm512_xor_si512(a, b);
}
OVM_RNG_AVX512_TARGET inline void store64(std::uint64_t* p, __m512i a) {
  _mm512_storeu_si512(p, a);
}
#endif

#ifdef OVM_RNG_SSE2
// Philox4x32-10 with a path in each 64-bit lane of V: a = x0 + 2^32 x1 (counter words 0, 1, the
// same for every path) and b = x2 + 2^32 x3 (the path). The 32 x 32 -> 64 bit product of a
// lane's low half is a whole lane, hi:lo, so a round is
//   a <- swap(x2 m1) ^ (a >> 32) ^ k0,   b <- swap(x0 m0) ^ (b >> 32) ^ k1,
// and after the ten rounds a and b are the path's words w1 w0 and w3 w2: no transposes.
// kChains (block, vector) pairs at a time, independent, so that their latencies overlap (8:
// the fastest measured on AVX2 and AVX-512).
template <class V>
[[gnu::always_inline]] inline void philox_across(std::uint64_t path, std::uint32_t tag,
                                                 std::uint64_t first, int count,
                                                 const RoundKeys& rk,
                                                 std::uint64_t (*out)[kAcross]) {
  constexpr int kW = static_cast<int>(sizeof(V) / 8), kVectors = kAcross / kW, kChains = 8;
  V* const type = nullptr;
  V k0[10], k1[10];
  for (int r = 0; r < 10; ++r) k0[r] = set64(type, rk.k0[r]), k1[r] = set64(type, rk.k1[r]);
  const V m0 = set64(type, 0xD2511F53u), m1 = set64(type, 0xCD9E8D57u);
  const int tasks = count * kVectors;  // task t: block t / kVectors, vector t % kVectors
  for (int t0 = 0; t0 < tasks; t0 += kChains) {
    V a[kChains], b[kChains];
    int t[kChains];
#pragma GCC unroll 8
    for (int c = 0; c < kChains; ++c) {
      t[c] = t0 + c < tasks ? t0 + c : tasks - 1;  // past the end: the last one again
      a[c] = set64(type, counter01(tag, first + static_cast<std::uint64_t>(t[c] / kVectors)));
      b[c] = count64(type, path + static_cast<std::uint64_t>(kW * (t[c] % kVectors)));
    }
#pragma GCC unroll 10
    for (int r = 0; r < 10; ++r) {
#pragma GCC unroll 8
      for (int c = 0; c < kChains; ++c) {
        const V p0 = mul32(a[c], m0), p1 = mul32(b[c], m1);
        a[c] = vxor(swap32(p1), vxor(high32(a[c]), k0[r]));
        b[c] = vxor(swap32(p0), vxor(high32(b[c]), k1[r]));
      }
    }
#pragma GCC unroll 8
    for (int c = 0; c < kChains; ++c) {
      store64(out[2 * (t[c] / kVectors)] + kW * (t[c] % kVectors), a[c]);
      store64(out[2 * (t[c] / kVectors) + 1] + kW * (t[c] % kVectors), b[c]);
    }
  }
}

using Across = void (*)(std::uint64_t, std::uint32_t, std::uint64_t, int, const RoundKeys&,
                        std::uint64_t (*)[kAcross]);
void across_sse2(std::uint64_t path, std::uint32_t tag, std::uint64_t first, int count,
                 const RoundKeys& rk, std::uint64_t (*out)[kAcross]) {
  philox_across<__m128i>(path, tag, first, count, rk, out);
}
#endif
#ifdef OVM_RNG_AVX2
[[gnu::flatten]] OVM_RNG_AVX2_TARGET void across_avx2(std::uint64_t path, std::uint32_t tag,
                                                      std::uint64_t first, int count,
                                                      const RoundKeys& rk,
                                                      std::uint64_t (*out)[kAcross]) {
  philox_across<__m256i>(path, tag, first, count, rk, out);
}
[[gnu::flatten]] OVM_RNG_AVX512_TARGET void across_avx512(std::uint64_t path, std::uint32_t tag,
                                                          std::uint64_t first, int count,
                                                          const RoundKeys& rk,
                                                          std::uint64_t (*out)[kAcross]) {
  philox_across<__m512i>(path, tag, first, count, rk, out);
}
#endif

}  // namespace

void PhiloxStream::blocks_across(StreamTag tag, std::uint64_t first, int count,
                                 std::uint64_t (*out)[kAcross], simd::Isa isa) const {
#ifdef OVM_RNG_SSE2
  // Philox4x32-10 (Salmon et al. 2011, as in Random123's philox.h) on the paths' counters at
  // once: they differ in words 2 and 3 only.
  Across across = across_sse2;
#ifdef OVM_RNG_AVX2
  static const simd::Isa widest = simd::resolve_isa(simd::Isa::automatic);
  isa = isa == simd::Isa::automatic ? widest : simd::resolve_isa(isa);
  if (isa == simd::Isa::avx512) across = across_avx512;
  if (isa == simd::Isa::avx2) across = across_avx2;
#else
  (void)isa;
#endif
  across(path_, static_cast<std::uint32_t>(tag) << 28, first, count, RoundKeys(key_[0], key_[1]),
         out);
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
