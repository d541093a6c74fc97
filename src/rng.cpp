#include "ovm/rng.hpp"

#if defined(__x86_64__) && defined(__SSE2__)
#include <emmintrin.h>
#define OVM_RNG_SSE2 1
#endif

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
#endif

}  // namespace

void PhiloxStream::blocks(StreamTag tag, std::uint64_t first, int count,
                          std::uint32_t* const w[4]) const {
  int i = 0;
#ifdef OVM_RNG_SSE2
  // Philox4x32-10 (Salmon et al. 2011, as in Random123's philox.h) on four counters at once;
  // the counters differ in word 0 only, so word 0 must not wrap within the run.
  if ((first & 0xffffffffu) + static_cast<std::uint64_t>(count) <= 0x100000000u) {
    const __m128i m0 = _mm_set1_epi32(static_cast<int>(0xD2511F53u));
    const __m128i m1 = _mm_set1_epi32(static_cast<int>(0xCD9E8D57u));
    const std::uint32_t c1 = static_cast<std::uint32_t>((first >> 32) & 0x0fffffffu) |
                             (static_cast<std::uint32_t>(tag) << 28);
    for (; i + 4 <= count; i += 4) {
      const std::uint32_t b = static_cast<std::uint32_t>(first) + static_cast<std::uint32_t>(i);
      __m128i x0 = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(b)), _mm_set_epi32(3, 2, 1, 0));
      __m128i x1 = _mm_set1_epi32(static_cast<int>(c1));
      __m128i x2 = _mm_set1_epi32(static_cast<int>(static_cast<std::uint32_t>(path_)));
      __m128i x3 = _mm_set1_epi32(static_cast<int>(static_cast<std::uint32_t>(path_ >> 32)));
      std::uint32_t k0 = key_[0], k1 = key_[1];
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
      _mm_storeu_si128(reinterpret_cast<__m128i*>(w[0] + i), x0);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(w[1] + i), x1);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(w[2] + i), x2);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(w[3] + i), x3);
    }
  }
#endif
  for (; i < count; ++i) {
    const std::array<std::uint32_t, 4> b = block(tag, first + static_cast<std::uint64_t>(i));
    for (int j = 0; j < 4; ++j) w[j][i] = b[j];
  }
}

}  // namespace ovm
