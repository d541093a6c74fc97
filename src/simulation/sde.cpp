#include "ovm/simulation/sde.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <thread>

#include "ovm/arithmetic/simd.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/normals.hpp"
#include "ovm/simulation/path_share.hpp"
#include "ovm/simulation/rng.hpp"

namespace ovm::sde {

using simd::kLanes;
using simd::kWidth;
using simd::lanes;
using simd::VecOf;

std::string scheme_name(Scheme s) {
  switch (s) {
    case Scheme::xu:
      return "default";
    case Scheme::naive:
      return "naive";
    case Scheme::regularised:
      return "regularised";
  }
  return "default";
}

Scheme parse_scheme(const std::string& name) {
  if (name == "default" || name == "xu") return Scheme::xu;
  if (name == "naive") return Scheme::naive;
  if (name == "regularised" || name == "regularized") return Scheme::regularised;
  throw BadInput("--scheme " + name + ": expected default, naive or regularised");
}

double floor_r(const Params<double>& p, double m) {
  return level_root(p, -m);
}

Levels default_levels(const Params<double>& p) {
  Levels l;
  l.h_exceed = h0(p) + 1.0;
  l.x_danger = phi_lower(p) / 2.0;
  l.agree_delta = delta_bar(p);
  return l;
}

std::int64_t steps_for(double L, double dt) {
  return static_cast<std::int64_t>(std::ceil(L / dt * (1.0 - 1e-12)));
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBuffer = 64;  // normals per lane per refill (32 Philox blocks)

// The standard normals z_j of kLanes paths, j = 0, 1, ...: z_{2q} from words 0, 1 and z_{2q+1}
// from words 2, 3 of block q of the path's normal stream, by the ziggurat (the rare draws it
// does not accept at once continue on the stream normal_tail, at blocks j 2^20 + k).
template <int W>
class NormalSource {
 public:
  NormalSource(std::uint64_t seed, std::uint64_t first_path) : zig_(Ziggurat::instance()) {
    for (int l = 0; l < kLanes; ++l) streams_.emplace_back(seed, first_path + l);
  }
  // z_j for every lane; j must not decrease.
  VecOf<W> get(std::int64_t j) {
    if (j >= base_ + kBuffer || j < base_) refill(j - j % kBuffer);
    return VecOf<W>::load(buf_[j - base_]);
  }
  const PhiloxStream& stream(int lane) const { return streams_[lane]; }

 private:
  void refill(std::int64_t base) {
    base_ = base;
    alignas(32) std::uint64_t words[kBuffer];
    alignas(32) double z[kBuffer];
    for (int l = 0; l < kLanes; ++l) {
      const PhiloxStream& s = streams_[l];
      s.blocks(StreamTag::normal, static_cast<std::uint64_t>(base / 2), kBuffer / 2, words, kIsa);
      zig_.sample_all(words, kBuffer, z, s, static_cast<std::uint64_t>(base));
      for (int j = 0; j < kBuffer; ++j) buf_[j][l] = z[j];
    }
  }
  // Philox on the instruction set of the kernel's pairs (the same words on every one).
  static constexpr simd::Isa kIsa =
      W == 8 ? simd::Isa::avx512 : (W == 4 ? simd::Isa::avx2 : simd::Isa::generic);
  const Ziggurat& zig_;
  std::vector<PhiloxStream> streams_;
  std::int64_t base_ = -kBuffer;
  alignas(64) double buf_[kBuffer][kLanes];
};

// Records the first step of an event for the lanes in `hits` that have not seen it yet.
void record(unsigned hits, unsigned& open, std::int64_t n, std::int64_t (&at)[kLanes]) {
  hits &= open;
  if (!hits) return;
  open &= ~hits;
  for (int l = 0; l < kLanes; ++l) {
    if (hits >> l & 1u) at[l] = n;
  }
}

// Upper bounds of the potential on cells of [0, hi): P is convex (P'' = (alpha/d) V'(x/d) > 0),
// so on [x_k, x_{k+1}] it lies below its chord, hence below max(P(x_k), P(x_{k+1})); the values
// are the model template's on packets (as the kernel's exact H), with a margin far above the
// rounding errors. The kernel evaluates H exactly whenever these bounds cannot exclude a
// crossing, so its decisions are those of exact tracking (see run_packet).
class PotentialBound {
 public:
  explicit PotentialBound(const Params<double>& p)
      : hi_(2.0 * std::max(p.x0, x_inf(p)) + 4.0 * p.d), inv_h_(kCells / hi_) {
    static_assert(kCells % kLanes == 0);
    std::vector<double> at(kCells + kLanes);  // P(x_k), x_k = hi k / kCells, k = 0, ..., kCells
    for (int k0 = 0; k0 <= kCells; k0 += kLanes) {
      alignas(64) double xs[kLanes];
      for (int l = 0; l < kLanes; ++l) xs[l] = hi_ * (k0 + l) / kCells;
      potential(p, simd::Vec::load(xs)).store(at.data() + k0);
    }
    for (int k = 0; k < kCells; ++k) {
      const double m = std::max(at[k], at[k + 1]);
      ub_[k] = m + 1e-9 * (1.0 + std::fabs(m));
    }
    ub_[kCells] = kInf;
  }
  // An upper bound of P(x) in every lane; +inf outside [0, hi).
  template <class P>
  P upper(P x) const {
    alignas(64) double ts[kWidth<P>];
    simd::pstore(ts, simd::pmul(x, lanes<P>(inv_h_)));
    double out[kWidth<P>];
    for (int l = 0; l < kWidth<P>; ++l) out[l] = ub_[cell(ts[l])];
#if defined(OVM_SIMD_SSE2)
    if constexpr (kWidth<P> == 2)
      return _mm_set_pd(out[1], out[0]);  // not through memory: no store-forwarding stall
#endif
    return simd::lanes_load<P>(out);
  }
#if defined(OVM_SIMD_SSE2)
  // The same by a gather: cell() is the truncation, with kCells where t is outside [0, kCells)
  // or not a number.
  OVM_TARGET_AVX2 __m256d upper(__m256d x) const {
    const __m256d t = _mm256_mul_pd(x, _mm256_set1_pd(inv_h_));
    const __m256d last = _mm256_set1_pd(kCells);
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(_mm256_setzero_pd(), t, _CMP_LE_OQ),
                                     _mm256_cmp_pd(t, last, _CMP_LT_OQ));
    const __m128i cell = _mm256_cvttpd_epi32(_mm256_blendv_pd(last, t, in));
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), ub_, cell, all, 8);
  }
  OVM_TARGET_AVX512 __m512d upper(__m512d x) const {
    const __m512d t = _mm512_mul_pd(x, _mm512_set1_pd(inv_h_));
    const __m512d last = _mm512_set1_pd(kCells);
    const __mmask8 in = _mm512_cmp_pd_mask(_mm512_setzero_pd(), t, _CMP_LE_OQ) &
                        _mm512_cmp_pd_mask(t, last, _CMP_LT_OQ);
    return _mm512_i32gather_pd(_mm512_cvttpd_epi32(_mm512_mask_blend_pd(in, last, t)), ub_, 8);
  }
#endif

 private:
  static constexpr int kCells = 4096;
  static int cell(double t) {
    return (t >= 0.0 && t < kCells) ? static_cast<int>(t) : kCells;
  }
  double hi_, inv_h_;
  double ub_[kCells + 1];
};

// H on a packet, out of line: the exact evaluation is the kernel's rare branch, and inlining
// its exp and log copies would crowd the hot path.
[[gnu::noinline]] simd::Vec H_of(const Params<double>& p, const simd::Vec& x, const simd::Vec& y) {
  return H(p, x, y);
}
#if defined(OVM_SIMD_SSE2) && !defined(OVM_SIMD_AVX2)
[[gnu::noinline, gnu::flatten]] OVM_TARGET_AVX2 VecOf<4> H_of(const Params<double>& p,
                                                              const VecOf<4>& x,
                                                              const VecOf<4>& y) {
  return H(p, x, y);
}
#endif
#if defined(OVM_SIMD_SSE2)
[[gnu::noinline, gnu::flatten]] OVM_TARGET_AVX512 VecOf<8> H_of(const Params<double>& p,
                                                                const VecOf<8>& x,
                                                                const VecOf<8>& y) {
  return H(p, x, y);
}
#endif

// One packet of kLanes paths, first_path .. first_path + kLanes - 1, on hardware vectors of
// type P; `trace` (optional) gets the grid values of every lane. Inlined whole into the
// variants below (the AVX2 one compiled for AVX2), so that no function on P is left out of line.
template <int W>
void run_packet(const Config& c, const PotentialBound& pbound, std::uint64_t first_path,
                PathResult* out, Trajectory* trace) {
  using Vec = VecOf<W>;
  using Pair = typename Vec::Pair;
  constexpr int kPairs = Vec::kPairs, kPairLanes = W;
  const Params<double> p = c.p;  // a local copy: loop-invariant for the optimiser
  const Levels lv = c.levels;
  const double dt = c.dt;
  const double sdw = std::sqrt(dt / c.refine);
  const double eps = c.eps;
  const double bridge_scale = 2.0 / (eps * eps * dt);
  // xu: (1 + alpha dt) X^2 - b X - beta dt = 0.
  const double qa = 1.0 + p.alpha * dt;
  const double inv_2qa = 1.0 / (2.0 * qa);
  const Pair k_dt = lanes<Pair>(dt), k_eps = lanes<Pair>(eps);
  const Pair k_4qbd = lanes<Pair>(4.0 * qa * p.beta * dt);
  const Pair k_inv_2qa = lanes<Pair>(inv_2qa), k_2bd = lanes<Pair>(2.0 * p.beta * dt);
  const Pair k_zero = lanes<Pair>(0.0), k_half = lanes<Pair>(0.5);
  const Pair k_bridge = lanes<Pair>(bridge_scale), k_40 = lanes<Pair>(40.0);
  const Pair k_inf = lanes<Pair>(kInf);

  NormalSource<W> normals(c.seed, first_path);
  Vec X(p.x0), Y(p.y0);
  Vec U = U_of(p, X, Y);
  Vec Hc = H_of(p, X, Y);          // H at the last grid point: exact, or an upper bound < h_exceed
  Vec Pp = potential_prime(p, X);  // xu: P'(X), from the previous step
  bool hc_exact = true;
  Vec xmin = X, M = -U, slack(kInf);
  const Vec c_H(lv.h_exceed), x_D(lv.x_danger), x_r(lv.x_near), zero(0.0);
  const Vec agree_x(2.0 * lv.agree_delta);
  const Vec agree_y(lv.agree_delta > 0 ? 1.0 / (2.0 * lv.agree_delta) : kInf);
  const unsigned all = (1u << kLanes) - 1;
  unsigned open_H = all, open_D = lv.x_danger > 0 ? all : 0u, open_r = lv.x_near > 0 ? all : 0u;
  unsigned open_agree = lv.agree_delta > 0 ? all : 0u, alive = all;
  Vec live = zero < Vec(1.0);  // lanes not collided, as a mask
  std::int64_t n_H[kLanes], n_D[kLanes], n_r[kLanes], n_agree[kLanes], n_col[kLanes];
  std::fill(n_H, n_H + kLanes, -1);
  std::fill(n_D, n_D + kLanes, -1);
  std::fill(n_r, n_r + kLanes, -1);
  std::fill(n_agree, n_agree + kLanes, -1);
  std::fill(n_col, n_col + kLanes, -1);
  if (trace) {
    for (int l = 0; l < kLanes; ++l) {
      trace[l].x.assign(1, p.x0);
      trace[l].y.assign(1, p.y0);
    }
  }

  for (std::int64_t n = 0; n < c.steps; ++n) {
    Vec z = normals.get(n * c.refine);
    for (int i = 1; i < c.refine; ++i) z = z + normals.get(n * c.refine + i);
    const Vec dW = sdw * z;
    Vec Xn, Yn, Un, g;  // g = alpha X - beta/X at the new point
    Vec Ppn = Pp;       // xu: P'(Xn)
    if (c.scheme == Scheme::xu) {
      // A hardware vector at a time in each stage, so that the temporaries stay in registers;
      // the stages keep the packet's vectors independent (the latencies overlap).
      using namespace simd;
#pragma GCC unroll 16
      for (int k = 0; k < kPairs; ++k) {
        const Pair un = psub(psub(U.p[k], pmul(k_dt, Pp.p[k])), pmul(k_eps, dW.p[k]));
        const Pair b = padd(X.p[k], pmul(k_dt, un));
        const Pair s = psqrt(padd(pmul(b, b), k_4qbd));
        Pair xn = pmul(padd(b, s), k_inv_2qa);
        const Pair neg = plt(b, k_zero);  // then the other form of the root avoids cancellation
        if (pbits(neg)) [[unlikely]]
          xn = psel(neg, pdiv(k_2bd, psub(s, b)), xn);
        Un.p[k] = un;
        Xn.p[k] = xn;
      }
      // P'(Xn) for the next step and g = alpha Xn - beta/Xn, from the model templates.
      Ppn = potential_prime(p, Xn);
      g = U_of(p, Xn, zero);
      Yn = Un - g;  // Y = U - alpha X + beta/X
    } else {
      const auto drift = c.scheme == Scheme::naive ? B(p, X, Y) : B_delta(p, X, Y, c.delta);
      Xn = X + dt * drift[0];
      Yn = Y + dt * drift[1] - eps * dW;
      g = U_of(p, Xn, zero);
      Un = Yn + g;
    }
    const std::int64_t t = n + 1;

    // tau^H, with the bridge between grid points. H_{n+1} is the model template's value unless
    // for every open lane H_{n+1} <= Hub < h_exceed and the bridge exponent, bounded below with
    // Hub and the bound Hc, is >= 40: then the exact computation could not record a crossing
    // either (exp(-40) is below the smallest uniform, 2^-53), so the decisions are identical.
    Vec Hn = Hc;
    bool exact = !c.screen_H;
    if (!exact && (open_H & alive)) {
      unsigned need = 0;
#pragma GCC unroll 16
      for (int k = 0; k < kPairs; ++k) {
        using namespace simd;
        const Pair hub = padd(pmul(k_half, pmul(Yn.p[k], Yn.p[k])), pbound.upper(Xn.p[k]));
        Pair nd = ple(c_H.p[k], hub);
        if (c.bridge) {
          const Pair lhs = pmul(pmul(k_bridge, psub(c_H.p[k], Hc.p[k])), psub(c_H.p[k], hub));
          nd = por(nd, plt(lhs, pmul(k_40, pmul(Y.p[k], Y.p[k]))));
        }
        need |= static_cast<unsigned>(pbits(nd)) << (kPairLanes * k);
        Hn.p[k] = hub;
      }
      exact = (need & open_H & alive) != 0;
    }
    if (exact) {
      if (!hc_exact) Hc = H_of(p, X, Y);
      Hn = H_of(p, Xn, Yn);
      unsigned hit = bits(c_H < Hn) & open_H & alive;
      if (c.bridge && (open_H & alive & ~hit)) {
        unsigned cand =
            bits(bridge_scale * (c_H - Hc) * (c_H - Hn) < 40.0 * sqr(Y)) & open_H & alive & ~hit;
        for (int l = 0; cand; ++l, cand >>= 1) {
          if (!(cand & 1u)) continue;
          const double arg = bridge_scale * (lv.h_exceed - Hc.lane(l)) *
                             (lv.h_exceed - Hn.lane(l)) / sqr(Y.lane(l));
          const auto u =
              normals.stream(l).uniforms(StreamTag::bridge, static_cast<std::uint64_t>(n / 2));
          if (u[n % 2] < simd::exp_lanes(-arg)) hit |= 1u << l;
        }
      }
      record(hit, open_H, t, n_H);
    }
    hc_exact = exact;
    unsigned below_D = 0, below_r = 0, inside = 0, positive = 0;
#pragma GCC unroll 16
    for (int k = 0; k < kPairs; ++k) {
      using namespace simd;
      const Pair xn = Xn.p[k];
      const int shift = kPairLanes * k;
      below_D |= static_cast<unsigned>(pbits(plt(xn, x_D.p[k]))) << shift;
      below_r |= static_cast<unsigned>(pbits(plt(xn, x_r.p[k]))) << shift;
      inside |= static_cast<unsigned>(
                    pbits(pand(ple(agree_x.p[k], xn), ple(pabs(Yn.p[k]), agree_y.p[k]))))
                << shift;
      positive |= static_cast<unsigned>(pbits(plt(zero.p[k], xn))) << shift;
    }
    if (open_D) record(below_D & alive, open_D, t, n_D);
    if (open_r) record(below_r & alive, open_r, t, n_r);
    // Outside agree_delta, or not a number (a blown-up explicit scheme).
    if (open_agree) record(~inside & alive, open_agree, t, n_agree);
    const unsigned col = ~positive & alive;  // X <= 0, or not a number
    if (col) {                               // a collided lane keeps its last state from now on
      record(col, alive, t, n_col);
      alignas(64) double m[kLanes];
      for (int l = 0; l < kLanes; ++l) m[l] = (alive >> l & 1u) ? -1.0 : 0.0;
      live = Vec::load(m) < zero;
    }
    if (alive != all) {
      Xn = select(live, Xn, X);
      Yn = select(live, Yn, Y);
      Un = select(live, Un, U);
      g = select(live, g, U - Y);
      Hn = select(live, Hn, Hc);
      Ppn = select(live, Ppn, Pp);
    }

// The pathwise floor at new minima: alpha X - beta/X >= -max(-U).
#pragma GCC unroll 16
    for (int k = 0; k < kPairs; ++k) {
      using namespace simd;
      const Pair newmin = plt(Xn.p[k], xmin.p[k]);
      M.p[k] = pmax(M.p[k], psub(k_zero, Un.p[k]));
      slack.p[k] = pmin(slack.p[k], psel(newmin, padd(g.p[k], M.p[k]), k_inf));
      xmin.p[k] = pmin(xmin.p[k], Xn.p[k]);
    }
    X = Xn;
    Y = Yn;
    U = Un;
    Hc = Hn;
    Pp = Ppn;
    if (trace) {
      alignas(64) double xs[kLanes], ys[kLanes];
      X.store(xs);
      Y.store(ys);
      for (int l = 0; l < kLanes; ++l) {
        trace[l].x.push_back(xs[l]);
        trace[l].y.push_back(ys[l]);
      }
    }
    if (!alive) break;
  }

  for (int l = 0; l < kLanes; ++l) {
    PathResult& r = out[l];
    r.n_H = n_H[l];
    r.n_D = n_D[l];
    r.n_r = n_r[l];
    r.n_agree = n_agree[l];
    r.n_collision = n_col[l];
    r.x_min = std::min(xmin.lane(l), p.x0);
    r.m_max = M.lane(l);
    r.x_end = X.lane(l);
    r.y_end = Y.lane(l);
    r.u_end = U.lane(l);
    r.floor_slack = slack.lane(l);
    const double scale = 1.0 + std::fabs(r.m_max);
    const bool at_minima = !(r.floor_slack < -1e-12 * scale);
    const bool at_end = r.x_min >= std::min(p.x0, floor_r(p, r.m_max)) * (1.0 - 1e-12);
    r.floor_ok = at_minima && at_end && r.n_collision < 0;
  }
}

using PacketKernel = void (*)(const Config&, const PotentialBound&, std::uint64_t, PathResult*,
                              Trajectory*);

[[gnu::flatten]] void run_packet_generic(const Config& c, const PotentialBound& pbound,
                                         std::uint64_t first_path, PathResult* out,
                                         Trajectory* trace) {
  run_packet<simd::kPairLanes>(c, pbound, first_path, out, trace);
}
#if defined(OVM_SIMD_SSE2) && !defined(OVM_SIMD_AVX2)
[[gnu::flatten]] OVM_TARGET_AVX2 void run_packet_avx2(const Config& c, const PotentialBound& pbound,
                                                      std::uint64_t first_path, PathResult* out,
                                                      Trajectory* trace) {
  run_packet<4>(c, pbound, first_path, out, trace);
}
#endif
#if defined(OVM_SIMD_SSE2)
[[gnu::flatten]] OVM_TARGET_AVX512 void run_packet_avx512(const Config& c,
                                                          const PotentialBound& pbound,
                                                          std::uint64_t first_path, PathResult* out,
                                                          Trajectory* trace) {
  run_packet<8>(c, pbound, first_path, out, trace);
}
#endif

// The variant for c.isa (simd_dispatch.hpp); automatic may be overridden by the environment
// variable OVM_KERNEL, for comparisons of whole runs. (In a -mavx2 build the generic variant
// is the AVX2 one.)
PacketKernel packet_kernel(const Config& c) {
  const simd::Isa isa = resolve_kernel(c.isa);
#if defined(OVM_SIMD_SSE2)
  if (isa == simd::Isa::avx512) return run_packet_avx512;
#endif
#if defined(OVM_SIMD_SSE2) && !defined(OVM_SIMD_AVX2)
  if (isa == simd::Isa::avx2) return run_packet_avx2;
#endif
  (void)isa;
  return run_packet_generic;
}

PathShare* g_share = nullptr;

}  // namespace

simd::Isa resolve_kernel(simd::Isa isa) {
  if (isa == simd::Isa::automatic) {
    if (const char* env = std::getenv("OVM_KERNEL"); env && *env) {
      try {
        isa = parse_isa(env);
      } catch (const BadInput&) {
        throw BadInput(std::string("environment variable OVM_KERNEL=") + env +
                       ": expected automatic, generic, avx2 or avx512");
      }
    }
  }
  return simd::resolve_isa(isa);
}

simd::Isa parse_isa(const std::string& name) {
  if (name == "automatic") return simd::Isa::automatic;
  if (name == "generic") return simd::Isa::generic;
  if (name == "avx2") return simd::Isa::avx2;
  if (name == "avx512") return simd::Isa::avx512;
  throw BadInput("kernel " + name + ": expected automatic, generic, avx2 or avx512");
}

void set_path_share(PathShare* share) {
  g_share = share;
}
PathShare* path_share() {
  return g_share;
}

std::vector<PathResult> simulate(const Config& c, std::uint64_t paths, int threads,
                                 std::atomic<std::uint64_t>* done) {
  std::vector<PathResult> results(paths);
  const PotentialBound pbound(c.p);
  const std::uint64_t packets = (paths + kLanes - 1) / kLanes;
  // This process's packets: all of them, or its run of them under a share.
  const int ranks = g_share ? g_share->size() : 1, rank = g_share ? g_share->rank() : 0;
  std::vector<std::uint64_t> first(static_cast<std::size_t>(ranks) + 1);
  for (int r = 0; r <= ranks; ++r) {
    const std::uint64_t k =
        packets * static_cast<std::uint64_t>(r) / static_cast<std::uint64_t>(ranks);
    first[static_cast<std::size_t>(r)] = std::min<std::uint64_t>(k * kLanes, paths);
  }
  const std::uint64_t own_lo = first[static_cast<std::size_t>(rank)] / kLanes;
  const std::uint64_t own_hi = (first[static_cast<std::size_t>(rank) + 1] + kLanes - 1) / kLanes;
  std::atomic<std::uint64_t> next{own_lo};
  const PacketKernel run_packet = packet_kernel(c);
  auto work = [&] {
    PathResult buf[kLanes];
    for (std::uint64_t k = next++; k < own_hi; k = next++) {
      const std::uint64_t first_path = k * kLanes;
      run_packet(c, pbound, first_path, buf, nullptr);
      const std::uint64_t n = std::min<std::uint64_t>(kLanes, paths - first_path);
      std::copy(buf, buf + n, results.begin() + static_cast<std::ptrdiff_t>(first_path));
      if (done) *done += n;
    }
  };
  const int t = std::max(1, std::min<int>(threads, static_cast<int>(own_hi - own_lo)));
  std::vector<std::thread> pool;
  for (int i = 1; i < t; ++i) pool.emplace_back(work);
  work();
  for (std::thread& th : pool) th.join();
  if (ranks > 1) g_share->all_gather(results, first);
  return results;
}

std::vector<Trajectory> trajectories(const Config& c, std::uint64_t first, std::uint64_t count) {
  std::vector<Trajectory> out;
  const PotentialBound pbound(c.p);
  const PacketKernel run_packet = packet_kernel(c);
  PathResult buf[kLanes];
  Trajectory tr[kLanes];
  for (std::uint64_t k = first; k < first + count; k += kLanes) {
    run_packet(c, pbound, k, buf, tr);
    for (int l = 0; l < kLanes && k + l < first + count; ++l) {
      tr[l].result = buf[l];
      out.push_back(std::move(tr[l]));
    }
  }
  return out;
}

}  // namespace ovm::sde
