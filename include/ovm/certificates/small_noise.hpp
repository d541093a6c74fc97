// Explicit small-noise bounds, exponentially small in 1/eps^2, that replace the paper's
// second-moment bounds (issue 10). Each is an upper bound of a probability of the SDE
// E:initial_stochastic, evaluated with outward-rounded interval arithmetic (the hi end); the
// derivations, with every assumption, are in the stochastic report ("Small-noise bounds").
//   (a) exceedance: P(tau^H < L) <= exceedance_bound, from the exponential supermartingale
//       exp(theta M - theta^2 <M>/2) of M = -eps int Y dW and dH <= (eps^2/2 - alpha Y^2) dt + dM.
//   (b) near collision: P(min_{t<=L} X_t < r [and before tau^H]) <= near_collision_bound, from
//       MATH.md's structural identity dU = -P'(X) dt - eps dW and the first-passage law of a
//       Brownian motion with drift.
#pragma once

#include <optional>
#include <string>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/model/params.hpp"
#include "ovm/simulation/stats.hpp"

namespace ovm {

struct SmallNoiseConstants {
  Params<Interval> p;
  Interval ybar;       // sqrt(2 (h0 + 1))
  Interval U0;         // U at the start: y0 + alpha x0 - beta/x0
  Interval drift_sup;  // A_+ = alpha (1 + tanh 2 - v0) > sup_x P'(x)
  // A_H = P'(xbar) >= P'(x) on {H <= h0 + 1} (x <= xbar there); when E:xbar is proved.
  std::optional<Interval> drift_sup_H;
};
SmallNoiseConstants small_noise_constants(const Params<Interval>& p);

// (a) An upper bound of P(tau^H < L), tau^H the first time H > h0 + 1: with a = 1 - eps^2 L/2,
//   exp(-(2 alpha/eps^2) a)                                  (theta = 2 alpha/eps^2), and
//   exp(-theta a + (theta^2/2 - theta alpha/eps^2) eps^2 ybar^2 L) for theta >= 2 alpha/eps^2,
// at the optimal theta = alpha/eps^2 + a/(eps^2 ybar^2 L) when that is admissible; the smaller.
// 1 when eps^2 L >= 2. The hi end of an interval evaluation (over a box: of every point).
double exceedance_bound(const SmallNoiseConstants& k, double eps, double L);

// (b) An upper bound of P(min_{t<=L} X_t < r') for every r' in r (an interval holding the
// threshold; the bound is taken at its hi end), or of P(X_t < r' for some t <= L ^ tau^H) when
// before_tau_H and A_H is available: with m = U0 - (alpha r - beta/r) and A = A_+ (or A_H),
//   P(max_{t<=L} (eps W_t + A t) >= m) = Phibar((m - A L)/(eps sqrt L))
//                                       + exp(2 A m/eps^2) Phibar((m + A L)/(eps sqrt L)).
// 1 when r reaches x0 or m <= 0.
double near_collision_bound(const SmallNoiseConstants& k, const Interval& r, double eps, double L,
                            bool before_tau_H);

// An upper bound of P(max_{t<=L} (sigma W_t + mu t) >= m) for every m >= m_lo and mu <= mu_hi
// (W a standard Brownian motion; the first-passage law of Brownian motion with drift), with
// Phibar from MPFR's correctly rounded erfc rounded up; 1 when m_lo <= 0.
double drifted_passage_upper(double m_lo, double mu_hi, double sigma, double L);

// The derivations of (a) and (b), step by step with their assumptions, and the constants they
// use (r: the tau^D threshold), as Markdown for the stochastic report.
std::string small_noise_derivations_md(const SmallNoiseConstants& k, const Interval& r);

// A bound is refuted by an estimate only when the whole confidence interval lies above it.
Verdict bound_verdict(const BinomialInterval& ci, double bound);

}  // namespace ovm
