// Symbolic identities the certificates rely on, checked on a whole cover of their domain
// (issue 11, item 13): a residual R that is identically 0 is bounded, |R| <= tol, on every box
// of an adaptive cover, each box by the better of the plain enclosure and a second-order Taylor
// form (jets of the model's own templates give R, R' and R''). A wrong formula leaves a box
// above tol.
#pragma once

#include <algorithm>
#include <array>
#include <functional>
#include <utility>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet2.hpp"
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

// Covers [a, b] adaptively until |R| <= tol on every box: `bound(X)` encloses R over X.
// Incomplete (with the box) after kMaxCoverBoxes boxes.
template <class F>
CoverResult cover_bound(F bound, double a, double b, double tol) {
  CoverResult r;
  r.tol = tol;
  std::vector<std::pair<double, double>> todo = {{a, b}};
  long evaluated = 0;
  while (!todo.empty()) {
    const auto [lo, hi] = todo.back();
    todo.pop_back();
    const double m = lo + (hi - lo) / 2;
    const Interval enc = bound(Interval(lo, hi));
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

// The cover with the second-order Taylor form: `residual(X)` returns enclosures of {R, R', R''}
// over X. Each box takes the plain enclosure R(X) intersected with R(m) + R'(m)(X - m) +
// R''(X)(X - m)^2/2 about its centre m: for an identity the three terms are rounding, rounding
// times |X| and O(|X|^3) (the dependency width of R''), so the boxes needed grow like
// tol^(-1/3) instead of the mean-value form's tol^(-1/2).
template <class F>
CoverResult cover_residual(F residual, double a, double b, double tol) {
  return cover_bound(
      [&](const Interval& X) {
        const double m = X.lo() + (X.hi() - X.lo()) / 2;
        const ResidualDerivs over = residual(X);
        const ResidualDerivs at = residual(Interval(m));
        const Interval h = X - Interval(m);
        Interval enc = over[0];
        const Interval taylor = at[0] + at[1] * h + over[2] * sqr(h) / 2.0;
        if (taylor.overlaps(enc)) enc = intersect(enc, taylor);
        return enc;
      },
      a, b, tol);
}

// The Taylor form of order n about the midpoint m of X: `jet(T, n)` returns the jet of R of
// order n about T (a point or X); R(x) in sum_{k<n} c_k(m) (x - m)^k + c_n(X) (x - m)^n
// (Lagrange remainder), intersected with the plain enclosure c_0(X).
template <class F>
Interval taylor_form(F jet, const Interval& X, int n) {
  const Interval m(X.lo() + (X.hi() - X.lo()) / 2);
  const Interval dx = X - m;
  const auto c = jet(m, n), r = jet(X, n);
  Interval sum = r[n], power(1.0);
  for (int k = 1; k <= n; ++k) sum = sum * dx;
  for (int k = 0; k < n; ++k) {
    sum = sum + c[k] * power;
    power = power * dx;
  }
  return sum.overlaps(r[0]) ? intersect(sum, r[0]) : sum;
}

// A 2-D box's enclosure of R and the side whose part of the enclosure is larger.
struct Bound2d {
  Interval value;
  bool split_x = true;
};

// The bivariate Taylor form of orders (nx, ny) about the centre (mx, my) of X x Y, from
// `jet(X', Y', nx, ny)`, the bivariate jet of R about (X', Y') (jet2.hpp): by Taylor's theorem
// in y, then in x for each coefficient,
//   R = sum_{j<ny} [sum_{i<nx} c_ij(mx, my) dx^i + c_{nx j}(X, my) dx^nx] dy^j + c_{0 ny}(X, Y)
//   dy^ny,
// intersected with the plain enclosure c_00(X, Y). Split x when the x remainder is larger.
template <class F>
Bound2d taylor_form_2d(F jet, const Interval& X, const Interval& Y, int nx, int ny) {
  const Interval mx(X.lo() + (X.hi() - X.lo()) / 2), my(Y.lo() + (Y.hi() - Y.lo()) / 2);
  const Interval dx = X - mx, dy = Y - my;
  const auto c = jet(mx, my, nx, ny), rx = jet(X, my, nx, ny), r = jet(X, Y, 0, ny);
  Interval dxn(1.0), dyn(1.0);
  for (int i = 0; i < nx; ++i) dxn = dxn * dx;
  for (int j = 0; j < ny; ++j) dyn = dyn * dy;
  Interval sum = r[0][ny] * dyn, x_rem(0.0), dyj(1.0);
  const Interval y_rem = sum;
  for (int j = 0; j < ny; ++j) {
    Interval g = rx[nx][j] * dxn, dxi(1.0);
    x_rem = x_rem + g * dyj;
    for (int i = 0; i < nx; ++i) {
      g = g + c[i][j] * dxi;
      dxi = dxi * dx;
    }
    sum = sum + g * dyj;
    dyj = dyj * dy;
  }
  Bound2d b;
  b.value = sum.overlaps(r[0][0]) ? intersect(sum, r[0][0]) : sum;
  b.split_x = x_rem.mag() >= y_rem.mag();
  return b;
}

struct CoverResult2d {
  long boxes = 0;
  double worst = 0;
  bool complete = false;
  double tol = 0;
  Interval undecided_x, undecided_y;  // the first box that stayed above tol
};

// Covers X0 x Y0 adaptively until |R| <= tol on every box: `bound(X, Y)` gives a Bound2d;
// a box above tol is halved across the side it names. Incomplete after kMaxCoverBoxes boxes.
template <class F>
CoverResult2d cover_bound_2d(F bound, const Interval& X0, const Interval& Y0, double tol) {
  CoverResult2d r;
  r.tol = tol;
  std::vector<std::pair<Interval, Interval>> todo = {{X0, Y0}};
  long evaluated = 0;
  while (!todo.empty()) {
    const auto [X, Y] = todo.back();
    todo.pop_back();
    const Bound2d b = bound(X, Y);
    ++evaluated;
    if (b.value.mag() <= tol) {
      ++r.boxes;
      r.worst = std::max(r.worst, b.value.mag());
      continue;
    }
    const Interval& W = b.split_x ? X : Y;
    const double m = W.lo() + (W.hi() - W.lo()) / 2;
    if (evaluated >= kMaxCoverBoxes || !(m > W.lo() && m < W.hi())) {
      r.undecided_x = X;
      r.undecided_y = Y;
      return r;
    }
    if (b.split_x) {
      todo.push_back({Interval(X.lo(), m), Y});
      todo.push_back({Interval(m, X.hi()), Y});
    } else {
      todo.push_back({X, Interval(Y.lo(), m)});
      todo.push_back({X, Interval(m, Y.hi())});
    }
  }
  r.complete = true;
  return r;
}

// The derivative of the explicit formula of P is alpha (V(x/d) - v0) on [0, x_hi] (which
// covers (0, xbar]; the formula is analytic on all of R, so no tail is needed).
Claim claim_potential_derivative(const Params<Interval>& p, double x_hi);
// The closed form of phi_dagger solves E:stochasticbarrier's ODE on [-ybar, ybar].
Claim claim_barrier_closed_form(const Params<Interval>& p);

// The Taylor orders of the 2-D covers in x and in y (identities.cpp says why).
inline constexpr int kCover2dOrderX = 10, kCover2dOrderY = 3;
// Their bivariate jets, with room for one order more (the gradients): the small storage is
// what makes them fast; the results do not depend on it (jet.hpp).
using CoverJet2 = Jet2<Interval, kCover2dOrderX + 1, kCover2dOrderY + 1>;
// A formula in (x, y) to be checked, on bivariate jets.
using Formula2 = std::function<CoverJet2(const CoverJet2& x, const CoverJet2& y)>;

// E:energyLevel: grad H . B = dissipation(x, y) on X x Y (x > 0), with grad H from jets of the
// model's H and B the model's field: x^2 (grad H . B - dissipation) bounded by the Taylor form
// (taylor_form_2d) by tol on every box of a cover (the factor x^2 keeps the residual's rounding
// error of the size of the terms, which grow like beta y^2/x^2).
CoverResult2d energy_level_cover(const Params<Interval>& p, const Interval& X, const Interval& Y,
                                 const Formula2& dissipation, double tol);
// The claim, with the model's dH_dt, on [x_hi 2^-20, x_hi] x [-y_hi, y_hi], with tol 1e-9
// (alpha x_hi^2 + beta) max(y_hi, 1)^2 (relative to the terms that cancel).
Claim claim_energy_level(const Params<Interval>& p, double x_hi, double y_hi);

// The structural identity (MATH.md): for U = y + alpha x - beta/x (the model's U_of),
// grad U . B = drift(x, y) and y_of_U(x, U(x, y)) = y, the second scaled by x, the first by x^2.
CoverResult2d structural_cover(const Params<Interval>& p, const Interval& X, const Interval& Y,
                               const Formula2& drift, double tol);
// The claim, with drift -P'(x) (the model's B_xU), on [x_hi 2^-20, x_hi] x [-y_hi, y_hi], the
// same tol.
Claim claim_structural_identity(const Params<Interval>& p, double x_hi, double y_hi);

// The pieces of E:barrierderivatives as jets in t = y/varpi_dagger about a point or box of
// the transition: rho and its t-derivatives, phi_dagger(varpi t) and its y-derivatives from
// E:barrierODE (phi_dagger_prime, phi_dagger_second).
// The jets of that cover: the Taylor order 6 and two more for phi''; storage as above.
inline constexpr int kBarrierCoverOrder = 6;
using BarrierJet = Jet<Interval, kBarrierCoverOrder + 2>;
struct BarrierTerms {
  BarrierJet rho, drho, d2rho, pd, pd1, pd2;
  Interval varpi, phi_varpi;
};
using BarrierFormula = std::function<BarrierJet(const BarrierTerms&)>;
// E:barrierderivatives, line k (1: phi', 2: phi''), as written in the paper.
BarrierFormula barrier_derivative_formula(int k);
// varpi^k (d^k/dy^k phi - formula) on t in [2^-8, 1 - 2^-8], d^k phi/dy^k from jets of the
// model's phi_transition in t, by Taylor forms on a cover, tol 1e-9 x_dagger.
CoverResult barrier_derivatives_cover(const Params<Interval>& p, int k,
                                      const BarrierFormula& formula);
// Both lines of E:barrierderivatives.
Claim claim_barrier_derivatives(const Params<Interval>& p);

}  // namespace ovm
