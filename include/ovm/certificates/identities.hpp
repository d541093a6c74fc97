// Symbolic identities the certificates rely on, checked on a whole cover of their domain
// (issue 11, item 13): a residual R that is identically 0 is bounded, |R| <= tol, on every box
// of an adaptive cover, each box by the better of the plain and the mean-value enclosure (jets
// of the model's own templates give R and R'). A wrong formula leaves a box above tol.
#pragma once

#include <algorithm>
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

// Covers [a, b] adaptively until |R| <= tol on every box. `residual(X)` returns {an enclosure of
// R over X, an enclosure of R' over X}; each box takes the plain enclosure intersected with the
// mean-value form R(m) + R'(X)(X - m). Incomplete (with the box) after kMaxCoverBoxes boxes.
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
    const auto [value, slope] = residual(X);
    Interval enc = value;
    const Interval mv = residual(Interval(m)).first + slope * (X - Interval(m));
    if (mv.overlaps(enc)) enc = intersect(enc, mv);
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
