// The paper's model, written once as templates: P is the parameter scalar (double or
// Interval), S the state scalar (double, Interval, or a Taylor jet over Interval).
#pragma once

#include <array>
#include <type_traits>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/params.hpp"

namespace ovm {

// E:function_V: V(u) = tanh(u - 2) - tanh(-2).
template <class P, class S>
S V(const Params<P>& p, const S& u) {
  return tanh(u - 2.0) + p.tanh2;
}

// Inverse of V on (0, 1 + tanh 2): V^-1(v) = 2 + atanh(v - tanh 2). With 2 = atanh(tanh 2)
// and the addition theorem of atanh this is also atanh(v / (1 + tanh 2 (v - tanh 2))), which
// has no cancellation for small v (x_inf and x_dagger for v0 near 0); over intervals both
// forms are enclosures, and their intersection is used where the second is defined.
template <class P, class S>
S V_inv(const Params<P>& p, const S& v) {
  const S shifted = atanh(v - p.tanh2) + 2.0;
  if constexpr (std::is_same_v<S, Interval>) {
    const Interval ratio = v / (1.0 + p.tanh2 * (v - p.tanh2));
    if (!(ratio.lo() > -1 && ratio.hi() < 1)) return shifted;  // too wide a box for atanh
    return intersect(shifted, atanh(ratio));
  } else {
    return shifted;
  }
}

// E:equil: the equilibrium gap x_inf = d V^-1(v0).
template <class P>
P x_inf(const Params<P>& p) {
  return p.d * V_inv(p, p.v0);
}

// The potential P(x) = alpha int_{x_inf}^x (V(s/d) - v0) ds, by the paper's explicit formula
// (after E:main_deterministic) rewritten with 1 - tanh^2(z) = 1/cosh^2(z):
//   P(x) = alpha d [log cosh(2 - x/d) - log cosh(2 - x_inf/d)] + alpha (tanh 2 - v0)(x - x_inf).
// The terms of P that do not depend on x, x_inf and log cosh(2 - x_inf/d), computed once for
// loops that evaluate P at many x (each costs elementary functions).
template <class P>
struct PotentialConstants {
  P xi, log_cosh_xi;
};
template <class P>
PotentialConstants<P> potential_constants(const Params<P>& p) {
  const P xi = x_inf(p);
  return {xi, log_cosh(2.0 - xi / p.d)};
}
template <class P, class S>
S potential(const Params<P>& p, const S& x, const PotentialConstants<P>& k) {
  return p.alpha * p.d * (log_cosh(2.0 - x / p.d) - k.log_cosh_xi) +
         p.alpha * (p.tanh2 - p.v0) * (x - k.xi);
}
template <class P, class S>
S potential(const Params<P>& p, const S& x) {
  return potential(p, x, potential_constants(p));
}

// P'(x) = alpha (V(x/d) - v0).
template <class P, class S>
S potential_prime(const Params<P>& p, const S& x) {
  return p.alpha * (V(p, x / p.d) - p.v0);
}

// P over an interval x for every parameter of a box: the explicit formula, intersected with
// the Taylor form about x_inf, where P = P' = 0 (R:Pstructure): P(x) = (x - x_inf)^2/2 P''(xi)
// for some xi between x and x_inf, P'' from an order-1 jet of P'. The Taylor form is >= 0
// and narrow near x_inf, where the formula's two log cosh terms cancel.
inline Interval potential_tight(const Params<Interval>& p, const Interval& x) {
  const Interval xi = x_inf(p);
  const Interval curvature =
      potential_prime(p, Jet<Interval>::variable(Interval::hull(x, xi), 1))[1];
  const Interval taylor = sqr(x - xi) / 2.0 * curvature;
  return intersect(potential(p, x), taylor);
}

// H(x, y) = y^2/2 + P(x) (before E:main_deterministic).
template <class P, class S>
S H(const Params<P>& p, const S& x, const S& y, const PotentialConstants<P>& k) {
  return sqr(y) / 2.0 + potential(p, x, k);
}
template <class P, class S>
S H(const Params<P>& p, const S& x, const S& y) {
  return H(p, x, y, potential_constants(p));
}

// E:B_dynamic: the drift on the state space x > 0.
template <class P, class S>
std::array<S, 2> B(const Params<P>& p, const S& x, const S& y) {
  return {y, -p.alpha * (V(p, x / p.d) - p.v0 + y) - p.beta * y / sqr(x)};
}

// Section 3: c_delta(y) = clamp(y, -1/delta, 1/delta) and the regularised drift B^(delta).
template <class S>
S c_delta(const S& y, double delta) {
  return min(max(y, S(-1.0 / delta)), S(1.0 / delta));
}
template <class P, class S>
std::array<S, 2> B_delta(const Params<P>& p, const S& x, const S& y, double delta) {
  return {y, -p.alpha * (V(p, x / p.d) - p.v0 + y) -
                 p.beta * c_delta(y, delta) / max(sqr(x), S(delta * delta))};
}

// E:frhsdef: f(y) = -y^2 / (alpha y^2 + beta), the right-hand side of E:barrierODE.
template <class P, class S>
S f(const Params<P>& p, const S& y) {
  const S y2 = sqr(y);
  return -y2 / (p.alpha * y2 + p.beta);
}

// f'(y) = -2 beta y / (alpha y^2 + beta)^2, the first expression of E:fprimebound.
template <class P, class S>
S f_prime(const Params<P>& p, const S& y) {
  return -2.0 * p.beta * y / sqr(p.alpha * sqr(y) + p.beta);
}

// The largest value of a scalar (for choosing between equal forms of a formula).
inline double sup_of(double x) {
  return x;
}
inline double sup_of(const Interval& x) {
  return x.hi();
}
template <class T, int N>
double sup_of(const Jet<T, N>& x) {
  return sup_of(x[0]);
}

// MATH.md, structural identity: the positive root r of alpha r - beta/r = w, i.e.
// r = (w + sqrt(w^2 + 4 alpha beta)) / (2 alpha) = 2 beta / (sqrt(w^2 + 4 alpha beta) - w).
// The barrier phi_dagger and the pathwise floor r(m) are such roots. The two forms are equal;
// the one without cancellation is used (the choice never affects soundness): the second where
// w <= 0 throughout (there r - w >= r > 0), the first otherwise (it divides by 2 alpha > 0, so
// it is defined however wide w is).
// Over an interval w the root is enclosed from the ends of w, since it increases with w
// (dr/dw = 1/(alpha + beta/r^2) > 0): no dependency, however wide w is.
template <class P, class S>
S level_root(const Params<P>& p, const S& w) {
  if constexpr (std::is_same_v<S, Interval>) {
    if (!w.is_point()) {
      return Interval(level_root(p, Interval(w.lo())).lo(), level_root(p, Interval(w.hi())).hi());
    }
  }
  const S r = sqrt(sqr(w) + 4.0 * p.alpha * p.beta);
  if (sup_of(w) <= 0) return 2.0 * p.beta / (r - w);
  return (w + r) / (2.0 * p.alpha);
}

// E:hcircdef: h0 = H(x0, y0); over intervals with the tight enclosure of P, so that h0 >= 0
// (and ybar is defined) however wide the parameter box.
template <class P>
P h0(const Params<P>& p) {
  if constexpr (std::is_same_v<P, Interval>) {
    return sqr(p.y0) / 2.0 + potential_tight(p, p.x0);
  } else {
    return H(p, p.x0, p.y0);
  }
}

// After E:hcircdef: ybar = sqrt(2 (h0 + 1)).
template <class P>
P ybar(const Params<P>& p) {
  return sqrt(2.0 * (h0(p) + 1.0));
}

// E:xdaggerdef: x_dagger = min{x0, d V^-1(v0/2)}.
template <class P>
P x_dagger(const Params<P>& p) {
  return min(p.x0, p.d * V_inv(p, p.v0 / 2.0));
}

// E:uphidef: phi_lower = (1/x_dagger + 2 ybar/beta)^-1.
template <class P>
P phi_lower(const Params<P>& p) {
  return 1.0 / (1.0 / x_dagger(p) + 2.0 * ybar(p) / p.beta);
}

// E:varpidef: varpi_dagger = (alpha v0/2) / (alpha + 4 beta/phi_lower^2).
template <class P>
P varpi_dagger(const Params<P>& p) {
  return (p.alpha * p.v0 / 2.0) / (p.alpha + 4.0 * p.beta / sqr(phi_lower(p)));
}

// E:bardeltadef: delta_bar = min{1/(2 ybar), phi_lower/4}.
template <class P>
P delta_bar(const Params<P>& p) {
  return min(1.0 / (2.0 * ybar(p)), phi_lower(p) / 4.0);
}

// E:fprimebound: the paper's bound 1/sqrt(alpha beta) + (alpha/8) sqrt(27/(alpha^3 beta)).
template <class P>
P fprime_bound_paper(const Params<P>& p) {
  return 1.0 / sqrt(p.alpha * p.beta) +
         (p.alpha / 8.0) * sqrt(27.0 / (p.alpha * p.alpha * p.alpha * p.beta));
}

}  // namespace ovm
