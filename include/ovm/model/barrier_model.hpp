// The barrier of section 4 (MATH.md, "Barrier"), written once: the exact solution
// phi_dagger of E:stochasticbarrier, the smooth step rho, the flattened barrier phi of
// E:barrierdef, the danger function D and the drift functional digamma. Templates on the
// parameter scalar P and the state scalar S (double, Interval, Jet<Interval>), plus sound
// interval enclosures of rho, phi and their first two derivatives on any interval.
#pragma once

#include <algorithm>
#include <limits>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/model.hpp"
#include "ovm/model/params.hpp"

namespace ovm {

// The constants the barrier is built from (names as in MATH.md).
template <class P>
struct BarrierConstants {
  P ybar, x_dagger, phi_lower, varpi;  // varpi = varpi_dagger (E:varpidef)
  P K1;                                // alpha x_dagger - beta/x_dagger
  P K0;                                // K1 - ybar (after E:stochasticbarrier, MATH.md)
  P phi_varpi;                         // phi_dagger(varpi_dagger)
};

// E:stochasticbarrier, closed form: alpha phi - beta/phi = K0 - y (MATH.md), so phi_dagger is
// the level root of the structural identity's alpha x - beta/x at w = K0 - y. phi_dagger
// depends on y only through w, so phi_dagger(p, K1, y + ybar) is the same function with the
// shift done exactly.
template <class P, class S>
S phi_dagger(const Params<P>& p, const P& K0, const S& y) {
  return level_root(p, S(K0 - y));
}

// E:barrierODE and its derivative: phi_dagger' = f(phi_dagger), phi_dagger'' = f'(phi) f(phi),
// as functions of the value phi = phi_dagger(y).
template <class P, class S>
S phi_dagger_prime(const Params<P>& p, const S& phi) {
  return f(p, phi);
}
template <class P, class S>
S phi_dagger_second(const Params<P>& p, const S& phi) {
  return f_prime(p, phi) * f(p, phi);
}

template <class P>
BarrierConstants<P> barrier_constants(const Params<P>& p) {
  BarrierConstants<P> b;
  b.ybar = ybar(p);
  b.x_dagger = x_dagger(p);
  b.phi_lower = phi_lower(p);
  b.varpi = varpi_dagger(p);
  b.K1 = p.alpha * b.x_dagger - p.beta / b.x_dagger;
  b.K0 = b.K1 - b.ybar;
  b.phi_varpi = phi_dagger(p, b.K0, b.varpi);
  return b;
}

// Fieldwise hull (the constants over two pieces of a parameter box).
inline BarrierConstants<Interval> hull(const BarrierConstants<Interval>& a,
                                       const BarrierConstants<Interval>& b) {
  auto h = [](const Interval& x, const Interval& y) { return Interval::hull(x, y); };
  return {h(a.ybar, b.ybar),
          h(a.x_dagger, b.x_dagger),
          h(a.phi_lower, b.phi_lower),
          h(a.varpi, b.varpi),
          h(a.K1, b.K1),
          h(a.K0, b.K0),
          h(a.phi_varpi, b.phi_varpi)};
}

// The smooth step rho(t) = g(1 - t) / (g(1 - t) + g(t)), g(s) = exp(-1/s) for s > 0 and 0
// otherwise (MATH.md's default). On 0 < t < 1 it is 1 / (1 + exp(1/(1 - t) - 1/t)).
template <class S>
S rho_interior(const S& t) {
  return 1.0 / (1.0 + exp(1.0 / (1.0 - t) - 1.0 / t));
}
inline double rho(double t) {
  if (t <= 0) return 1.0;
  if (t >= 1) return 0.0;
  return rho_interior(t);
}
// rho'(t) = -w q' with w = rho (1 - rho), q = 1/(1 - t) - 1/t; symmetric about t = 1/2.
inline double rho_prime(double t) {
  if (t <= 0 || t >= 1) return 0.0;
  const double s = std::min(t, 1.0 - t);
  const double E = std::exp(1.0 / (1.0 - s) - 1.0 / s);
  return -(E / ((1.0 + E) * (1.0 + E))) * (1.0 / (s * s) + 1.0 / ((1.0 - s) * (1.0 - s)));
}

struct Derivs {
  Interval value, d1, d2;  // a function and its first two derivatives over a box
};

namespace barrier_detail {
// Where the tails begin: on [0, a] and [1 - a, 1] rho is enclosed by the bounds below,
// on [a, 1 - a] by jets of rho_interior.
inline constexpr double kRhoTail = 0x1p-8;

// For t in [0, s] with 0 < s <= 2^-8: E = exp(1/(1-t) - 1/t) <= e^c e^{-1/t}, c = 1/(1 - s);
// rho in [1 - E, 1]; |rho'| = w q' <= E 2/t^2; |rho''| = w |(1 - 2 rho) q'^2 - q''| <=
// E (4/t^4 + 2/t^3) <= 6 E/t^4; and e^{-1/t} t^{-m} increases on (0, 1/m), m <= 4.
// The bounds increase with s, so s is raised to 2^-60 (no underflow in s^4).
inline Derivs rho_tail(double s) {
  if (s <= 0) return {Interval(1.0), Interval(0.0), Interval(0.0)};
  const Interval S(std::max(s, 0x1p-60));
  const double E = exp(1.0 / (1.0 - S) - 1.0 / S).hi();
  const double b1 = (2.0 * Interval(E) / sqr(S)).hi();
  const double b2 = (6.0 * Interval(E) / sqr(sqr(S))).hi();
  return {Interval((1.0 - Interval(E)).lo(), 1.0), Interval(-b1, 0.0), Interval(-b2, b2)};
}
inline Derivs hull(const Derivs& a, const Derivs& b) {
  return {Interval::hull(a.value, b.value), Interval::hull(a.d1, b.d1), Interval::hull(a.d2, b.d2)};
}
}  // namespace barrier_detail

// rho, rho', rho'' over any interval t (ends may be outside [0, 1]); sound also where
// exp(-1/s) underflows: the tails use the bounds of rho_tail, t <= 0 gives (1, 0, 0),
// t >= 1 gives (0, 0, 0), and rho(1 - t) = 1 - rho(t) maps the right tail to the left.
inline Derivs rho_enclosure(const Interval& t) {
  using barrier_detail::kRhoTail;
  bool any = false;
  Derivs out;
  auto add = [&](const Derivs& d) {
    out = any ? barrier_detail::hull(out, d) : d;
    any = true;
  };
  if (t.lo() <= 0) add({Interval(1.0), Interval(0.0), Interval(0.0)});
  if (t.hi() >= 1) add({Interval(0.0), Interval(0.0), Interval(0.0)});
  const double lo = std::max(t.lo(), 0.0), hi = std::min(t.hi(), 1.0);
  if (lo < kRhoTail && hi > 0) add(barrier_detail::rho_tail(std::min(hi, kRhoTail)));
  if (hi > 1 - kRhoTail && lo < 1) {
    const Derivs l = barrier_detail::rho_tail((1.0 - Interval(std::max(lo, 1 - kRhoTail))).hi());
    add({1.0 - l.value, l.d1, -l.d2});
  }
  const double ilo = std::max(lo, kRhoTail), ihi = std::min(hi, 1 - kRhoTail);
  if (ilo <= ihi) {
    const Jet<Interval> j = rho_interior(Jet<Interval>::variable(Interval(ilo, ihi), 2));
    add({j[0], j[1], 2.0 * j[2]});
  }
  return out;
}

// E:barrierdef on the transition, as a function of t = y / varpi_dagger in (0, 1):
// Phi(t) = rho(t) (phi_dagger(varpi t) - phi_dagger(varpi)) + phi_dagger(varpi).
template <class P, class S>
S phi_transition(const Params<P>& p, const BarrierConstants<P>& b, const S& t) {
  return rho_interior(t) * (phi_dagger(p, b.K0, b.varpi * t) - b.phi_varpi) + b.phi_varpi;
}

// E:barrierdef in double (plots, simulation).
inline double phi(const Params<double>& p, const BarrierConstants<double>& b, double y) {
  if (y <= 0) return phi_dagger(p, b.K0, y);
  if (y >= b.varpi) return b.phi_varpi;
  return phi_transition(p, b, y / b.varpi);
}
// E:barrierderivatives, first line, in double.
inline double phi_prime(const Params<double>& p, const BarrierConstants<double>& b, double y) {
  const double yy = std::min(y, b.varpi);
  const double pd = phi_dagger(p, b.K0, yy);
  return rho(y / b.varpi) * f(p, pd) + rho_prime(y / b.varpi) / b.varpi * (pd - b.phi_varpi);
}

// phi, phi', phi'' on the transition 0 <= y <= varpi (E:barrierderivatives), for t = y/varpi
// in T and y in Yt (both boxes, so that for every parameter of the box and every y of the
// piece, y in Yt and y / varpi in T). phi_dagger(y) - phi_dagger(varpi) is enclosed both
// directly and by the mean value form varpi (1 - t) |f(phi_dagger(xi))|, xi in [y, varpi].
inline Derivs transition_enclosure(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                                   const Interval& T, const Interval& Yt) {
  const Derivs r = rho_enclosure(T);
  const Jet<Interval> j = phi_dagger(p, b.K0, Jet<Interval>::variable(Yt, 2));
  const Interval pd = intersect(j[0], phi_dagger(p, b.K0, Yt));  // phi_dagger over Yt
  const Interval dp = intersect(j[1], phi_dagger_prime(p, pd));
  const Interval dpp = intersect(2.0 * j[2], phi_dagger_second(p, pd));
  const Interval slope = -phi_dagger_prime(p, Interval::hull(pd, b.phi_varpi));
  const Interval diff_direct = pd - b.phi_varpi;
  const Interval q1 = intersect(diff_direct / b.varpi, (1.0 - T) * slope);
  const Interval q2 = intersect(diff_direct / sqr(b.varpi), (1.0 - T) * slope / b.varpi);
  return {r.value * intersect(diff_direct, q1 * b.varpi) + b.phi_varpi, r.value * dp + r.d1 * q1,
          r.value * dpp + 2.0 * r.d1 * dp / b.varpi + r.d2 * q2};
}

// phi, phi', phi'' (E:barrierdef, E:barrierderivatives) over a box Y, sound for every
// parameter of the box: pieces y <= 0 (phi = phi_dagger), 0 <= y <= varpi (the transition)
// and y >= varpi (phi = phi_dagger(varpi)).
inline Derivs phi_enclosure(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                            const Interval& Y) {
  bool any = false;
  Derivs out;
  auto add = [&](const Derivs& d) {
    out = any ? barrier_detail::hull(out, d) : d;
    any = true;
  };
  if (Y.lo() <= 0) {
    const Interval yl(Y.lo(), std::min(Y.hi(), 0.0));
    const Jet<Interval> j = phi_dagger(p, b.K0, Jet<Interval>::variable(yl, 2));
    // Tighter with the value from the ends of yl (phi_dagger decreases), phi_dagger' =
    // f(phi_dagger) and phi_dagger'' = f'(phi) f(phi) (E:barrierODE).
    const Interval pd = intersect(j[0], phi_dagger(p, b.K0, yl));
    add({pd, intersect(j[1], phi_dagger_prime(p, pd)),
         intersect(2.0 * j[2], phi_dagger_second(p, pd))});
  }
  if (Y.hi() >= b.varpi.lo()) add({b.phi_varpi, Interval(0.0), Interval(0.0)});
  if (Y.hi() >= 0 && Y.lo() <= b.varpi.hi()) {
    const Interval yt(std::max(Y.lo(), 0.0), std::min(Y.hi(), b.varpi.hi()));
    const Interval q = yt / b.varpi;
    const Interval T(std::max(q.lo(), 0.0), std::min(q.hi(), 1.0));
    add(transition_enclosure(p, b, T, yt));
  }
  return out;
}

// D(x, y) = phi(y) - x (after L:phiprops).
inline double D(const Params<double>& p, const BarrierConstants<double>& b, double x, double y) {
  return phi(p, b, y) - x;
}
inline Interval D(const Params<Interval>& p, const BarrierConstants<Interval>& b, const Interval& x,
                  const Interval& y) {
  return phi_enclosure(p, b, y).value - x;
}

// The drift functional (before E:digammaclaim), given phi'(y):
// digamma(x, y) = -phi'(y) [alpha (V(x/d) - v0) + (alpha + beta/x^2) y] - y.
template <class P, class S>
S digamma_from(const Params<P>& p, const S& x, const S& y, const S& phi_prime_y) {
  return -phi_prime_y * (potential_prime(p, x) + (p.alpha + p.beta / sqr(x)) * y) - y;
}
inline double digamma(const Params<double>& p, const BarrierConstants<double>& b, double x,
                      double y) {
  return digamma_from(p, x, y, phi_prime(p, b, y));
}
inline Interval digamma(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                        const Interval& x, const Interval& y) {
  return digamma_from(p, x, y, phi_enclosure(p, b, y).d1);
}

}  // namespace ovm
