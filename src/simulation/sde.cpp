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
  static_assert(kLanes == PhiloxStream::kAcross);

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
    alignas(64) std::uint64_t words[kBuffer][kLanes];
    streams_[0].blocks_across(StreamTag::normal, static_cast<std::uint64_t>(base / 2), kBuffer / 2,
                              words, kIsa);
    zig_.sample_across(words, kBuffer, buf_, streams_.data(), static_cast<std::uint64_t>(base),
                       kIsa);
  }
  // Philox and the ziggurat on the instruction set of the kernel's pairs (the same bits on
  // every one).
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

// The constants of a packet's run, broadcast where the stages use them on pairs.
template <int W>
struct PacketConstants {
  using Pair = typename VecOf<W>::Pair;
  explicit PacketConstants(const Config& c)
      : dt(c.dt),
        eps(c.eps),
        sdw(std::sqrt(dt / c.refine)),
        bridge_scale(2.0 / (eps * eps * dt)),
        h_exceed(c.levels.h_exceed),
        k_dt(lanes<Pair>(dt)),
        k_eps(lanes<Pair>(eps)),
        k_4qbd(lanes<Pair>(4.0 * qa(c) * c.p.beta * dt)),
        k_inv_2qa(lanes<Pair>(1.0 / (2.0 * qa(c)))),
        k_2bd(lanes<Pair>(2.0 * c.p.beta * dt)),
        k_bridge(lanes<Pair>(bridge_scale)),
        k_H(lanes<Pair>(h_exceed)),
        k_D(lanes<Pair>(c.levels.x_danger)),
        k_r(lanes<Pair>(c.levels.x_near)),
        k_agree_x(lanes<Pair>(2.0 * c.levels.agree_delta)),
        k_agree_y(
            lanes<Pair>(c.levels.agree_delta > 0 ? 1.0 / (2.0 * c.levels.agree_delta) : kInf)) {}
  // xu: (1 + alpha dt) X^2 - b X - beta dt = 0; qa = 1 + alpha dt.
  static double qa(const Config& c) { return 1.0 + c.p.alpha * c.dt; }
  double dt, eps, sdw, bridge_scale, h_exceed;
  Pair k_dt, k_eps, k_4qbd, k_inv_2qa, k_2bd, k_bridge;
  Pair k_H, k_D, k_r, k_agree_x, k_agree_y;  // the levels
};

// A packet at a grid point: its point (X, Y), which H_of takes by reference, and what a step
// carries along: U, H (exact, or a screened upper bound below h_exceed) and P'(X) (for the xu
// step). Two objects, so that the optimiser can keep the second in registers.
template <int W>
struct Point {
  VecOf<W> X, Y;
};
template <int W>
struct Carried {
  VecOf<W> U, H, Pp;
};

// The lanes still open for each event; alive: the lanes not collided. (Apart from the steps'
// arrays, so that these stay in registers.)
struct OpenLanes {
  explicit OpenLanes(const Levels& lv)
      : D(lv.x_danger > 0 ? kAll : 0u),
        r(lv.x_near > 0 ? kAll : 0u),
        agree(lv.agree_delta > 0 ? kAll : 0u) {}
  static constexpr unsigned kAll = (1u << kLanes) - 1;
  unsigned H = kAll, D, r, agree, alive = kAll;
};

// The first step of each event in each lane (-1: not yet).
struct EventSteps {
  EventSteps() {
    std::fill(H, H + kLanes, -1);
    std::fill(D, D + kLanes, -1);
    std::fill(r, r + kLanes, -1);
    std::fill(agree, agree + kLanes, -1);
    std::fill(collision, collision + kLanes, -1);
  }
  std::int64_t H[kLanes], D[kLanes], r[kLanes], agree[kLanes], collision[kLanes];
};

// The pathwise floor's running quantities: min X, max(-U) and the least slack at new minima.
template <int W>
struct FloorTrack {
  VecOf<W> xmin, M, slack;
};

// The step's Brownian increment: `refine` normals of the finer grid, summed.
template <int W>
[[gnu::always_inline]] inline VecOf<W> increment(NormalSource<W>& normals, std::int64_t n,
                                                 int refine, double sdw) {
  VecOf<W> z = normals.get(n * refine);
  for (int i = 1; i < refine; ++i) z = z + normals.get(n * refine + i);
  return sdw * z;
}

// The xu step's U and X (sde.hpp), a hardware vector at a time so that the temporaries stay in
// registers; the packet's vectors are independent (the latencies overlap).
template <int W>
[[gnu::always_inline]] inline void xu_step(const PacketConstants<W>& k, const Point<W>& z,
                                           const Carried<W>& s, const VecOf<W>& dW, Point<W>& zn,
                                           Carried<W>& sn) {
  using namespace simd;
  using Pair = typename VecOf<W>::Pair;
  const Pair zero = lanes<Pair>(0.0);
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) {
    const Pair un = psub(psub(s.U.p[i], pmul(k.k_dt, s.Pp.p[i])), pmul(k.k_eps, dW.p[i]));
    const Pair b = padd(z.X.p[i], pmul(k.k_dt, un));
    const Pair sq = psqrt(padd(pmul(b, b), k.k_4qbd));
    Pair xn = pmul(padd(b, sq), k.k_inv_2qa);
    const Pair neg = plt(b, zero);  // then the other form of the root avoids cancellation
    if (pbits(neg)) [[unlikely]]
      xn = psel(neg, pdiv(k.k_2bd, psub(sq, b)), xn);
    sn.U.p[i] = un;
    zn.X.p[i] = xn;
  }
}

// The new point, its U and P'(X) by the scheme of c (H is the tau^H stage's), and g = alpha X -
// beta/X there.
template <int W>
[[gnu::always_inline]] inline void scheme_step(const Config& c, const Params<double>& p,
                                               const PacketConstants<W>& k, const Point<W>& z,
                                               const Carried<W>& s, const VecOf<W>& dW,
                                               Point<W>& zn, Carried<W>& sn, VecOf<W>& g) {
  const VecOf<W> zero(0.0);
  sn.Pp = s.Pp;
  if (c.scheme == Scheme::xu) {
    xu_step(k, z, s, dW, zn, sn);
    // P'(X) for the next step and g, from the model templates.
    sn.Pp = potential_prime(p, zn.X);
    g = U_of(p, zn.X, zero);
    zn.Y = sn.U - g;  // Y = U - alpha X + beta/X
  } else {
    const auto drift = c.scheme == Scheme::naive ? B(p, z.X, z.Y) : B_delta(p, z.X, z.Y, c.delta);
    zn.X = z.X + k.dt * drift[0];
    zn.Y = z.Y + k.dt * drift[1] - k.eps * dW;
    g = U_of(p, zn.X, zero);
    sn.U = zn.Y + g;
  }
}

// tau^H, with the bridge between grid points. H at the new point is the model template's value
// unless for every open lane H <= Hub < h_exceed and the bridge exponent, bounded below with
// Hub and the bound s.H, is >= 40: then the exact computation could not record a crossing
// either (exp(-40) is below the smallest uniform, 2^-53), so the decisions are identical.
// Puts Hub into sn.H; returns whether some lane of `open` needs the exact H.
template <int W>
[[gnu::always_inline]] inline bool screen_H(const Config& c, const PotentialBound& pbound,
                                            const PacketConstants<W>& k, const Point<W>& z,
                                            const Carried<W>& s, const Point<W>& zn, Carried<W>& sn,
                                            unsigned open) {
  using namespace simd;
  using Pair = typename VecOf<W>::Pair;
  const Pair half = lanes<Pair>(0.5), forty = lanes<Pair>(40.0);
  unsigned need = 0;
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) {
    const Pair hub = padd(pmul(half, pmul(zn.Y.p[i], zn.Y.p[i])), pbound.upper(zn.X.p[i]));
    Pair nd = ple(k.k_H, hub);
    if (c.bridge) {
      const Pair lhs = pmul(pmul(k.k_bridge, psub(k.k_H, s.H.p[i])), psub(k.k_H, hub));
      nd = por(nd, plt(lhs, pmul(forty, pmul(z.Y.p[i], z.Y.p[i]))));
    }
    need |= static_cast<unsigned>(pbits(nd)) << (W * i);
    sn.H.p[i] = hub;
  }
  return (need & open) != 0;
}

// The lanes of `cand` that cross h_exceed between grid points n and n + 1 by the Brownian
// bridge: with probability exp(-2 (c - H_n)(c - H_{n+1}) / (eps^2 Y_n^2 dt)) (sde.hpp).
template <int W>
[[gnu::always_inline]] inline unsigned bridge_hits(const PacketConstants<W>& k,
                                                   const NormalSource<W>& normals, std::int64_t n,
                                                   const VecOf<W>& Y, const VecOf<W>& H,
                                                   const VecOf<W>& Hn, unsigned cand) {
  const VecOf<W> c_H(k.h_exceed);
  cand &= bits(k.bridge_scale * (c_H - H) * (c_H - Hn) < 40.0 * sqr(Y));
  unsigned hit = 0;
  for (int l = 0; cand; ++l, cand >>= 1) {
    if (!(cand & 1u)) continue;
    const double arg =
        k.bridge_scale * (k.h_exceed - H.lane(l)) * (k.h_exceed - Hn.lane(l)) / sqr(Y.lane(l));
    const auto u = normals.stream(l).uniforms(StreamTag::bridge, static_cast<std::uint64_t>(n / 2));
    if (u[n % 2] < simd::exp_lanes(-arg)) hit |= 1u << l;
  }
  return hit;
}

// The exact H at the new point (and at the last one where s.H is a bound) and the lanes of
// `open` that cross h_exceed in step n: at the new point or, with the bridge, in between.
template <int W>
[[gnu::always_inline]] inline unsigned exact_H_hits(const Config& c, const Params<double>& p,
                                                    const PacketConstants<W>& k,
                                                    const NormalSource<W>& normals, std::int64_t n,
                                                    bool s_exact, const Point<W>& z, Carried<W>& s,
                                                    const Point<W>& zn, Carried<W>& sn,
                                                    unsigned open) {
  if (!s_exact) s.H = H_of(p, z.X, z.Y);
  sn.H = H_of(p, zn.X, zn.Y);
  unsigned hit = bits(VecOf<W>(k.h_exceed) < sn.H) & open;
  if (c.bridge && (open & ~hit)) hit |= bridge_hits(k, normals, n, z.Y, s.H, sn.H, open & ~hit);
  return hit;
}

// Records tau^D, the first X < r and the exit of agree_delta (outside it, or not a number: a
// blown-up explicit scheme) at step t; returns the lanes with X > 0 (not a number: not).
template <int W>
[[gnu::always_inline]] inline unsigned record_thresholds(const PacketConstants<W>& k,
                                                         const Point<W>& zn, std::int64_t t,
                                                         OpenLanes& open, EventSteps& at) {
  using namespace simd;
  const auto zero = lanes<typename VecOf<W>::Pair>(0.0);
  unsigned below_D = 0, below_r = 0, inside = 0, positive = 0;
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) {
    const auto xn = zn.X.p[i];
    const int shift = W * i;
    below_D |= static_cast<unsigned>(pbits(plt(xn, k.k_D))) << shift;
    below_r |= static_cast<unsigned>(pbits(plt(xn, k.k_r))) << shift;
    inside |=
        static_cast<unsigned>(pbits(pand(ple(k.k_agree_x, xn), ple(pabs(zn.Y.p[i]), k.k_agree_y))))
        << shift;
    positive |= static_cast<unsigned>(pbits(plt(zero, xn))) << shift;
  }
  if (open.D) record(below_D & open.alive, open.D, t, at.D);
  if (open.r) record(below_r & open.alive, open.r, t, at.r);
  if (open.agree) record(~inside & open.alive, open.agree, t, at.agree);
  return positive;
}

// The lanes not `positive` (X <= 0, or not a number) collide at step t: from then on a collided
// lane keeps its last state (`live`: the lanes alive, as a mask).
template <int W>
[[gnu::always_inline]] inline void freeze_collided(unsigned positive, std::int64_t t,
                                                   OpenLanes& open, EventSteps& at, VecOf<W>& live,
                                                   const Point<W>& z, const Carried<W>& s,
                                                   Point<W>& zn, Carried<W>& sn, VecOf<W>& g) {
  const unsigned col = ~positive & open.alive;
  if (col) {
    record(col, open.alive, t, at.collision);
    alignas(64) double m[kLanes];
    for (int l = 0; l < kLanes; ++l) m[l] = (open.alive >> l & 1u) ? -1.0 : 0.0;
    live = VecOf<W>::load(m) < VecOf<W>(0.0);
  }
  if (open.alive != OpenLanes::kAll) {
    zn.X = select(live, zn.X, z.X);
    zn.Y = select(live, zn.Y, z.Y);
    sn.U = select(live, sn.U, s.U);
    g = select(live, g, s.U - z.Y);
    sn.H = select(live, sn.H, s.H);
    sn.Pp = select(live, sn.Pp, s.Pp);
  }
}

// The pathwise floor at new minima: alpha X - beta/X >= -max(-U).
template <int W>
[[gnu::always_inline]] inline void update_floor(const Point<W>& zn, const Carried<W>& sn,
                                                const VecOf<W>& g, FloorTrack<W>& f) {
  using namespace simd;
  using Pair = typename VecOf<W>::Pair;
  const Pair zero = lanes<Pair>(0.0), inf = lanes<Pair>(kInf);
#pragma GCC unroll 16
  for (int i = 0; i < VecOf<W>::kPairs; ++i) {
    const Pair newmin = plt(zn.X.p[i], f.xmin.p[i]);
    f.M.p[i] = pmax(f.M.p[i], psub(zero, sn.U.p[i]));
    f.slack.p[i] = pmin(f.slack.p[i], psel(newmin, padd(g.p[i], f.M.p[i]), inf));
    f.xmin.p[i] = pmin(f.xmin.p[i], zn.X.p[i]);
  }
}

// Appends the grid values of every lane to `trace` (if given).
template <int W>
void append_trace(Trajectory* trace, const Point<W>& z) {
  if (!trace) return;
  alignas(64) double xs[kLanes], ys[kLanes];
  z.X.store(xs);
  z.Y.store(ys);
  for (int l = 0; l < kLanes; ++l) {
    trace[l].x.push_back(xs[l]);
    trace[l].y.push_back(ys[l]);
  }
}

// The results of the kLanes paths, with the floor's verdict.
template <int W>
void fill_results(const Params<double>& p, const EventSteps& at, const FloorTrack<W>& f,
                  const Point<W>& z, const Carried<W>& s, PathResult* out) {
  for (int l = 0; l < kLanes; ++l) {
    PathResult& r = out[l];
    r.n_H = at.H[l];
    r.n_D = at.D[l];
    r.n_r = at.r[l];
    r.n_agree = at.agree[l];
    r.n_collision = at.collision[l];
    r.x_min = std::min(f.xmin.lane(l), p.x0);
    r.m_max = f.M.lane(l);
    r.x_end = z.X.lane(l);
    r.y_end = z.Y.lane(l);
    r.u_end = s.U.lane(l);
    r.floor_slack = f.slack.lane(l);
    const double scale = 1.0 + std::fabs(r.m_max);
    const bool at_minima = !(r.floor_slack < -1e-12 * scale);
    const bool at_end = r.x_min >= std::min(p.x0, floor_r(p, r.m_max)) * (1.0 - 1e-12);
    r.floor_ok = at_minima && at_end && r.n_collision < 0;
  }
}

// One packet of kLanes paths, first_path .. first_path + kLanes - 1, on hardware vectors of
// W lanes; `trace` (optional) gets the grid values of every lane. Inlined whole, stages
// included, into the variants below (the AVX2 one compiled for AVX2), so that no function on
// the pairs is left out of line.
template <int W>
void run_packet(const Config& c, const PotentialBound& pbound, std::uint64_t first_path,
                PathResult* out, Trajectory* trace) {
  const Params<double> p = c.p;  // a local copy: loop-invariant for the optimiser
  PacketConstants<W> k(c);       // not const: then the optimiser keeps it in registers
  NormalSource<W> normals(c.seed, first_path);
  Point<W> z{VecOf<W>(p.x0), VecOf<W>(p.y0)};
  Carried<W> s{U_of(p, z.X, z.Y), H_of(p, z.X, z.Y), potential_prime(p, z.X)};
  bool s_exact = true;  // whether s.H is exact
  FloorTrack<W> track{z.X, -s.U, VecOf<W>(kInf)};
  OpenLanes open(c.levels);
  EventSteps at;
  VecOf<W> live = VecOf<W>(0.0) < VecOf<W>(1.0);
  for (int l = 0; trace && l < kLanes; ++l) {
    trace[l].x.assign(1, p.x0);
    trace[l].y.assign(1, p.y0);
  }
  for (std::int64_t n = 0; n < c.steps; ++n) {
    const VecOf<W> dW = increment(normals, n, c.refine, k.sdw);
    Point<W> zn;
    Carried<W> sn;
    VecOf<W> g;  // alpha X - beta/X at the new point
    scheme_step(c, p, k, z, s, dW, zn, sn, g);
    const std::int64_t t = n + 1;
    sn.H = s.H;
    const unsigned open_H = open.H & open.alive;
    bool exact = !c.screen_H;
    if (!exact && open_H) exact = screen_H(c, pbound, k, z, s, zn, sn, open_H);
    if (exact)
      record(exact_H_hits(c, p, k, normals, n, s_exact, z, s, zn, sn, open_H), open.H, t, at.H);
    s_exact = exact;
    freeze_collided(record_thresholds(k, zn, t, open, at), t, open, at, live, z, s, zn, sn, g);
    update_floor(zn, sn, g, track);
    z = zn;
    s = sn;
    append_trace(trace, z);
    if (!open.alive) break;
  }
  fill_results(p, at, track, z, s, out);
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
