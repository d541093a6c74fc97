#include "ovm/sde.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <thread>

#include "ovm/model.hpp"
#include "ovm/rng.hpp"
#include "ovm/scenario.hpp"
#include "ovm/simd.hpp"

namespace ovm::sde {

using simd::kLanes;
using simd::Vec;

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
  const double s = std::sqrt(m * m + 4.0 * p.alpha * p.beta);
  return m >= 0 ? 2.0 * p.beta / (m + s) : (s - m) / (2.0 * p.alpha);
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

// Two blocks' words (w0..w3 of blocks q, q + 1) to u1 = (k + 1/2) 2^-52 with k the top 52 bits
// of (w1, w0) (PhiloxStream::to_open_unit), and, from the top 52 bits k' of (w3, w2), the angle
// ((k' >> 3) + 1/2) 2^-49 pi/4 and three signs +-1 (bits 0, 1, 2: swap cos and sin, the
// signs of z_{2q} and z_{2q+1}).
void words_to_doubles(const std::uint32_t* w0, const std::uint32_t* w1, const std::uint32_t* w2,
                      const std::uint32_t* w3, double (&v)[5][2]) {
#ifdef OVM_SIMD_SSE2
  const __m128i lo = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(w0));
  const __m128i hi = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(w1));
  const __m128i lo2 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(w2));
  const __m128i hi2 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(w3));
  const __m128i k = _mm_srli_epi64(_mm_unpacklo_epi32(lo, hi), 12);
  const __m128i k2 = _mm_srli_epi64(_mm_unpacklo_epi32(lo2, hi2), 12);
  // An integer below 2^52 as a double: OR it into the mantissa of 2^52, subtract 2^52.
  const __m128i two52 = _mm_set1_epi64x(0x4330000000000000LL);
  const __m128d t52 = _mm_set1_pd(0x1p52);
  const __m128d kd = _mm_sub_pd(_mm_castsi128_pd(_mm_or_si128(k, two52)), t52);
  const __m128d ad = _mm_sub_pd(_mm_castsi128_pd(_mm_or_si128(_mm_srli_epi64(k2, 3), two52)), t52);
  const __m128d half = _mm_set1_pd(0.5);
  _mm_storeu_pd(v[0], _mm_mul_pd(_mm_add_pd(kd, half), _mm_set1_pd(0x1p-52)));
  _mm_storeu_pd(v[1], _mm_mul_pd(_mm_mul_pd(_mm_add_pd(ad, half), _mm_set1_pd(0x1p-49)),
                                 _mm_set1_pd(std::numbers::pi / 4)));
  const __m128i one = _mm_set1_epi64x(1);
  const __m128i unit = _mm_set1_epi64x(0x3FF0000000000000LL);  // 1.0; the sign bit from k'
  _mm_storeu_pd(v[2],
                _mm_castsi128_pd(_mm_or_si128(unit, _mm_slli_epi64(_mm_and_si128(k2, one), 63))));
  _mm_storeu_pd(v[3], _mm_castsi128_pd(_mm_or_si128(
                          unit, _mm_slli_epi64(_mm_and_si128(_mm_srli_epi64(k2, 1), one), 63))));
  _mm_storeu_pd(v[4], _mm_castsi128_pd(_mm_or_si128(
                          unit, _mm_slli_epi64(_mm_and_si128(_mm_srli_epi64(k2, 2), one), 63))));
#else
  for (int i = 0; i < 2; ++i) {
    v[0][i] = PhiloxStream::to_open_unit(w0[i], w1[i]);
    const std::uint64_t k = ((static_cast<std::uint64_t>(w3[i]) << 32) | w2[i]) >> 12;
    v[1][i] = (static_cast<double>(k >> 3) + 0.5) * 0x1p-49 * (std::numbers::pi / 4);
    v[2][i] = (k & 1u) ? -1.0 : 1.0;
    v[3][i] = (k & 2u) ? -1.0 : 1.0;
    v[4][i] = (k & 4u) ? -1.0 : 1.0;
  }
#endif
}

// The standard normals z_j of kLanes paths, j = 0, 1, ...: Box-Muller on block j/2 of the
// path's normal stream, z_{2q} = R cos(theta), z_{2q+1} = R sin(theta) with R = sqrt(-2 log u1)
// (u1: words 0, 1) and theta uniform on [0, 2 pi) drawn as an octant (3 bits of words 2, 3)
// and an angle in [0, pi/4) (the other 49 bits): there sin is one vector call and
// cos = sqrt(1 - sin^2) is well conditioned.
class NormalSource {
 public:
  NormalSource(std::uint64_t seed, std::uint64_t first_path) {
    for (int l = 0; l < kLanes; ++l) streams_.emplace_back(seed, first_path + l);
  }
  // z_j for every lane; j must not decrease.
  Vec get(std::int64_t j) {
    if (j >= base_ + kBuffer || j < base_) refill(j - j % kBuffer);
    return Vec::load(buf_[j - base_]);
  }
  const PhiloxStream& stream(int lane) const { return streams_[lane]; }

 private:
  void refill(std::int64_t base) {
    base_ = base;
    constexpr int kBlocks = kBuffer / 2;
    alignas(16) double u1[kBlocks][kLanes], angle[kBlocks][kLanes];
    alignas(16) double swap[kBlocks][kLanes], sign0[kBlocks][kLanes], sign1[kBlocks][kLanes];
    alignas(16) std::uint32_t w0[kBlocks], w1[kBlocks], w2[kBlocks], w3[kBlocks];
    std::uint32_t* const w[4] = {w0, w1, w2, w3};
    for (int l = 0; l < kLanes; ++l) {
      streams_[l].blocks(StreamTag::normal, static_cast<std::uint64_t>(base / 2), kBlocks, w);
      for (int q = 0; q < kBlocks; q += 2) {
        double v[5][2];
        words_to_doubles(w0 + q, w1 + q, w2 + q, w3 + q, v);
        for (int i = 0; i < 2; ++i) {
          u1[q + i][l] = v[0][i];
          angle[q + i][l] = v[1][i];
          swap[q + i][l] = v[2][i];
          sign0[q + i][l] = v[3][i];
          sign1[q + i][l] = v[4][i];
        }
      }
    }
    const Vec zero(0.0);
    for (int q = 0; q < kBlocks; ++q) {
      const Vec r = sqrt(-2.0 * log(Vec::load(u1[q])));
      const Vec sn = sin(Vec::load(angle[q]));
      const Vec cs = sqrt(1.0 - sn * sn);
      const Vec sw = Vec::load(swap[q]) < zero;
      (r * Vec::load(sign0[q]) * select(sw, sn, cs)).store(buf_[2 * q]);
      (r * Vec::load(sign1[q]) * select(sw, cs, sn)).store(buf_[2 * q + 1]);
    }
  }
  std::vector<PhiloxStream> streams_;
  std::int64_t base_ = -kBuffer;
  alignas(16) double buf_[kBuffer][kLanes];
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
// are the model template's, with a margin far above the rounding errors. The kernel evaluates H
// exactly whenever these bounds cannot exclude a crossing, so its decisions are those of exact
// tracking (see run_packet).
class PotentialBound {
 public:
  explicit PotentialBound(const Params<double>& p)
      : hi_(2.0 * std::max(p.x0, x_inf(p)) + 4.0 * p.d), inv_h_(kCells / hi_) {
    double prev = potential(p, 0.0);
    for (int k = 0; k < kCells; ++k) {
      const double next = potential(p, hi_ * (k + 1) / kCells);
      const double m = std::max(prev, next);
      ub_[k] = m + 1e-9 * (1.0 + std::fabs(m));
      prev = next;
    }
  }
  // An upper bound of P(x) in every lane; +inf outside [0, hi).
  Vec upper(const Vec& x) const {
    alignas(16) double xs[kLanes], out[kLanes];
    x.store(xs);
    for (int l = 0; l < kLanes; ++l) {
      const double t = xs[l] * inv_h_;
      out[l] = (t >= 0.0 && t < kCells) ? ub_[static_cast<int>(t)] : kInf;
    }
    return Vec::load(out);
  }

 private:
  static constexpr int kCells = 4096;
  double hi_, inv_h_;
  double ub_[kCells];
};

// One packet of kLanes paths, first_path .. first_path + kLanes - 1; `trace` (optional) gets the
// grid values of every lane.
void run_packet(const Config& c, const PotentialBound& pbound, std::uint64_t first_path,
                PathResult* out, Trajectory* trace) {
  const Params<double> p = c.p;  // a local copy: loop-invariant for the optimiser
  const Levels lv = c.levels;
  const double dt = c.dt;
  const double sdw = std::sqrt(dt / c.refine);
  const double eps = c.eps;
  const double bridge_scale = 2.0 / (eps * eps * dt);
  // xu: (1 + alpha dt) X^2 - b X - beta dt = 0.
  const double qa = 1.0 + p.alpha * dt;
  const double inv_2qa = 1.0 / (2.0 * qa);
  const double four_qa_beta_dt = 4.0 * qa * p.beta * dt;
  const double two_beta_dt = 2.0 * p.beta * dt;

  NormalSource normals(c.seed, first_path);
  Vec X(p.x0), Y(p.y0);
  Vec U = U_of(p, X, Y);
  Vec Hc = H(p, X, Y);  // H at the last grid point: exact, or an upper bound < h_exceed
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
    if (c.scheme == Scheme::xu) {
      Un = U - dt * potential_prime(p, X) - eps * dW;
      const Vec b = X + dt * Un;
      const Vec s = sqrt(b * b + four_qa_beta_dt);
      Xn = (b + s) * inv_2qa;
      const Vec negative = b < zero;  // then the other form of the root avoids cancellation
      if (bits(negative)) Xn = select(negative, two_beta_dt / (s - b), Xn);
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
      const Vec Hub = 0.5 * sqr(Yn) + pbound.upper(Xn);
      Vec need = c_H <= Hub;
      if (c.bridge) need = need | (bridge_scale * (c_H - Hc) * (c_H - Hub) < 40.0 * sqr(Y));
      exact = (bits(need) & open_H & alive) != 0;
      Hn = Hub;
    }
    if (exact) {
      if (!hc_exact) Hc = H(p, X, Y);
      Hn = H(p, Xn, Yn);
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
          if (u[n % 2] < std::exp(-arg)) hit |= 1u << l;
        }
      }
      record(hit, open_H, t, n_H);
    }
    hc_exact = exact;
    if (open_D) record(bits(Xn < x_D) & alive, open_D, t, n_D);
    if (open_r) record(bits(Xn < x_r) & alive, open_r, t, n_r);
    if (open_agree) {
      // Outside agree_delta, or not a number (a blown-up explicit scheme).
      const unsigned inside = bits((agree_x <= Xn) & (abs(Yn) <= agree_y));
      record(~inside & alive, open_agree, t, n_agree);
    }
    const unsigned col = ~bits(zero < Xn) & alive;  // X <= 0, or not a number
    if (col) {  // a collided lane keeps its last state from now on
      record(col, alive, t, n_col);
      alignas(16) double m[kLanes];
      for (int l = 0; l < kLanes; ++l) m[l] = (alive >> l & 1u) ? -1.0 : 0.0;
      live = Vec::load(m) < zero;
    }
    if (alive != all) {
      Xn = select(live, Xn, X);
      Yn = select(live, Yn, Y);
      Un = select(live, Un, U);
      g = select(live, g, U - Y);
      Hn = select(live, Hn, Hc);
    }

    // The pathwise floor at new minima: alpha X - beta/X >= -max(-U).
    const Vec newmin = Xn < xmin;
    M = max(M, -Un);
    slack = min(slack, select(newmin, g + M, Vec(kInf)));
    xmin = min(xmin, Xn);
    X = Xn;
    Y = Yn;
    U = Un;
    Hc = Hn;
    if (trace) {
      alignas(16) double xs[kLanes], ys[kLanes];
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

}  // namespace

std::vector<PathResult> simulate(const Config& c, std::uint64_t paths, int threads,
                                 std::atomic<std::uint64_t>* done) {
  std::vector<PathResult> results(paths);
  const PotentialBound pbound(c.p);
  const std::uint64_t packets = (paths + kLanes - 1) / kLanes;
  std::atomic<std::uint64_t> next{0};
  auto work = [&] {
    PathResult buf[kLanes];
    for (std::uint64_t k = next++; k < packets; k = next++) {
      const std::uint64_t first = k * kLanes;
      run_packet(c, pbound, first, buf, nullptr);
      const std::uint64_t n = std::min<std::uint64_t>(kLanes, paths - first);
      std::copy(buf, buf + n, results.begin() + static_cast<std::ptrdiff_t>(first));
      if (done) *done += n;
    }
  };
  const int t = std::max(1, std::min<int>(threads, static_cast<int>(packets)));
  std::vector<std::thread> pool;
  for (int i = 1; i < t; ++i) pool.emplace_back(work);
  work();
  for (std::thread& th : pool) th.join();
  return results;
}

std::vector<Trajectory> trajectories(const Config& c, std::uint64_t first, std::uint64_t count) {
  std::vector<Trajectory> out;
  const PotentialBound pbound(c.p);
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
