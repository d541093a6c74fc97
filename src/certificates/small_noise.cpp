#include "ovm/certificates/small_noise.hpp"

#include <mpfr.h>

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "ovm/arithmetic/mpfr_value.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/model/model.hpp"

namespace ovm {

SmallNoiseConstants small_noise_constants(const Params<Interval>& p) {
  SmallNoiseConstants k;
  k.p = p;
  k.ybar = ybar(p);
  k.U0 = p.y0 + p.alpha * p.x0 - p.beta / p.x0;
  k.drift_sup = p.alpha * (1.0 + p.tanh2 - p.v0);
  const XbarResult xb = certify_xbar(p);
  if (xb.proved()) {
    // P' is increasing (V is), so P'(x) <= P'(xbar_hi) for x <= xbar.
    k.drift_sup_H = potential_prime(p, Interval(xb.krawczyk.root.hi()));
  }
  return k;
}

double exceedance_bound(const SmallNoiseConstants& k, double eps, double L) {
  const Interval e2 = sqr(Interval(eps));
  const Interval a = 1.0 - e2 * Interval(L) / 2.0;
  if (!(a.lo() > 0)) return 1.0;
  // theta = 2 alpha_lo/eps^2 rounded down: theta <= 2 alpha/eps^2 at every point of a box.
  const double theta1 = (2.0 * Interval(k.p.alpha.lo()) / e2).lo();
  double best = exp(-Interval(theta1) * a).hi();
  // theta >= 2 alpha_hi/eps^2 at every point: the float optimum, when it is that large.
  const double theta_min = (2.0 * Interval(k.p.alpha.hi()) / e2).hi();
  const double yb = k.ybar.mid();
  const double theta2 = k.p.alpha.mid() / (eps * eps) + a.mid() / (eps * eps * yb * yb * L);
  if (theta2 > theta_min) {
    const Interval th(theta2);
    const Interval ex =
        -th * a + (sqr(th) / 2.0 - th * k.p.alpha / e2) * e2 * sqr(k.ybar) * Interval(L);
    best = std::min(best, exp(ex).hi());
  }
  return std::min(best, 1.0);
}

double drifted_passage_upper(double m_lo, double mu_hi, double sigma, double L) {
  if (!(m_lo > 0)) return 1.0;
  const Interval s = Interval(sigma) * sqrt(Interval(L));
  const Interval root2 = sqrt(Interval(2.0));
  // Phibar(z) = erfc(z/sqrt 2)/2 is decreasing: the lo ends of the arguments give upper bounds.
  const double x1 = ((Interval(m_lo) - Interval(mu_hi) * Interval(L)) / s / root2).lo();
  const double x2 = ((Interval(m_lo) + Interval(mu_hi) * Interval(L)) / s / root2).lo();
  const double e = (2.0 * Interval(mu_hi) * Interval(m_lo) / sqr(Interval(sigma))).hi();
  thread_local MpfrValue t1(128), t2(128), ex(128);
  // Every operation rounded up: the sum is an upper bound (MPFR's exponent range holds the
  // huge exp and the tiny erfc; an overflow gives +inf and the bound 1).
  mpfr_set_d(t1.get(), x1, MPFR_RNDN);  // exact
  mpfr_erfc(t1.get(), t1.get(), MPFR_RNDU);
  mpfr_set_d(t2.get(), x2, MPFR_RNDN);
  mpfr_erfc(t2.get(), t2.get(), MPFR_RNDU);
  mpfr_set_d(ex.get(), e, MPFR_RNDN);
  mpfr_exp(ex.get(), ex.get(), MPFR_RNDU);
  mpfr_mul(t2.get(), t2.get(), ex.get(), MPFR_RNDU);
  mpfr_add(t1.get(), t1.get(), t2.get(), MPFR_RNDU);
  mpfr_div_2ui(t1.get(), t1.get(), 1, MPFR_RNDU);
  const double b = mpfr_get_d(t1.get(), MPFR_RNDU);
  return std::isnan(b) ? 1.0 : std::min(b, 1.0);
}

double near_collision_bound(const SmallNoiseConstants& k, const Interval& r, double eps, double L,
                            bool before_tau_H) {
  if (!(r.hi() < k.p.x0.lo()) || !(r.lo() > 0)) return 1.0;
  // alpha r - beta/r is increasing in r: at r.hi it is largest, m smallest.
  const Interval rh(r.hi());
  const Interval m = k.U0 - (k.p.alpha * rh - k.p.beta / rh);
  const Interval A = before_tau_H && k.drift_sup_H ? *k.drift_sup_H : k.drift_sup;
  return drifted_passage_upper(m.lo(), A.hi(), eps, L);
}

namespace {

// The heading and the standing assumptions of both derivations.
const char* md_assumptions() {
  return R"(## Small-noise bounds: derivations

Standing assumptions. (A1) The SDE E:initial_stochastic, dX = Y dt, dY = B_2(X, Y) dt - eps dW,
with B_2 = -P'(X) - gamma(X) Y, gamma(x) = alpha + beta/x^2, W a standard Brownian motion, has a
strong solution on [0, L] with X > 0 (MATH.md's structural identity: U below has a bounded
drift, so it is finite, and beta/X forces dX/dt > 0 before X can reach 0). (A2) alpha > 0,
beta > 0. (A3) P >= 0 on (0, inf): P(x_inf) = 0 and P' = alpha (V(x/d) - v0) is increasing (V
is) with its zero at x_inf (R:Pstructure). Nothing else is assumed; in particular not the
paper's regularisation.

)";
}

// Derivation (a): T:Hbounded, exponentially.
const char* md_derivation_a() {
  return R"(### (a) T:Hbounded, exponentially

1. Ito's formula for H = Y^2/2 + P(X): dH = P'(X) Y dt + Y dY + (eps^2/2) dt
   = (eps^2/2 - gamma(X) Y^2) dt + dM, with M_t = -eps int_0^t Y dW (the sign of the noise is
   MATH.md's) and <M>_t = eps^2 int_0^t Y^2 ds.
2. gamma >= alpha (A2), so for every t: H_t - h0 <= eps^2 t/2 - (alpha/eps^2) <M>_t + M_t.
3. Let tau = tau^H (first time H > h0 + 1). For theta > 0, Z_t = exp(theta M_{t^tau} -
   (theta^2/2) <M>_{t^tau}) is a positive continuous local martingale with Z_0 = 1, hence a
   supermartingale, and P(sup_{t<=L} Z_t >= lambda) <= 1/lambda (maximal inequality for
   nonnegative supermartingales).
4. On {tau^H < L}: H is continuous and H_0 = h0, so H_tau = h0 + 1, and step 2 at t = tau < L
   gives a := 1 - eps^2 L/2 <= M_tau - (alpha/eps^2) <M>_tau. Assume eps^2 L < 2 (a > 0).
5. If theta <= 2 alpha/eps^2, then theta (M_tau - (alpha/eps^2) <M>_tau) <= log Z_tau, so
   Z_tau >= exp(theta a) and P(tau^H < L) <= exp(-theta a); the best such theta gives
   **P(tau^H < L) <= exp(-(2 alpha/eps^2)(1 - eps^2 L/2))**. No bound on Y is used.
6. If theta >= 2 alpha/eps^2: theta (M - (alpha/eps^2) <M>) = log Z + (theta^2/2 - theta
   alpha/eps^2) <M>, and before tau^H, Y^2 = 2 (H - P(X)) <= 2 (h0 + 1) = ybar^2 by (A3), so
   <M>_tau <= eps^2 ybar^2 L and P(tau^H < L) <= exp(-theta a + (theta^2/2 - theta alpha/eps^2)
   eps^2 ybar^2 L). Its minimum, at theta* = alpha/eps^2 + a/(eps^2 ybar^2 L) (admissible when
   a > alpha ybar^2 L, i.e. for short horizons), is exp(-(a + alpha ybar^2 L)^2 / (2 eps^2 ybar^2
   L)), which is below the plain exponential martingale inequality exp(-a^2/(2 eps^2 ybar^2 L)).
7. The check reports the smaller of 5 and 6. Consequences: eps^2 log P(tau^H < L) <= -2 alpha +
   alpha eps^2 L, exponentially small in 1/eps^2 for L < 2/eps^2 (the paper's 4 eps^2 ybar^2 L
   is polynomial). Read as a large-deviation statement: any rate of P(tau^H < L) as eps -> 0 at
   fixed L is at least 2 alpha (the energy gap 1 times 2 alpha); from a start at energy h the gap
   is h0 + 1 - h, e.g. the rate from the equilibrium (x_inf, 0) is at least 2 alpha (h0 + 1), a
   rigorous lower bracket of the quasi-potential barrier W to {H = h0 + 1}.
8. Evaluation: eps and L are doubles (exact); a by interval arithmetic; theta = 2 alpha_lo/eps^2
   rounded down (so theta <= 2 alpha/eps^2 at every point of a parameter box); the theta of 6
   only when it is >= 2 alpha_hi/eps^2 rounded up; the exponents with the enclosures of alpha
   and ybar; exp rounded up; the hi end is the bound.

)";
}

// Derivation (b): near collision from the structural identity.
const char* md_derivation_b() {
  return R"(### (b) Near collision from the structural identity

Assumptions in addition: r < x0; A_+ = alpha (1 + tanh 2 - v0), so P'(x) < A_+ for every x > 0
(V < 1 + tanh 2); for the version before tau^H: E:xbar and E:levelsetscompact ({H <= h0 + 1} lies
in (0, xbar] x [-ybar, ybar]) and P' increasing give P'(X_s) <= A_H = P'(xbar) for s <= tau^H.

1. U = Y + alpha X - beta/X. X is C^1 with X' = Y, so d(alpha X - beta/X) = gamma(X) Y dt (no Ito
   term), and dU = dY + gamma(X) Y dt = -P'(X) dt - eps dW.
2. Let tau_r = inf{t : X_t < r}. On {tau_r <= L}: X >= r on [0, tau_r], X_{tau_r} = r, and X < r
   at times decreasing to tau_r, so Y_{tau_r} = X'(tau_r) <= 0 and U_{tau_r} <= alpha r - beta/r.
3. From 1: U_0 - U_{tau_r} = int_0^{tau_r} P'(X_s) ds + eps W_{tau_r} <= A tau_r + eps
   W_{tau_r}, so with m = U_0 - (alpha r - beta/r): eps W_{tau_r} + A tau_r >= m (A = A_+; or
   A = A_H on {tau_r <= tau^H}).
4. Hence {tau_r <= L} lies in {max_{t<=L} (eps W_t + A t) >= m}, and for m > 0 the first-passage
   law of Brownian motion with drift (the inverse-Gaussian law; e.g. Karatzas and Shreve,
   Brownian Motion and Stochastic Calculus, section 3.5.C) gives
   **P(min_{t<=L} X_t < r) <= Phibar((m - A L)/(eps sqrt L)) + exp(2 A m/eps^2) Phibar((m + A L)/(eps sqrt L))**
   <= 2 Phibar((m - A L)/(eps sqrt L)) (the reflection principle's bound, for A L < m), which
   is about exp(-(m - A L)^2/(2 eps^2 L)): exponentially small in 1/eps^2 for L < m/A.
5. With r = phi_lower/2 and A = A_H this bounds the event P:longcollision is about,
   P(tau^D < L, tau^D <= tau^H), in place of (4/phi_lower^2)(C1 + C2) eps^2 L; with A = A_+ it
   needs no tau^H at all, and with (a) it gives the near-collision form of T:main,
   P(min_{t<=L} X_t < phi_lower/2) <= min{(b) with A_+, (b) with A_H + (a)}.
6. Evaluation: alpha r - beta/r is increasing in r, so m is enclosed at the hi end of r (an
   interval holding both the exact phi_lower/2 and the simulation's double threshold); the
   probability in 4 is decreasing in m and increasing in A, so it is evaluated at (m_lo, A_hi);
   the arguments of Phibar = erfc(./sqrt 2)/2 are taken at their lo ends, erfc is MPFR's
   (correctly rounded) rounded up, and the exp, product and sum are rounded up (128-bit MPFR,
   whose exponent range holds exp(2 A m/eps^2) and the tiny erfc).

)";
}

// What the two bounds do not give, and the head of the constants table.
const char* md_limits() {
  return R"(Limits: both bounds control one excursion of length L; they become vacuous as L grows
(eps^2 L >= 2 for (a), L >= m/A for (b)), so they do not prove the Extensions conjecture that
the times are exponentially large in 1/eps^2 (that needs a renewal argument over blocks of
length L started from a set where U is bounded below).

| constant | enclosure | role |
|---|---|---|
)";
}

std::string iv(const Interval& x) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.17g, %.17g]", x.lo(), x.hi());
  return std::string(buf);
}

// The rows of the constants table.
std::string md_constants(const SmallNoiseConstants& k, const Interval& r) {
  const Interval rh(r.hi());
  const Interval m = k.U0 - (k.p.alpha * rh - k.p.beta / rh);
  std::ostringstream s;
  s << "| ybar | " << iv(k.ybar) << " | (a) step 6 |\n"
    << "| U0 = y0 + alpha x0 - beta/x0 | " << iv(k.U0) << " | (b) |\n"
    << "| A_+ = alpha (1 + tanh 2 - v0) | " << iv(k.drift_sup) << " | (b), no tau^H |\n"
    << "| A_H = P'(xbar) | " << (k.drift_sup_H ? iv(*k.drift_sup_H) : "n/a (E:xbar not proved)")
    << " | (b) before tau^H |\n"
    << "| r = phi_lower/2 | " << iv(r) << " | the tau^D threshold |\n"
    << "| m(r) = U0 - (alpha r - beta/r) | " << iv(m) << " | at r.hi |\n"
    << "| m/A_+ | " << iv(m / k.drift_sup)
    << " | horizon below which (b) is exponentially small |\n\n";
  return s.str();
}

}  // namespace

std::string small_noise_derivations_md(const SmallNoiseConstants& k, const Interval& r) {
  return std::string(md_assumptions()) + md_derivation_a() + md_derivation_b() + md_limits() +
         md_constants(k, r);
}

Verdict bound_verdict(const BinomialInterval& ci, double bound) {
  return ci.lo > bound ? Verdict::refuted : Verdict::consistent;
}

}  // namespace ovm
