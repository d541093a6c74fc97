// The deterministic flow of the paper's Section 3, written once as templates (like model.hpp):
// the energy dissipation of P:decreasing, the structural identity's coordinates (x, U), the
// parametrisation varphi of the boundary region with its reference curve R, and the Lyapunov
// function W of the certified capture set.
#pragma once

#include <array>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/model.hpp"

namespace ovm {

// E:energyLevel: dH/dt = -(alpha + beta/x^2) y^2 along the flow.
template <class P, class S>
S dH_dt(const Params<P>& p, const S& x, const S& y) {
  return -(p.alpha + p.beta / sqr(x)) * sqr(y);
}

// MATH.md, structural identity: U = y + alpha x - beta/x, with dU/dt = -alpha (V(x/d) - v0)
// and dx/dt = U - alpha x + beta/x.
template <class P, class S>
S U_of(const Params<P>& p, const S& x, const S& y) {
  return y + p.alpha * x - p.beta / x;
}
template <class P, class S>
S y_of_U(const Params<P>& p, const S& x, const S& U) {
  return U - p.alpha * x + p.beta / x;
}
// E:B_dynamic in the coordinates (x, U).
template <class P, class S>
std::array<S, 2> B_xU(const Params<P>& p, const S& x, const S& U) {
  return {y_of_U(p, x, U), -potential_prime(p, x)};
}

// The y-nullcline of E:B_dynamic: dy/dt = -P'(x) - (alpha + beta/x^2) y vanishes at
// y = n(x) = -P'(x) / (alpha + beta/x^2); near collision the flow relaxes onto it at the rate
// alpha + beta/x^2 (the stiffness) and then creeps along it.
template <class P, class S>
S y_nullcline(const Params<P>& p, const S& x) {
  return -potential_prime(p, x) / (p.alpha + p.beta / sqr(x));
}

// The pathwise floor: min_t x_t >= min{x0, r(m)} with m = sup_t (-U_t) and r(m) the positive
// root of alpha r - beta/r = -m.
template <class P, class S>
S pathwise_floor_root(const Params<P>& p, const S& m) {
  return level_root(p, S(-m));
}

// E:phi_dynamic_deterministic: varphi' = ff(y, Phi) = -y / (P'(Phi) + (alpha + beta/Phi^2) y).
template <class P, class S>
S varphi_rhs(const Params<P>& p, const S& y, const S& Phi) {
  return -y / (potential_prime(p, Phi) + (p.alpha + p.beta / sqr(Phi)) * y);
}

// The proof of L:collision_avoid: R(y) = ((x_-/2)^-1 + (y - y_check)/beta)^-1 and
// xi'(y) = R'/R^2 - varphi'/varphi^2 = -1/beta - ff(y, varphi)/varphi^2 where varphi < R.
template <class P, class S>
S reference_curve(const Params<P>& p, const P& x_minus_half, const P& y_check, const S& y) {
  return 1.0 / (1.0 / x_minus_half + (y - y_check) / p.beta);
}
template <class P, class S>
S xi_prime(const Params<P>& p, const S& y, const S& Phi) {
  return -1.0 / p.beta - varphi_rhs(p, y, Phi) / sqr(Phi);
}

// The same xi' over one denominator: -Phi^2 (P'(Phi) + alpha y) / (beta (Phi^2 P'(Phi) +
// (alpha Phi^2 + beta) y)); for y < 0 and Phi < x_inf both brackets are negative, so xi' < 0.
template <class P, class S>
S xi_prime_factored(const Params<P>& p, const S& y, const S& Phi) {
  const S dP = potential_prime(p, Phi);
  const S Phi2 = sqr(Phi);
  return -Phi2 * (dP + p.alpha * y) / (p.beta * (Phi2 * dP + (p.alpha * Phi2 + p.beta) * y));
}

// E:xminusdef: x_- = min{x0, x_inf}.
template <class P>
P x_minus(const Params<P>& p) {
  return min(p.x0, x_inf(p));
}

// The Lyapunov function of the capture set: W = H + kappa (x - x_inf) y. With u = x - x_inf,
// dW/dt = -[kappa g u^2 + kappa b u y + (b - kappa) y^2], b = alpha + beta/x^2 and
// g = P'(x)/u = P''(xi) for some xi between x and x_inf (mean value theorem).
template <class P, class S>
S lyapunov_W(const Params<P>& p, double kappa, const S& x, const S& y) {
  return H(p, x, y) + kappa * (x - x_inf(p)) * y;
}
// min over y of W(x, y) = P(x) - kappa^2 (x - x_inf)^2 / 2 (at y = -kappa (x - x_inf)).
template <class P, class S>
S lyapunov_W_min_over_y(const Params<P>& p, double kappa, const S& x) {
  return potential(p, x) - (kappa * kappa / 2.0) * sqr(x - x_inf(p));
}

// P''(x) = alpha V'(x/d)/d over X, from an order-1 jet of the model's P'.
inline Interval potential_second(const Params<Interval>& p, const Interval& X) {
  return potential_prime(p, Jet<Interval>::variable(X, 1))[1];
}

}  // namespace ovm
