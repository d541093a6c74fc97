// Symbolic identities the certificates rely on, checked on a whole cover of their domain
// (issue 11, item 13): a residual R that is identically 0 is bounded, |R| <= tol, on every box
// of an adaptive cover, each box by the better of the plain enclosure and a second-order Taylor
// form (jets of the model's own templates give R, R' and R''). A wrong formula leaves a box
// above tol.
#pragma once

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/model/params.hpp"

namespace ovm {

inline constexpr long kMaxCoverBoxes = 400000;

struct CoverResult {
  long boxes = 0;    // boxes accepted
  double worst = 0;  // max |R| bound over the accepted boxes
  bool complete = false;
  double tol = 0;                             // the bound every accepted box meets
  double undecided_lo = 0, undecided_hi = 0;  // the first box that stayed above tol
};

// The derivatives {R, R', R''} of a residual, each enclosed over the same argument.
using ResidualDerivs = std::array<Interval, 3>;

// Covers [a, b] adaptively until |R| <= tol on every box. `residual(X)` returns enclosures of
// {R, R', R''} over X. Each box takes the plain enclosure R(X) intersected with the second-order
// Taylor form R(m) + R'(m)(X - m) + R''(X)(X - m)^2/2 about its centre m: for an identity the
// three terms are rounding, rounding times |X| and O(|X|^3) (the dependency width of R''), so
// the boxes needed grow like tol^(-1/3) instead of the mean-value form's tol^(-1/2). Incomplete
// (with the box) after kMaxCoverBoxes boxes.
template <class F>
CoverResult cover_residual(F residual, double a, double b, double tol) {
  CoverResult r;
  r.tol = tol;
  std::vector<std::pair<double, double>> todo = {{a, b}};
  long evaluated = 0;
  while (!todo.empty()) {
    const auto [lo, hi] = todo.back();
    todo.pop_back();
    const Interval X(lo, hi);
    const double m = lo + (hi - lo) / 2;
    const ResidualDerivs over = residual(X);
    const ResidualDerivs at = residual(Interval(m));
    const Interval h = X - Interval(m);
    Interval enc = over[0];
    const Interval taylor = at[0] + at[1] * h + over[2] * sqr(h) / 2.0;
    if (taylor.overlaps(enc)) enc = intersect(enc, taylor);
    ++evaluated;
    if (enc.mag() <= tol) {
      ++r.boxes;
      r.worst = std::max(r.worst, enc.mag());
      continue;
    }
    if (evaluated >= kMaxCoverBoxes || !(m > lo && m < hi)) {
      r.undecided_lo = lo;
      r.undecided_hi = hi;
      return r;
    }
    todo.push_back({lo, m});
    todo.push_back({m, hi});
  }
  r.complete = true;
  return r;
}

// The derivative of the explicit formula of P is alpha (V(x/d) - v0) on [0, x_hi] (which
// covers (0, xbar]; the formula is analytic on all of R, so no tail is needed).
Claim claim_potential_derivative(const Params<Interval>& p, double x_hi);
// The closed form of phi_dagger solves E:stochasticbarrier's ODE on [-ybar, ybar].
Claim claim_barrier_closed_form(const Params<Interval>& p);

}  // namespace ovm
