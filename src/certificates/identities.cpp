#include "ovm/certificates/identities.hpp"

#include <cmath>
#include <vector>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/arithmetic/jet2.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/parallel.hpp"

namespace ovm {

namespace {

Claim cover_claim(Claim cl, const CoverResult& r, const std::string& domain) {
  cl.verdict = r.complete ? Verdict::proved : Verdict::inconclusive;
  cl.statement +=
      " (|residual| <= " + fmt_upper(r.tol, 6) + " on every box of a cover of " + domain + ")";
  cl.margin = Interval(0.0, r.worst);
  cl.details = {{"boxes", r.boxes}, {"max_abs_residual", r.worst}, {"tolerance", r.tol}};
  if (!r.complete) {
    cl.witness = {{"undecided_box", {r.undecided_lo, r.undecided_hi}}};
    cl.method += "; the cover stopped at a box whose residual bound stayed above the tolerance";
  }
  return cl;
}

Claim cover_claim_2d(Claim cl, const CoverResult2d& r, const std::string& domain) {
  cl.verdict = r.complete ? Verdict::proved : Verdict::inconclusive;
  cl.statement += " (|scaled residual| <= " + fmt_upper(r.tol, 6) +
                  ", i.e. 1e-9 (alpha xbar^2 + beta) max(ybar, 1)^2, on every box of a cover of " +
                  domain + ")";
  cl.margin = Interval(0.0, r.worst);
  cl.details = {{"boxes", r.boxes}, {"max_abs_residual", r.worst}, {"tolerance", r.tol}};
  if (!r.complete) {
    cl.witness = {
        {"undecided_box",
         {{r.undecided_x.lo(), r.undecided_x.hi()}, {r.undecided_y.lo(), r.undecided_y.hi()}}}};
    cl.method += "; the cover stopped at a box whose residual bound stayed above the tolerance";
  }
  return cl;
}

using J2 = CoverJet2;

// Taylor orders of the 2-D covers: the residuals are polynomials of degree <= 2 in y, so the
// y remainder of order 3 is 0 (computed, not assumed) and y needs no splitting; order 10 in x.
constexpr int kOrderX = kCover2dOrderX, kOrderY = kCover2dOrderY;
static_assert(kOrderX == 10 && kOrderY == 3, "the claims' methods name these orders");

// The variables x and y as the covers' jets.
J2 var_x(const Interval& x0, int nx, int ny) {
  return jet2_x<Interval, kOrderX + 1, kOrderY + 1>(x0, nx, ny);
}
J2 var_y(const Interval& y0, int nx, int ny) {
  return jet2_y<Interval, kOrderX + 1, kOrderY + 1>(y0, nx, ny);
}
// The tolerance, relative to the size (alpha x^2 + beta) y^2 of the scaled terms that cancel.
constexpr double kRelTol2d = 1e-9;
// The covers in x start at x_hi 2^-20: boxes are needed per octave of x only (the residual
// is scaled by a power of x), and (0, x_hi 2^-20) is the argued tail (README).
constexpr double kTail = 0x1p-20;

// The domain as text, and whether the bounds are usable.
// Printed inward (the lower end up, the upper ends down), so that the printed domain lies in
// the covered one.
std::string domain_2d(double x_hi, double y_hi) {
  return "[" + fmt_upper(x_hi * kTail, 6) + ", " + fmt_lower(x_hi, 6) + "] x [-" +
         fmt_lower(y_hi, 6) + ", " + fmt_lower(y_hi, 6) + "]";
}

template <class Cover>
Claim guarded_2d(const Params<Interval>& p, Claim cl, double x_hi, double y_hi, Cover cover) {
  if (!std::isfinite(x_hi) || !std::isfinite(y_hi) || !(x_hi > 0)) {
    cl.details = {{"why", "xbar or ybar is not enclosed, so the domain is unknown"}};
    return cl;  // inconclusive
  }
  try {
    const double y1 = std::max(y_hi, 1.0);
    const double tol = (kRelTol2d * (p.alpha * (x_hi * x_hi) + p.beta) * (y1 * y1)).hi();
    return cover_claim_2d(cl, cover(Interval(x_hi * kTail, x_hi), Interval(-y_hi, y_hi), tol),
                          domain_2d(x_hi, y_hi));
  } catch (const DomainError& e) {
    cl.verdict = Verdict::inconclusive;
    cl.details = {{"why", e.what()}};
    return cl;
  }
}

}  // namespace

CoverResult2d energy_level_cover(const Params<Interval>& p, const Interval& X, const Interval& Y,
                                 const Formula2& dissipation, double tol) {
  auto jet = [&](const Interval& X1, const Interval& Y1, int nx, int ny) {
    const J2 h = H(p, var_x(X1, nx + 1, ny + 1), var_y(Y1, nx + 1, ny + 1));
    const J2 x = var_x(X1, nx, ny), y = var_y(Y1, nx, ny);
    const auto b = B(p, x, y);
    return sqr(x) * (d_dx(h, nx, ny) * b[0] + d_dy(h, nx, ny) * b[1] - dissipation(x, y));
  };
  return cover_bound_2d(
      [&](const Interval& X1, const Interval& Y1) {
        return taylor_form_2d(jet, X1, Y1, kOrderX, kOrderY);
      },
      X, Y, tol);
}

Claim claim_energy_level(const Params<Interval>& p, double x_hi, double y_hi) {
  Claim cl;
  cl.id = "E:energyLevel/field";
  cl.statement =
      "dH/dt = grad H . B = -(alpha + beta/x^2) y^2 (E:energyLevel) for every (x, y) of (0, "
      "xbar] x [-ybar, ybar], checked as x^2 (grad H . B + (alpha + beta/x^2) y^2)";
  cl.method =
      "adaptive cover; on each box the bivariate Taylor form (orders 10 in x, 3 in y) of the "
      "residual from jets of jets: grad H from the model's H (the explicit P), B and dH_dt the "
      "model's; the residual is a polynomial of degree 2 in y, whose computed y remainder is 0; "
      "x < xbar 2^-20 is argued: the residual is y (P_formula' - P') + y^2 (-(alpha + beta/x^2) + "
      "(alpha + beta/x^2)), the first term bounded by P:explicitformula/derivative";
  return guarded_2d(p, cl, x_hi, y_hi, [&](const Interval& X, const Interval& Y, double tol) {
    return energy_level_cover(
        p, X, Y, [&](const J2& x, const J2& y) { return dH_dt(p, x, y); }, tol);
  });
}

CoverResult2d structural_cover(const Params<Interval>& p, const Interval& X, const Interval& Y,
                               const Formula2& drift, double tol) {
  auto jet_U = [&](const Interval& X1, const Interval& Y1, int nx, int ny) {
    const J2 u = U_of(p, var_x(X1, nx + 1, ny + 1), var_y(Y1, nx + 1, ny + 1));
    const J2 x = var_x(X1, nx, ny), y = var_y(Y1, nx, ny);
    const auto b = B(p, x, y);
    return sqr(x) * (d_dx(u, nx, ny) * b[0] + d_dy(u, nx, ny) * b[1] - drift(x, y));
  };
  auto jet_x = [&](const Interval& X1, const Interval& Y1, int nx, int ny) {
    const J2 x = var_x(X1, nx, ny), y = var_y(Y1, nx, ny);
    return x * (B_xU(p, x, U_of(p, x, y))[0] - B(p, x, y)[0]);
  };
  return cover_bound_2d(
      [&](const Interval& X1, const Interval& Y1) {
        const Bound2d a = taylor_form_2d(jet_U, X1, Y1, kOrderX, kOrderY);
        const Bound2d b = taylor_form_2d(jet_x, X1, Y1, kOrderX, kOrderY);
        const bool first = a.value.mag() >= b.value.mag();
        return Bound2d{Interval::hull(a.value, b.value), first ? a.split_x : b.split_x};
      },
      X, Y, tol);
}

Claim claim_structural_identity(const Params<Interval>& p, double x_hi, double y_hi) {
  Claim cl;
  cl.id = "structural-identity/field";
  cl.statement =
      "for U = y + alpha x - beta/x, dU/dt = grad U . B = -alpha (V(x/d) - v0) and dx/dt = U - "
      "alpha x + beta/x (MATH.md, the (x, U) field B_xU) for every (x, y) of (0, xbar] x [-ybar, "
      "ybar], checked as x^2 (grad U . B + P'(x)) and x (B_xU_1(x, U) - y)";
  cl.method =
      "adaptive cover; on each box the bivariate Taylor forms (orders 10 in x, 3 in y) of both "
      "residuals from jets of jets of the model's U_of, B, B_xU and potential_prime; the "
      "residuals are affine in y (computed y remainder 0); x < xbar 2^-20 is argued: the "
      "residuals are y (-beta/x^2 + beta/x^2) and (beta/x - beta/x) there";
  return guarded_2d(p, cl, x_hi, y_hi, [&](const Interval& X, const Interval& Y, double tol) {
    return structural_cover(
        p, X, Y, [&](const J2& x, const J2& y) { return B_xU(p, x, U_of(p, x, y))[1]; }, tol);
  });
}

BarrierFormula barrier_derivative_formula(int k) {
  if (k == 1) {
    return [](const BarrierTerms& b) {
      return b.rho * b.pd1 + b.drho * (b.pd - b.phi_varpi) / b.varpi;
    };
  }
  return [](const BarrierTerms& b) {
    return b.rho * b.pd2 + 2.0 * b.drho * b.pd1 / b.varpi +
           b.d2rho * (b.pd - b.phi_varpi) / sqr(b.varpi);
  };
}

CoverResult barrier_derivatives_cover(const Params<Interval>& p, int k,
                                      const BarrierFormula& formula) {
  using J = BarrierJet;
  const BarrierConstants<Interval> bc = barrier_constants(p);
  const Interval scale = k == 1 ? bc.varpi : sqr(bc.varpi);
  constexpr int kOrder = kBarrierCoverOrder;
  auto jet = [&](const Interval& T, int n) {
    const J t2 = J::variable(T, n + 2), t = J::variable(T, n);
    const J r2 = rho_interior(t2);
    BarrierTerms b;
    b.rho = truncated(r2, n);
    b.drho = truncated(derivative(r2), n);
    b.d2rho = truncated(derivative(derivative(r2)), n);
    b.pd = phi_dagger(p, bc.K0, bc.varpi * t);
    b.pd1 = phi_dagger_prime(p, b.pd);
    b.pd2 = phi_dagger_second(p, b.pd);
    b.varpi = bc.varpi;
    b.phi_varpi = bc.phi_varpi;
    J phi_k = derivative(phi_transition(p, bc, t2));
    if (k == 2) phi_k = derivative(phi_k);
    return truncated(phi_k, n) - scale * formula(b);
  };
  const double s = barrier_detail::kRhoTail;
  return cover_bound([&](const Interval& T) { return taylor_form(jet, T, kOrder); }, s, 1.0 - s,
                     (1e-9 * bc.x_dagger).hi());
}

Claim claim_barrier_derivatives(const Params<Interval>& p) {
  Claim cl;
  cl.id = "E:barrierderivatives/product-rule";
  cl.statement =
      "both lines of E:barrierderivatives (phi' and phi'' of the flattened barrier by the "
      "product rule, with phi_dagger' = f(phi_dagger), phi_dagger'' = f'(phi) f(phi)) agree with "
      "the derivatives of phi on the transition t = y/varpi_dagger in [2^-8, 1 - 2^-8], checked "
      "as varpi^k (phi^(k) - formula)";
  cl.method =
      "adaptive cover of t in [2^-8, 1 - 2^-8] (where the certificate's rho_enclosure uses jets "
      "of rho); on each box the Taylor form of order 6 of the residual from jets of the model's "
      "phi_transition, rho_interior, phi_dagger, phi_dagger_prime and phi_dagger_second; on the "
      "tails t < 2^-8 and t > 1 - 2^-8 the certificate bounds rho, rho', rho'' by rho_tail and "
      "the formula is the product rule, argued";
  try {
    CoverResult r[2];  // both lines side by side (parallel.hpp: the first error by line)
    parallel_for(2, 0, [&](int k) {
      r[k] = barrier_derivatives_cover(p, k + 1, barrier_derivative_formula(k + 1));
    });
    const CoverResult &r1 = r[0], &r2 = r[1];
    Claim c = cover_claim(cl, r1.complete ? r2 : r1, "t in [2^-8, 1 - 2^-8]");
    c.details["boxes"] = r1.boxes + r2.boxes;
    c.details["max_abs_residual"] = std::max(r1.worst, r2.worst);
    c.margin = Interval(0.0, std::max(r1.worst, r2.worst));
    return c;
  } catch (const DomainError& e) {
    cl.verdict = Verdict::inconclusive;
    cl.details = {{"why", e.what()}};
    return cl;
  }
}

Claim claim_potential_derivative(const Params<Interval>& p, double x_hi) {
  Claim cl;
  cl.id = "P:explicitformula/derivative";
  // What interval computation proves is a bound on the residual; that it is exactly 0 is the
  // symbolic argument (differentiating the log-cosh formula), which this check corroborates.
  cl.statement =
      "d/dx of the explicit formula of P agrees with alpha (V(x/d) - v0) on (0, xbar] up to the "
      "tolerance";
  cl.method =
      "adaptive cover of [0, " + fmt_short(x_hi) +
      "] by interval boxes; on each, the residual d/dx P_formula - P' and its derivative from "
      "jets (order 3 of the model's potential, order 2 of potential_prime), plain and "
      "second-order Taylor enclosures intersected";
  auto residual = [&](const Interval& X) {
    using J = Jet<Interval, 3>;
    const J P3 = potential(p, J::variable(X, 3));
    const J Q2 = potential_prime(p, J::variable(X, 2));
    return ResidualDerivs{P3[1] - Q2[0], 2.0 * P3[2] - Q2[1], 6.0 * P3[3] - 2.0 * Q2[2]};
  };
  if (!std::isfinite(x_hi)) {
    cl.details = {{"why", "xbar is not enclosed, so the domain (0, xbar] is unknown"}};
    return cl;  // inconclusive
  }
  try {
    return cover_claim(cl, cover_residual(residual, 0.0, x_hi, 1e-6), "[0, xbar]");
  } catch (const DomainError& e) {
    cl.verdict = Verdict::inconclusive;
    cl.details = {{"why", e.what()}};
    return cl;
  }
}

Claim claim_barrier_closed_form(const Params<Interval>& p) {
  Claim cl;
  cl.id = "E:stochasticbarrier/closed-form";
  cl.statement =
      "phi(y) = ((K0 - y) + sqrt((K0 - y)^2 + 4 alpha beta))/(2 alpha) satisfies phi' = "
      "-phi^2/(alpha phi^2 + beta) on [-ybar, ybar] up to the tolerance (exactly, by the "
      "algebra of alpha phi^2 - (K0 - y) phi - beta = 0)";
  cl.method =
      "adaptive cover of [-ybar, ybar] by interval boxes; on each, the residual phi' - f(phi) "
      "and its two derivatives from jets of the model's phi_dagger and f, plain and "
      "second-order Taylor enclosures intersected (phi(-ybar) = x_dagger holds by the choice of "
      "K0)";
  try {
    const BarrierConstants<Interval> b = barrier_constants(p);
    auto residual = [&](const Interval& Y) {
      using J = Jet<Interval, 3>;
      const J phi3 = phi_dagger(p, b.K0, J::variable(Y, 3));
      const J F2 = f(p, phi_dagger(p, b.K0, J::variable(Y, 2)));
      return ResidualDerivs{phi3[1] - F2[0], 2.0 * phi3[2] - F2[1], 6.0 * phi3[3] - 2.0 * F2[2]};
    };
    return cover_claim(cl, cover_residual(residual, -b.ybar.hi(), b.ybar.hi(), 1e-9),
                       "[-ybar, ybar]");
  } catch (const DomainError& e) {
    cl.verdict = Verdict::inconclusive;
    cl.details = {{"why", e.what()}};
    return cl;
  }
}

}  // namespace ovm
