#include "ovm/certificates/identities.hpp"

#include <cmath>
#include <vector>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/model/model.hpp"

namespace ovm {

namespace {

Claim cover_claim(Claim cl, const CoverResult& r, const std::string& domain) {
  cl.verdict = r.complete ? Verdict::proved : Verdict::inconclusive;
  cl.statement +=
      " (|residual| <= " + fmt_short(r.tol) + " on every box of a cover of " + domain + ")";
  cl.margin = Interval(0.0, r.worst);
  cl.details = {{"boxes", r.boxes}, {"max_abs_residual", r.worst}, {"tolerance", r.tol}};
  if (!r.complete) {
    cl.witness = {{"undecided_box", {r.undecided_lo, r.undecided_hi}}};
    cl.method += "; the cover stopped at a box whose residual bound stayed above the tolerance";
  }
  return cl;
}

}  // namespace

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
    using J = Jet<Interval>;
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
      using J = Jet<Interval>;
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
