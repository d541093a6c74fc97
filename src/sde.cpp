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

// The standard normals z_j of kLanes paths, j = 0, 1, ...: Box-Muller on the two uniforms of
// block j/2 of the path's normal stream (cos for even j, sin for odd j).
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
    alignas(16) double u1[kBuffer / 2][kLanes];
    alignas(16) double u2[kBuffer / 2][kLanes];
    for (int l = 0; l < kLanes; ++l) {
      for (int q = 0; q < kBuffer / 2; ++q) {
        const auto u =
            streams_[l].uniforms(StreamTag::normal, static_cast<std::uint64_t>(base / 2 + q));
        u1[q][l] = u[0];
        u2[q][l] = u[1];
      }
    }
    for (int q = 0; q < kBuffer / 2; ++q) {
      const Vec r = sqrt(-2.0 * log(Vec::load(u1[q])));
      const Vec theta = (2.0 * std::numbers::pi) * Vec::load(u2[q]);
      (r * cos(theta)).store(buf_[2 * q]);
      (r * sin(theta)).store(buf_[2 * q + 1]);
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

// One packet of kLanes paths, first_path .. first_path + kLanes - 1; `trace` (optional) gets the
// grid values of every lane.
void run_packet(const Config& c, std::uint64_t first_path, PathResult* out, Trajectory* trace) {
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
  Vec Hc = H(p, X, Y);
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
    Vec Xn, Yn, Un;
    if (c.scheme == Scheme::xu) {
      Un = U - dt * potential_prime(p, X) - eps * dW;
      const Vec b = X + dt * Un;
      const Vec s = sqrt(b * b + four_qa_beta_dt);
      Xn = select(zero <= b, (b + s) * inv_2qa, two_beta_dt / (s - b));
      Yn = Un - U_of(p, Xn, zero);  // Y = U - (alpha X - beta/X)
    } else {
      const auto drift = c.scheme == Scheme::naive ? B(p, X, Y) : B_delta(p, X, Y, c.delta);
      Xn = X + dt * drift[0];
      Yn = Y + dt * drift[1] - eps * dW;
      Un = U_of(p, Xn, Yn);
    }
    const Vec Hn = H(p, Xn, Yn);
    const std::int64_t t = n + 1;

    // tau^H, with the bridge between grid points.
    unsigned hit = bits(c_H < Hn) & open_H & alive;
    if (c.bridge && (open_H & alive & ~hit)) {
      const Vec arg = bridge_scale * (c_H - Hc) * (c_H - Hn) / sqr(Y);
      unsigned cand = bits(arg < Vec(40.0)) & open_H & alive & ~hit;
      for (int l = 0; cand; ++l, cand >>= 1) {
        if (!(cand & 1u)) continue;
        const auto u =
            normals.stream(l).uniforms(StreamTag::bridge, static_cast<std::uint64_t>(n / 2));
        if (u[n % 2] < std::exp(-arg.lane(l))) hit |= 1u << l;
      }
    }
    record(hit, open_H, t, n_H);
    record(bits(Xn < x_D) & alive, open_D, t, n_D);
    record(bits(Xn < x_r) & alive, open_r, t, n_r);
    if (open_agree) {
      record(bits((Xn < agree_x) | (agree_y < abs(Yn))) & alive, open_agree, t, n_agree);
    }
    const unsigned col = bits(Xn <= zero) & alive;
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
    }

    // The pathwise floor at new minima: alpha X - beta/X >= -max(-U).
    const Vec newmin = Xn < xmin;
    M = max(M, -Un);
    slack = min(slack, select(newmin, p.alpha * Xn - p.beta / Xn + M, Vec(kInf)));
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
  const std::uint64_t packets = (paths + kLanes - 1) / kLanes;
  std::atomic<std::uint64_t> next{0};
  auto work = [&] {
    PathResult buf[kLanes];
    for (std::uint64_t k = next++; k < packets; k = next++) {
      const std::uint64_t first = k * kLanes;
      run_packet(c, first, buf, nullptr);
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
  PathResult buf[kLanes];
  Trajectory tr[kLanes];
  for (std::uint64_t k = first; k < first + count; k += kLanes) {
    run_packet(c, k, buf, tr);
    for (int l = 0; l < kLanes && k + l < first + count; ++l) {
      tr[l].result = buf[l];
      out.push_back(std::move(tr[l]));
    }
  }
  return out;
}

}  // namespace ovm::sde
