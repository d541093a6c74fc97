// The parameter lemmas of Section 3 (flow_lemmas.hpp) as interval inequalities over a box.
#include "ovm/certificates/flow_lemmas.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"

namespace ovm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// sup g over [x_lo, x_hi] x [y_lo, y_hi] by bisection of the widest side, until the bound is
// below `below` everywhere (proved) or the budget is spent; returns the proved bound.
struct SignResult {
  double sup = kInf;
  long boxes = 0;
  bool proved = false;
  double worst_x = 0, worst_y = 0;
};
template <class G>
SignResult sup_below(G&& g, const Interval& X0, const Interval& Y0, double below, long budget) {
  SignResult r;
  r.sup = -kInf;
  std::vector<std::pair<Interval, Interval>> stack{{X0, Y0}};
  while (!stack.empty()) {
    const auto [X, Y] = stack.back();
    stack.pop_back();
    ++r.boxes;
    double hi = kInf;
    try {
      hi = g(X, Y).hi();
    } catch (const DomainError&) {
    }
    if (hi < below) {
      r.sup = std::fmax(r.sup, hi);
      continue;
    }
    const bool along_x =
        X.width() / std::fmax(X0.width(), 1e-300) >= Y.width() / std::fmax(Y0.width(), 1e-300);
    const Interval& W = along_x ? X : Y;
    const double m = W.mid();
    if (r.boxes >= budget || !(m > W.lo() && m < W.hi())) {
      r.sup = kInf;
      r.worst_x = X.mid();
      r.worst_y = Y.mid();
      return r;
    }
    if (along_x) {
      stack.push_back({Interval(X.lo(), m), Y});
      stack.push_back({Interval(m, X.hi()), Y});
    } else {
      stack.push_back({X, Interval(Y.lo(), m)});
      stack.push_back({X, Interval(m, Y.hi())});
    }
  }
  r.proved = true;
  return r;
}

// The drift on the upper edge of Upper: dy/dt at (x, 0) is -P'(x), decreasing in x (P'' > 0),
// so its inf over (0, x_-/2] is at x_-/2 (the upper end of its enclosure over the box).
struct UpperDrift {
  Interval xm2;          // x_-/2
  Interval yb;           // ybar
  Interval region_edge;  // the upper end of x_-/2, as a point
  Interval m_upper{-kInf, kInf};
  bool monotone = false;  // P'' > 0 on [0, x_-/2]
};

UpperDrift upper_drift(const Params<Interval>& p) {
  UpperDrift d;
  d.xm2 = x_minus(p) / 2.0;
  d.yb = ybar(p);
  d.region_edge = Interval(d.xm2.hi());
  try {
    d.m_upper = -potential_prime(p, d.region_edge);
    d.monotone = potential_second(p, Interval(0.0, d.region_edge.hi())).lo() > 0;
  } catch (const DomainError&) {
  }
  return d;
}

Claim lemma_upperinvariant(const Params<Interval>& p, const UpperDrift& d) {
  Claim cl;
  cl.id = "L:upperinvariant";
  cl.statement =
      "dy/dt > 0 on (0, x_-/2) x {0} for every parameter of the box (so Upper = (0, x_-/2) x "
      "[0, inf) is forward invariant while x < x_-/2): dy/dt >= " +
      fmt_lower(d.m_upper.lo(), 6) + " there";
  cl.method =
      "dy/dt = B_2(x, 0) = -P'(x) (the model's B at y = 0, checked at x = x_-/2), P'' = alpha "
      "V'(x/d)/d > 0 on [0, x_-/2] (order-1 jet of P'), so the inf is -P'(x_-/2) with x_-/2 "
      "replaced by the upper end of its enclosure";
  bool ok = d.monotone && d.m_upper.lo() > 0;
  try {
    ok = ok && B(p, d.region_edge, Interval(0.0))[1].overlaps(d.m_upper);
  } catch (const DomainError&) {
    ok = false;
  }
  cl.margin = d.m_upper;
  cl.details = {{"x_minus_half", interval_pair(d.xm2)}, {"P_second_positive", d.monotone}};
  cl.verdict = ok ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

// upper_ok: L:upperinvariant is proved.
Claim lemma_yinc(const Params<Interval>& p, const UpperDrift& d, bool upper_ok) {
  Claim cl;
  cl.id = "L:yinc";
  cl.statement =
      "dy/dt > 0 on Lower = (0, x_-/2) x (-inf, 0) for every parameter of the box: dy/dt >= " +
      fmt_lower(d.m_upper.lo(), 6);
  cl.method =
      "B_2(x, y) = B_2(x, 0) - (alpha + beta/x^2) y is affine in y with slope -(alpha + "
      "beta/x^2) <= -alpha.lo < 0 (the model's B differentiated in y by an order-1 jet over "
      "[x_-/2 / 1024, x_-/2] x [-ybar, 0], and alpha > 0 below), so B_2 >= B_2(x, 0) >= "
      "-P'(x_-/2) (L:upperinvariant) for y < 0; the natural enclosure of the model's B_2 over "
      "[x_-/2 / 1024, x_-/2] x [-ybar, 0] is checked positive as well";
  bool ok = upper_ok && p.alpha.lo() > 0;
  try {
    const Interval X(d.region_edge.hi() / 1024.0, d.region_edge.hi());
    const Interval Y(-d.yb.hi(), 0.0);
    using J = Jet<Interval>;
    const Interval slope = B(p, J(X), J::variable(Y, 1))[1][1];
    const double natural = B(p, X, Y)[1].lo();
    ok = ok && slope.hi() < 0 && natural > 0;
    cl.details = {{"slope_in_y", interval_pair(slope)}, {"natural_lower_bound", natural}};
  } catch (const DomainError&) {
    ok = false;
  }
  cl.margin = d.m_upper;
  cl.verdict = ok ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

// The inequality xi' < 0 of the proof of L:collision_avoid, on the compact part
// [x_-/8, x_-/2] x [-ybar, 0] of its region (for every parameter of the box).
Claim lemma_xi_prime(const Params<Interval>& p, const UpperDrift& d) {
  Claim cl;
  cl.id = "L:collision_avoid/xi_prime";
  const Interval X(d.xm2.lo() / 4.0, d.xm2.hi());
  const Interval Y(-d.yb.hi(), 0.0);
  // Both forms of the model enclose xi' over the box; the factored one without the
  // cancellation of -1/beta against ff/varphi^2. Disjoint enclosures would be a bug.
  long disjoint = 0;
  auto g = [&](const Interval& Phi, const Interval& y) {
    const Interval a = xi_prime(p, y, Phi), b = xi_prime_factored(p, y, Phi);
    if (!a.overlaps(b)) {
      ++disjoint;
      return Interval(kInf);
    }
    return intersect(a, b);
  };
  const SignResult xi_sign = sup_below(g, X, Y, 0.0, 20000);
  cl.statement =
      "xi'(y) = -1/beta - ff(y, varphi)/varphi^2 < 0 wherever varphi < x_-/2 and y < 0, "
      "proved on [x_-/8, x_-/2] x [-ybar, 0] by interval bisection (each box's upper bound "
      "is < 0; the largest is " +
      fmt_upper(xi_sign.sup, 6) + ")";
  cl.method =
      "bisection of the widest side; on each box the intersection of the natural enclosures "
      "of the model's xi_prime (-1/beta - varphi_rhs/varphi^2, E:phi_dynamic_deterministic) "
      "and of its form over one denominator, xi_prime_factored = -varphi^2 (P' + alpha y) / "
      "(beta (varphi^2 P' + (alpha varphi^2 + beta) y)), whose two brackets are negative for "
      "y < 0 and varphi < x_inf (which also gives the sign on all of (0, x_-/2) x (-inf, 0)); " +
      std::to_string(xi_sign.boxes) + " boxes";
  cl.margin = Interval(-xi_sign.sup);
  cl.details = {
      {"boxes", xi_sign.boxes}, {"region_x", interval_pair(X)}, {"region_y", interval_pair(Y)}};
  if (!xi_sign.proved) cl.witness = {{"varphi", xi_sign.worst_x}, {"y", xi_sign.worst_y}};
  cl.verdict = disjoint > 0     ? Verdict::refuted
               : xi_sign.proved ? Verdict::proved
                                : Verdict::inconclusive;
  return cl;
}

}  // namespace

FlowLemmas flow_parameter_lemmas(const Params<Interval>& p) {
  const UpperDrift d = upper_drift(p);
  const Claim upperinvariant = timed_claim([&] { return lemma_upperinvariant(p, d); });
  const bool upper_ok = upperinvariant.verdict == Verdict::proved;
  const Claim yinc = timed_claim([&] { return lemma_yinc(p, d, upper_ok); });
  const Claim xi_claim = timed_claim([&] { return lemma_xi_prime(p, d); });
  return {upperinvariant, yinc, xi_claim, d.m_upper};
}

}  // namespace ovm
