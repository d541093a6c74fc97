// GCC 12 reports its own AVX-512 intrinsics' undefined source operands as uninitialized
// (GCC bug 105593) where they are inlined: silenced for the intrinsics headers' lines only,
// which normals.hpp includes first (through Random123), as in rng.cpp.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "ovm/simulation/normals.hpp"
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numbers>

#include "ovm/arithmetic/simd_math.hpp"
#include "ovm/arithmetic/simd_pair.hpp"

namespace ovm {

namespace {

constexpr int kAcross = Ziggurat::kAcross;

long double f(long double x) {
  return std::exp(-x * x / 2);
}
// The area of a layer: r f(r) + int_r^inf f.
long double area(long double r) {
  return r * f(r) + std::sqrt(std::numbers::pi_v<long double> / 2) * std::erfc(r / std::sqrt(2.0L));
}
// Whether the layers built from r reach f = 1 before the 256th closes (then v is too large, and
// r must grow).
bool closes_early(long double r) {
  const long double v = area(r);
  long double x = r;
  for (int i = 1; i < Ziggurat::kLayers - 1; ++i) {
    const long double y = f(x) + v / x;
    if (y >= 1) return true;
    x = std::sqrt(-2.0L * std::log(y));
  }
  return f(x) + v / x > 1;
}

// (x[i], x[i + 1]) for the layer i = w[l] & 0xff of each lane l of the pair, in lo and hi: on
// x86-64 from one 16-byte load a lane, faster than two gathers.
template <class L>
[[gnu::always_inline]] inline void layer_edges(const double* x, const std::uint64_t*, L i, L& lo,
                                               L& hi) {
  lo = simd::pgather(x, i);
  hi = simd::pgather(x + 1, i);
}
#if defined(OVM_SIMD_SSE2)
inline const double* edge(const double* x, std::uint64_t w) {
  return x + (w & 0xff);
}
inline void layer_edges(const double* x, const std::uint64_t* w, __m128d, __m128d& lo,
                        __m128d& hi) {
  const __m128d a = _mm_loadu_pd(edge(x, w[0])), b = _mm_loadu_pd(edge(x, w[1]));
  lo = _mm_unpacklo_pd(a, b);
  hi = _mm_unpackhi_pd(a, b);
}
// (x[i], x[i + 1]) for the layer of the word w0 in the low 128 bits, of w2 in the high ones.
OVM_TARGET_AVX2 inline __m256d edges2(const double* x, std::uint64_t w0, std::uint64_t w2) {
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(edge(x, w0))),
                              _mm_loadu_pd(edge(x, w2)), 1);
}
OVM_TARGET_AVX2 inline void layer_edges(const double* x, const std::uint64_t* w, __m256d,
                                        __m256d& lo, __m256d& hi) {
  const __m256d a = edges2(x, w[0], w[2]), b = edges2(x, w[1], w[3]);
  lo = _mm256_unpacklo_pd(a, b);
  hi = _mm256_unpackhi_pd(a, b);
}
OVM_TARGET_AVX512 inline void layer_edges(const double* x, const std::uint64_t* w, __m512d,
                                          __m512d& lo, __m512d& hi) {
  const __m512d a =
      _mm512_insertf64x4(_mm512_castpd256_pd512(edges2(x, w[0], w[2])), edges2(x, w[4], w[6]), 1);
  const __m512d b =
      _mm512_insertf64x4(_mm512_castpd256_pd512(edges2(x, w[1], w[3])), edges2(x, w[5], w[7]), 1);
  lo = _mm512_unpacklo_pd(a, b);
  hi = _mm512_unpackhi_pd(a, b);
}
#endif

// The draws of `rows` rows of words accepted at once (x < x_{i+1}), on pairs L: z[j][l] as
// Ziggurat::sample gives it where bit l of rejected[j] is clear (x the layer table).
template <class L>
[[gnu::always_inline]] inline void accept_rows(const double* x, const std::uint64_t (*w)[kAcross],
                                               int rows, double (*z)[kAcross],
                                               std::uint32_t* rejected) {
  using namespace simd;
  constexpr int kW = kWidth<L>;
  for (int j = 0; j < rows; ++j) {
    std::uint32_t r = 0;
#pragma GCC unroll 8
    for (int l = 0; l < kAcross; l += kW) {
      const L v = lanes_load_bits<L>(w[j] + l);
      const L i = pi_and(v, 0xff);
      // to_open_unit(w): 1 + k 2^-52 (k the top 52 bits of w) minus 1 plus 2^-53, all exact.
      const L u = padd(psub(pi_or(pi_srl<12>(v), kOneBits), lanes<L>(1.0)), lanes<L>(0x1p-53));
      L lo, hi;
      layer_edges(x, w[j] + l, i, lo, hi);
      const L xs = pmul(u, lo);
      const unsigned accepted = static_cast<unsigned>(pbits(plt(xs, hi)));
      r |= (~accepted & ((1u << kW) - 1)) << l;
      pstore(z[j] + l, por(xs, pi_sll<55>(pi_and(v, 0x100))));  // with_sign
    }
    rejected[j] = r;
  }
}

using Accept = void (*)(const double*, const std::uint64_t (*)[kAcross], int, double (*)[kAcross],
                        std::uint32_t*);
void accept_generic(const double* x, const std::uint64_t (*w)[kAcross], int rows,
                    double (*z)[kAcross], std::uint32_t* rejected) {
  accept_rows<simd::Pair>(x, w, rows, z, rejected);
}
#if defined(OVM_SIMD_SSE2)
[[gnu::flatten]] OVM_TARGET_AVX2 void accept_avx2(const double* x,
                                                  const std::uint64_t (*w)[kAcross], int rows,
                                                  double (*z)[kAcross], std::uint32_t* rejected) {
  accept_rows<__m256d>(x, w, rows, z, rejected);
}
[[gnu::flatten]] OVM_TARGET_AVX512 void accept_avx512(const double* x,
                                                      const std::uint64_t (*w)[kAcross], int rows,
                                                      double (*z)[kAcross],
                                                      std::uint32_t* rejected) {
  accept_rows<__m512d>(x, w, rows, z, rejected);
}
#endif

// The variant for isa (automatic: the widest the CPU has).
Accept accept_for(simd::Isa isa) {
  static const simd::Isa widest = simd::resolve_isa(simd::Isa::automatic);
  isa = isa == simd::Isa::automatic ? widest : simd::resolve_isa(isa);
#if defined(OVM_SIMD_SSE2)
  if (isa == simd::Isa::avx512) return accept_avx512;
  if (isa == simd::Isa::avx2) return accept_avx2;
#endif
  return accept_generic;
}

}  // namespace

const Ziggurat& Ziggurat::instance() {
  static const Ziggurat z;
  return z;
}

Ziggurat::Ziggurat() {
  // r solves "the layers close at the top": x_256 = 0, i.e. f(x_255) + v / x_255 = 1;
  // bisection in long double (the recursion loses digits).
  long double lo = 3.0L, hi = 4.0L;
  for (int it = 0; it < 200; ++it) {
    const long double r = (lo + hi) / 2;
    (closes_early(r) ? lo : hi) = r;
  }
  const long double r = (lo + hi) / 2, v = area(r);
  long double x = r;
  x_[0] = static_cast<double>(v / f(r));
  x_[1] = static_cast<double>(r);
  for (int i = 1; i < kLayers - 1; ++i) {
    x = std::sqrt(-2.0L * std::log(f(x) + v / x));
    x_[i + 1] = static_cast<double>(x);
  }
  x_[kLayers] = 0.0;
  for (int i = 0; i <= kLayers; ++i) f_[i] = simd::exp_lanes(-0.5 * x_[i] * x_[i]);
  f_[0] = 0.0;  // layer 0 starts at y = 0
  r_ = x_[1];
}

double Ziggurat::rejected(int i, double x, std::uint64_t w, const PhiloxStream& s,
                          std::uint64_t j) const {
  const auto more = [&s, j](std::uint64_t k) {
    return s.block(StreamTag::normal_tail, (j << 20) + k);
  };
  for (std::uint64_t k = 0;;) {
    if (i == 0) {  // the tail beyond r (Marsaglia 1964): r + t, t = -log(u1)/r, until accepted
      for (;; ++k) {
        const std::array<std::uint32_t, 4> b = more(k);
        const double t = -simd::log_lanes(PhiloxStream::to_open_unit(b[0], b[1])) / r_;
        if (-2.0 * simd::log_lanes(PhiloxStream::to_open_unit(b[2], b[3])) > t * t)
          return with_sign(r_ + t, w);
      }
    }
    const std::array<std::uint32_t, 4> b = more(k++);
    if (f_[i] + PhiloxStream::to_open_unit(b[0], b[1]) * (f_[i + 1] - f_[i]) <
        simd::exp_lanes(-0.5 * x * x)) {
      return with_sign(x, w);  // the wedge of layer i, below f
    }
    // Rejected: a new draw from the words 0, 1 of the next block.
    const std::array<std::uint32_t, 4> c = more(k++);
    w = PhiloxStream::join(c[0], c[1]);
    i = static_cast<int>(w & 0xff);
    x = PhiloxStream::to_open_unit(w) * x_[i];
    if (x < x_[i + 1]) return with_sign(x, w);
  }
}

void Ziggurat::sample_across(const std::uint64_t (*words)[kAcross], int rows, double (*z)[kAcross],
                             const PhiloxStream* s, std::uint64_t j0, simd::Isa isa) const {
  const Accept accept = accept_for(isa);
  constexpr int kChunk = 64;
  std::uint32_t rejected[kChunk];
  for (int j = 0; j < rows; j += kChunk) {
    const int n = std::min(kChunk, rows - j);
    accept(x_, words + j, n, z + j, rejected);
    for (int k = 0; k < n; ++k) {
      for (std::uint32_t m = rejected[k]; m; m &= m - 1) {
        const int l = std::countr_zero(m);
        z[j + k][l] = sample(words[j + k][l], s[l], j0 + static_cast<std::uint64_t>(j + k));
      }
    }
  }
}

}  // namespace ovm
