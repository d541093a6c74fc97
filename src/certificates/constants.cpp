#include "ovm/certificates/constants.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/guard.hpp"
#include "ovm/certificates/identities.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/parallel.hpp"
#include "ovm/provers/quadrature.hpp"

namespace ovm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// No zero of g on [lo, box.lo] and on [box.hi, inf), for a Krawczyk box `box` (nothing to do
// on the left when the box reaches below lo).
template <class G>
std::pair<ExclusionResult, ExclusionResult> exclude_outside(G&& g, double lo, const Interval& box) {
  ExclusionResult left;
  left.proved = true;
  if (box.lo() > lo) left = excludes_zero(g, Interval(lo, box.lo()));
  return {left, excludes_zero(g, Interval(box.hi(), kInf))};
}

// A floating-point root of P(x) = target on (x_inf, inf): P is convex and increasing there,
// so Newton from the right of the root converges monotonically.
double xbar_guess(const Params<double>& p, double target) {
  const double xi = x_inf(p);
  double x = xi + p.d;
  for (int i = 0; i < 200 && potential(p, x) < target; ++i) x = xi + 2 * (x - xi);
  for (int i = 0; i < 100; ++i) {
    const double step = (potential(p, x) - target) / potential_prime(p, x);
    x -= step;
    if (std::fabs(step) <= 1e-16 * std::fabs(x)) break;
  }
  return x;
}

// The zero of g(x) = V(x/d) - v0 about the closed form's enclosure xi of d V^-1(v0): the
// Krawczyk test, or where it or the exclusion outside its box fails (over a wide parameter box
// the zeros spread too far for its contraction) the monotone bracket xi widened by 2^-20: g' =
// V'(x/d)/d > 0, and V increasing gives g < 0 at the bracket's lower end and g > 0 at its
// upper end for every parameter.
template <class G>
KrawczykResult zero_of_g(G& g, const Interval& xi) {
  const KrawczykResult k = krawczyk(g, xi.mid());
  if (k.proved) {
    const auto [left, right] = exclude_outside(g, 0.0, k.box);
    if (left.proved && right.proved) return k;  // else the bracket, whose ends g excludes
  }
  const double pad = std::fmax(xi.mag(), 1.0) * 0x1p-20;
  const KrawczykResult b =
      monotone_bracket(g, Interval((Interval(xi.lo()) - pad).lo(), (Interval(xi.hi()) + pad).hi()));
  return b.proved ? b : k;
}

Claim claim_equil(const Params<Interval>& p, const Interval& xi_closed) {
  Claim c;
  c.id = "E:equil";
  c.method =
      "Krawczyk test on g(x) = V(x/d) - v0 (the model's V), or where it fails (a wide "
      "parameter box) a monotone bracket X: g' > 0 on X and g < 0 < g at its ends for every "
      "parameter; zero exclusion by bisection with monotone endpoint tests on [0, X.lo] and "
      "[X.hi, inf]";
  auto g = [&](const auto& x) { return V(p, x / p.d) - p.v0; };
  const KrawczykResult k = zero_of_g(g, xi_closed);
  if (!k.proved) {
    c.statement = "V(x/d) = v0 has a unique solution x_inf in (0, inf)";
    c.verdict = Verdict::inconclusive;
    c.details = {{"why", k.why}};
    return c;
  }
  const auto [left, right] = exclude_outside(g, 0.0, k.box);
  c.statement = "V(x/d) = v0 has exactly one solution x_inf in (0, inf); it lies in " +
                fmt_interval(k.root) +
                ", which the closed form d V^-1(v0) = " + fmt_interval(xi_closed) + " meets";
  c.details = {{"krawczyk_box", interval_pair(k.box)},
               {"krawczyk_image", interval_pair(k.root)},
               {"exclusion_boxes", left.boxes + right.boxes}};
  if (!left.proved || !right.proved) {
    c.verdict = Verdict::inconclusive;
    c.witness = interval_pair(left.proved ? *right.undecided : *left.undecided);
  } else if (!k.root.overlaps(xi_closed)) {
    c.verdict = Verdict::refuted;
    c.witness = {{"closed_form", interval_pair(xi_closed)}, {"root", interval_pair(k.root)}};
  } else {
    c.verdict = Verdict::proved;
  }
  return c;
}

Claim claim_pstructure(const Params<Interval>& p, const Interval& xi) {
  Claim c;
  c.id = "R:Pstructure";
  c.method =
      "P' = alpha g with g(x) = V(x/d) - v0 and alpha > 0, so P' has the zeros and signs of g "
      "(g carries no factor alpha, so a box in alpha does not widen the test): Krawczyk box X "
      "around the unique zero of g (or, where Krawczyk fails, the monotone bracket of E:equil); "
      "no zero of g on (0, X.lo] or [X.hi, inf) (bisection), signs from one point each; "
      "P(x_inf) enclosed; inf of P' over [X.hi + d, inf) > 0 gives P -> inf";
  auto g = [&](const auto& x) { return V(p, x / p.d) - p.v0; };
  auto dP = [&](const auto& x) { return potential_prime(p, x); };
  const KrawczykResult k = zero_of_g(g, xi);
  c.statement =
      "P' < 0 on (0, x_inf), P' > 0 on (x_inf, inf), so P decreases, then increases, with "
      "minimum P(x_inf) = 0, and P(x) -> inf";
  if (!k.proved) {
    c.verdict = Verdict::inconclusive;
    c.details = {{"why", k.why}};
    return c;
  }
  const auto [left, right] = exclude_outside(g, 0.0, k.box);
  const bool alpha_positive = p.alpha.lo() > 0;
  const bool neg_left = g(Interval(k.box.lo())).hi() < 0;
  const bool pos_right = g(Interval(k.box.hi())).lo() > 0;
  const Interval p_at_min = potential(p, xi);
  const double x1 = (Interval(k.box.hi()) + p.d.hi()).hi();
  const Interval slope_far = dP(Interval(x1, kInf));
  c.margin = slope_far;
  c.details = {{"zero_of_Pprime", interval_pair(k.root)},
               {"P_at_x_inf", interval_pair(p_at_min)},
               {"inf_Pprime_beyond", x1},
               {"Pprime_beyond", interval_pair(slope_far)}};
  const bool ok = alpha_positive && left.proved && right.proved && neg_left && pos_right &&
                  p_at_min.contains(0.0) && slope_far.lo() > 0;
  c.verdict = ok ? Verdict::proved : Verdict::inconclusive;
  return c;
}

// int_m^{x_k} P' at the sorted points x_k. Pieces no wider than d/4 (tanh's Taylor series
// about a point converges within pi d/2), so the Taylor quadrature stays tight however far
// xbar lies; the integral is accumulated from m outward through the sorted points, each
// stretch integrated once.
std::vector<Interval> integrals_from(const Params<Interval>& p, double m,
                                     const std::vector<double>& sorted) {
  auto dP = [&](const auto& x) { return potential_prime(p, x); };
  auto stretch = [&](double a, double b) {
    const double n = std::ceil((Interval(b) - Interval(a)).hi() / (p.d.lo() * 0.25));
    return integrate(dP, a, b, static_cast<int>(std::clamp(n, 16.0, 5000.0)));
  };
  std::vector<Interval> body(sorted.size(), Interval(0.0));
  const auto first_up = std::lower_bound(sorted.begin(), sorted.end(), m) - sorted.begin();
  for (auto i = first_up, prev = i; i < static_cast<long>(sorted.size()); prev = i++) {
    body[i] = (i == first_up ? Interval(0.0) : body[prev]) +
              stretch(i == first_up ? m : sorted[prev], sorted[i]);
  }
  for (auto i = first_up - 1; i >= 0; --i) {
    body[i] = (i == first_up - 1 ? Interval(0.0) : body[i + 1]) -
              stretch(sorted[i], i == first_up - 1 ? m : sorted[i + 1]);
  }
  return body;
}

// The quadrature against the formula at each point: the rows, the last point where they
// miss each other (a refutation), and the widest difference, the scale max(1, max |P|) and
// the spread (the widest enclosure of the formula: over a parameter box the formula's own
// range, which no comparison can beat).
struct FormulaComparison {
  nlohmann::json rows = nlohmann::json::array();
  nlohmann::json witness;
  bool refuted = false;
  double worst = 0, scale = 1, spread = 0;
};
FormulaComparison compare_formula(const Params<Interval>& p, const Interval& head,
                                  const std::vector<double>& sorted,
                                  const std::vector<Interval>& body) {
  FormulaComparison out;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    const double x = sorted[k];
    const Interval quad = head + body[k];
    const Interval formula = potential(p, Interval(x));
    out.rows.push_back(
        {{"x", x}, {"quadrature", interval_pair(quad)}, {"formula", interval_pair(formula)}});
    if (!quad.overlaps(formula)) {
      out.refuted = true;
      out.witness = out.rows.back();
    }
    out.worst = std::fmax(out.worst, Interval::hull(quad, formula).width());
    out.scale = std::fmax(out.scale, formula.mag());
    out.spread = std::fmax(out.spread, formula.width());
  }
  return out;
}

Claim claim_explicit_formula(const Params<Interval>& p, const Interval& xi,
                             const std::vector<double>& points) {
  Claim c;
  c.id = "P:explicitformula";
  c.method =
      "validated Taylor quadrature (order 12, pieces no wider than d/4, jets of the model's P') of "
      "alpha int "
      "(V(s/d) - v0) ds from x_inf, against the explicit log-cosh formula, at each point";
  const double m = xi.mid();
  // int_{x_inf}^{m} P' = (m - x_inf) P'(xi) for some xi between them.
  const Interval head = (Interval(m) - xi) * potential_prime(p, Interval::hull(xi, Interval(m)));
  std::vector<double> sorted = points;
  std::sort(sorted.begin(), sorted.end());
  const FormulaComparison cmp = compare_formula(p, head, sorted, integrals_from(p, m, sorted));
  const nlohmann::json& rows = cmp.rows;
  const double worst = cmp.worst, scale = cmp.scale, spread = cmp.spread;
  c.verdict = cmp.refuted ? Verdict::refuted : Verdict::proved;
  if (cmp.refuted) c.witness = cmp.witness;
  // A bound far above the rounding level (at a point) or the formula's own spread (on a box)
  // says nothing about the formula: it is no confirmation (issue: 9e19 at y0 = -50).
  constexpr double kRelativeTolerance = 1e-9;
  const bool informative = worst <= kRelativeTolerance * scale + 2 * spread;
  c.statement =
      "at " + std::to_string(points.size()) + " points x in [" + fmt_short(points.front()) + ", " +
      fmt_short(points.back()) +
      "], |P_formula(x) - alpha int_{x_inf}^x (V(s/d) - v0) ds| <= " + fmt_upper(worst, 6);
  if (c.verdict == Verdict::refuted) {
    c.statement = "the explicit formula for P equals its defining integral";
  }
  c.details = {{"points", rows}};
  if (c.verdict == Verdict::proved && !informative) {
    c.verdict = Verdict::inconclusive;
    c.details["why"] = "the enclosures differ by up to " + fmt_upper(worst, 3) + ", above " +
                       fmt_short(kRelativeTolerance) +
                       " max(1, |P|) + twice the formula's own spread: too wide to confirm it";
  }
  return c;
}

}  // namespace

namespace {

// The last point of (a, b] where `ok` holds, by bisection from a, which is taken as valid
// (every point returned other than a was tested).
template <class Ok>
double last_ok(double a, double b, Ok&& ok) {
  for (int i = 0; i < 60; ++i) {
    const double m = a + (b - a) / 2;
    if (!(m > a && m < b)) break;
    (ok(m) ? a : b) = m;
  }
  return a;
}

// xbar over a parameter box where the Krawczyk test or its exclusions fail (the roots spread,
// and for some parameters the left root of P = h0 + 1 lies in the exclusion range): for every
// parameter P' = alpha g changes sign once, at x_inf, and P -> inf (R:Pstructure's test), and
// P(x_inf) = 0 < h0 + 1, so P = h0 + 1 has exactly one root xbar on (x_inf, inf), a simple one.
// Upper end U: P(x) >= P(x_inf.hi) + sum over pieces of [x_inf.hi, x] of width * inf P' >=
// that sum (P >= 0), which exceeds h0 + 1 at U, beyond every x_inf. Lower end L: P(L) < h0 + 1
// (left of x_inf, L < x_inf < xbar; right of it, P increasing), or L = x_inf.lo.
XbarResult xbar_bracket(const Params<Interval>& p, const Interval& target, XbarResult r) {
  const Interval xi = x_inf(p);
  if (!(target.lo() > 0) || claim_pstructure(p, xi).verdict != Verdict::proved) return r;
  double U = xi.hi();
  Interval rise(0.0);
  for (int i = 0; i < 4096 && !(rise.lo() > target.hi()); ++i) {
    const double next = (Interval(U) + std::fmax(p.d.lo() / 4, (U - xi.hi()) / 8)).hi();
    rise = rise + (Interval(next) - Interval(U)) * potential_prime(p, Interval(U, next)).lo();
    U = next;
  }
  if (!(rise.lo() > target.hi())) return r;
  const double L = last_ok(xi.lo(), U, [&](double x) {
    try {
      return (potential_tight(p, Interval(x)) - target).hi() < 0;
    } catch (const DomainError&) {
      return false;
    }
  });
  r.krawczyk.proved = r.left.proved = r.right.proved = r.bracket = true;
  r.krawczyk.root = r.krawczyk.box = Interval(L, U);
  return r;
}

}  // namespace

XbarResult certify_xbar(const Params<Interval>& p) {
  XbarResult r;
  const Interval target = h0(p) + 1.0;
  auto g = [&](const auto& x) { return potential(p, x) - target; };
  r.krawczyk = krawczyk(g, xbar_guess(midpoint(p), target.mid()));
  if (r.krawczyk.proved) {
    std::tie(r.left, r.right) = exclude_outside(g, x_inf(p).lo(), r.krawczyk.box);
  }
  return r.proved() ? r : xbar_bracket(p, target, r);
}

namespace {

// f' and the paper's bound scale alike in alpha and beta: f(y) = -y^2/(alpha y^2 + beta) gives
// f'_{alpha,beta}(y) = f'_{1,1}(u)/sqrt(alpha beta) with u = y sqrt(alpha/beta), and
// fprime_bound_paper = fprime_bound_paper_{1,1}/sqrt(alpha beta). Over a box in alpha or beta
// the sup and E:fprimebound are computed at alpha = beta = 1 and scaled, so that their width
// does not grow with the box (test_constants checks the law on the model).
bool ab_box(const Params<Interval>& p) {
  return p.alpha.width() > 0x1p-30 * p.alpha.mag() || p.beta.width() > 0x1p-30 * p.beta.mag();
}
Params<Interval> unit_ab(Params<Interval> p) {
  p.alpha = p.beta = Interval(1.0);
  return p;
}
MaximumResult scaled_from_unit(const MaximumResult& unit, const Params<Interval>& p) {
  MaximumResult m = unit;
  m.value = unit.value / sqrt(p.alpha * p.beta);
  m.argmax = (unit.argmax * sqrt(p.beta / p.alpha)).mid();
  return m;
}

}  // namespace

MaximumResult certify_fprime_sup(const Params<Interval>& p) {
  if (ab_box(p)) return scaled_from_unit(certify_fprime_sup(unit_ab(p)), p);
  // sup |f'| = sqrt(sup f'^2) over [-Y, Y], and for |y| >= Y the tail bound
  // |f'(y)| = 2 beta |y| / (alpha y^2 + beta)^2 <= 2 beta / (alpha^2 |y|^3).
  const double Y = (sqrt(p.beta / p.alpha) * 0x1p20).hi();
  auto F = [&](const auto& y) { return sqr(f_prime(p, y)); };
  MaximumResult m = maximize(F, Interval(-Y, Y), 1e-13, 60000);
  const Interval tail = 2.0 * p.beta / (sqr(p.alpha) * Interval(Y) * Interval(Y) * Interval(Y));
  const Interval sup = sqrt(m.value);
  m.value = Interval(sup.lo(), std::fmax(sup.hi(), tail.hi()));
  return m;
}
namespace {

// What the claims of the constants certificate share: the parameter box, the constants, and
// what E:xbar and E:fprimebound compute for the claims and constants after them.
struct ConstantsCtx {
  Scenario s;
  Params<Interval> p;
  Constant k_xi, k_h, k_yb, k_xd, k_pl, k_vp, k_db, k_fpb;
  Interval xi, h, yb, xd, fpb;
  XbarResult xb;
  MaximumResult fps;
  // sup |f| = 1/alpha: for y != 0, |f(y)| = 1/(alpha + beta u) with u = 1/y^2 in (0, inf).
  Interval u_all, f_abs_all, f_at_far, f_sup;
  double y_far = 0;

  // The identity checks (identities.hpp), once computed: each claim, or what it threw.
  bool identities_done = false;
  std::vector<Claim> identities;
  std::vector<std::exception_ptr> identity_errors;

  // xbar is the Krawczyk root only when the exclusions make it the unique root.
  Interval xbar() const { return xb.proved() ? xb.krawczyk.root : Interval(xi.lo(), kInf); }
};

ConstantsCtx constants_context(const Scenario& s) {
  ConstantsCtx x;
  x.s = s;
  x.p = s.enclosure();
  const Params<Interval>& p = x.p;
  // Each constant over the whole box, or over pieces of it where a formula's domain needs.
  const auto k_xi = constant_over_pieces("x_inf", "equilibrium gap d V^-1(v0) (E:equil)", p,
                                         [](const auto& q) { return x_inf(q); });
  const auto k_h = constant_over_pieces("h0", "initial energy H(x0, y0) (E:hcircdef)", p,
                                        [](const auto& q) { return h0(q); });
  const auto k_yb =
      constant_over_pieces("ybar", "sqrt(2 (h0 + 1))", p, [](const auto& q) { return ybar(q); });
  const auto k_xd = constant_over_pieces("x_dagger", "min{x0, d V^-1(v0/2)} (E:xdaggerdef)", p,
                                         [](const auto& q) { return x_dagger(q); });
  const auto k_pl = constant_over_pieces("phi_lower", "(1/x_dagger + 2 ybar/beta)^-1 (E:uphidef)",
                                         p, [](const auto& q) { return phi_lower(q); });
  const auto k_vp =
      constant_over_pieces("varpi_dagger", "(alpha v0/2)/(alpha + 4 beta/phi_lower^2) (E:varpidef)",
                           p, [](const auto& q) { return varpi_dagger(q); });
  const auto k_db =
      constant_over_pieces("delta_bar", "min{1/(2 ybar), phi_lower/4} (E:bardeltadef)", p,
                           [](const auto& q) { return delta_bar(q); });
  const auto k_fpb =
      constant_over_pieces("fprime_bound_paper", "the paper's bound on |f'| (E:fprimebound)", p,
                           [](const auto& q) { return fprime_bound_paper(q); });
  x.k_xi = k_xi, x.k_h = k_h, x.k_yb = k_yb, x.k_xd = k_xd, x.k_pl = k_pl, x.k_vp = k_vp;
  x.k_db = k_db, x.k_fpb = k_fpb;
  x.xi = k_xi.value, x.h = k_h.value, x.yb = k_yb.value, x.xd = k_xd.value;
  x.fpb = k_fpb.value;
  x.fps.value = Interval::whole();  // unless E:fprimebound encloses it
  x.u_all = Interval(0.0, kInf);
  x.f_abs_all = 1.0 / (p.alpha + p.beta * x.u_all);
  x.y_far = (sqrt(p.beta / p.alpha) * 0x1p26).hi();
  x.f_at_far = abs(f(p, Interval(x.y_far)));
  x.f_sup = Interval(x.f_at_far.lo(), x.f_abs_all.hi());
  return x;
}

Claim claim_equil_rule(ConstantsCtx& x, const ClaimUses&) {
  return claim_equil(x.p, x.xi);
}

Claim claim_pstructure_rule(ConstantsCtx& x, const ClaimUses&) {
  return claim_pstructure(x.p, x.xi);
}

Claim claim_xbar(ConstantsCtx& x, const ClaimUses&) {
  const Params<Interval>& p = x.p;
  XbarResult& xb = x.xb;
  xb = certify_xbar(p);
  Claim cl;
  cl.id = "E:xbar";
  cl.method =
      "Krawczyk test on P(x) - (h0 + 1) (the model's explicit P) in a box X; no root on "
      "[x_inf, X.lo] or [X.hi, inf) by bisection with monotone endpoint tests";
  cl.statement = "P(x) = h0 + 1 has exactly one solution xbar in (x_inf, inf)";
  cl.verdict = xb.proved() ? Verdict::proved : Verdict::inconclusive;
  if (xb.krawczyk.proved) {
    cl.statement += "; xbar in " + fmt_interval(xb.krawczyk.root);
    cl.details = {{"krawczyk_box", interval_pair(xb.krawczyk.box)},
                  {"exclusion_boxes", xb.left.boxes + xb.right.boxes}};
    if (xb.bracket) {
      cl.details["bracket"] =
          "over the box the Krawczyk test or its exclusions fail; for every parameter P' = "
          "alpha (V(x/d) - v0) changes sign once, at x_inf, and P -> inf (R:Pstructure's "
          "test), P(x_inf) = 0 < h0 + 1, so the root on (x_inf, inf) is unique; it lies in the "
          "box since P < h0 + 1 at its lower and P > h0 + 1 at its upper end (> x_inf)";
    }
  } else {
    cl.details = {{"why", xb.krawczyk.why}};
  }
  return cl;
}

Claim claim_explicit_formula_rule(ConstantsCtx& x, const ClaimUses&) {
  const Params<Interval>& p = x.p;
  const XbarResult& xb = x.xb;
  const Interval xbar = x.xbar(), xi = x.xi, xd = x.xd;
  std::vector<double> pts;
  const double lo = (xd * 0.25).mid();
  const double hi = xb.proved() ? xbar.mid() : 2 * xi.mid();
  for (int i = 0; i <= 8; ++i) pts.push_back(lo + (hi - lo) * i / 8.0);
  return claim_explicit_formula(p, xi, pts);
}

// Item 13 of issue 11: the identities behind P, phi_dagger, E:energyLevel, the structural
// identity and E:barrierderivatives on a whole cover of their domain (only for a point, see
// constants_rules). They take most of the part's time and read only the parameters, xbar and
// ybar: the first of their rules computes all five at once, in parallel (each into its own
// slot, so the claims do not depend on the threads), each timed by itself.
// Largest first (see parallel.hpp).
enum Identity { kEnergy, kStructural, kBarrierDerivatives, kPotential, kClosedForm, kIdentities };

Claim identity_claim(const ConstantsCtx& x, int i) {
  const Params<Interval>& p = x.p;
  const double x_hi = x.xbar().hi(), y_hi = x.yb.hi();
  switch (i) {
    case kEnergy:
      return claim_energy_level(p, x_hi, y_hi);
    case kStructural:
      return claim_structural_identity(p, x_hi, y_hi);
    case kBarrierDerivatives:
      return claim_barrier_derivatives(p);
    case kPotential:
      return claim_potential_derivative(p, x_hi);
    default:
      return claim_barrier_closed_form(p);
  }
}

Claim identity_rule(ConstantsCtx& x, int i) {
  if (!x.identities_done) {
    x.identities.assign(kIdentities, Claim{});
    x.identity_errors.assign(kIdentities, nullptr);
    parallel_for(kIdentities, 0, [&](int k) {
      try {
        x.identities[k] = timed_claim([&] { return identity_claim(x, k); });
      } catch (...) {
        x.identity_errors[k] = std::current_exception();
      }
    });
    x.identities_done = true;
  }
  if (x.identity_errors[i]) std::rethrow_exception(x.identity_errors[i]);
  return x.identities[i];
}

Claim claim_potential_derivative_rule(ConstantsCtx& x, const ClaimUses&) {
  return identity_rule(x, kPotential);
}

Claim claim_barrier_closed_form_rule(ConstantsCtx& x, const ClaimUses&) {
  return identity_rule(x, kClosedForm);
}

// E:energyLevel, the structural identity and E:barrierderivatives on covers (identities.hpp).
Claim claim_energy_level_rule(ConstantsCtx& x, const ClaimUses&) {
  return identity_rule(x, kEnergy);
}

Claim claim_structural_identity_rule(ConstantsCtx& x, const ClaimUses&) {
  return identity_rule(x, kStructural);
}

Claim claim_barrier_derivatives_rule(ConstantsCtx& x, const ClaimUses&) {
  return identity_rule(x, kBarrierDerivatives);
}

Claim claim_levelsetscompact(ConstantsCtx& x, const ClaimUses& u) {
  const XbarResult& xb = x.xb;
  const Interval xbar = x.xbar(), xi = x.xi, yb = x.yb, h = x.h;
  Claim cl;
  cl.id = "E:levelsetscompact";
  cl.statement = "{H <= h0} subset {H <= h0 + 1} subset (0, xbar] x [-ybar, ybar]";
  cl.method =
      "P >= P(x_inf) = 0 (R:Pstructure) gives y^2/2 <= h0 + 1 = ybar^2/2; P increasing on "
      "(x_inf, inf) crossing h0 + 1 only at xbar (E:xbar) gives x <= xbar; x_inf < xbar";
  const bool structure = u.proved("R:Pstructure");
  const Interval ybar_check = sqr(yb) / 2.0 - (h + 1.0);
  // The bracket puts xbar in (x_inf, inf) for every parameter by construction.
  const bool ordered = xb.krawczyk.proved && (xb.bracket || xi.hi() < xbar.lo());
  cl.margin = xbar - xi;
  cl.details = {{"ybar_sq_half_minus_h0_plus_1", interval_pair(ybar_check)}};
  cl.verdict = structure && xb.proved() && ordered && ybar_check.contains(0.0)
                   ? Verdict::proved
                   : Verdict::inconclusive;
  return cl;
}

Claim claim_fbound(ConstantsCtx& x, const ClaimUses&) {
  const Params<Interval>& p = x.p;
  const Interval& u_all = x.u_all;
  const Interval& f_at_far = x.f_at_far;
  const double y_far = x.y_far;
  Claim cl;
  cl.id = "E:fbound";
  cl.statement = "|f(y)| <= 1/alpha for all real y (the paper's bound; it is the sharp sup)";
  // alpha |f(y)| = 1/(1 + (beta/alpha) u) with u = 1/y^2, for every parameter in the box.
  const Interval scaled = 1.0 / (1.0 + (p.beta / p.alpha) * u_all);
  cl.method =
      "alpha |f(y)| = 1/(1 + (beta/alpha) u), u = 1/y^2, evaluated over u in [0, inf] (f(0) = "
      "0) gives " +
      fmt_interval(scaled) + "; the sup is approached: |f(" + fmt_short(y_far) +
      ")| >= " + fmt_lower(f_at_far.lo());
  cl.verdict = verdict_le(scaled, Interval(1.0));
  cl.margin = 1.0 - scaled;
  return cl;
}

Claim claim_fprimebound(ConstantsCtx& x, const ClaimUses&) {
  const Params<Interval>& p = x.p;
  const Interval& fpb = x.fpb;
  MaximumResult& fps = x.fps;
  // Over a box in alpha or beta: the comparison at alpha = beta = 1, which the scaling law
  // (certify_fprime_sup) makes the claim for every parameter.
  const bool scaled = ab_box(p);
  const MaximumResult unit = certify_fprime_sup(scaled ? unit_ab(p) : p);
  const Interval unit_bound = scaled ? fprime_bound_paper(unit_ab(p)) : fpb;
  fps = scaled ? scaled_from_unit(unit, p) : unit;
  Claim cl;
  cl.id = "E:fprimebound";
  cl.statement = "|f'(y)| <= 1/sqrt(alpha beta) + (alpha/8) sqrt(27/(alpha^3 beta)) for all y";
  cl.method =
      "branch and bound on f'^2 (mean-value form with order-1 jets of the model's f') "
      "over [-Y, Y], Y = 2^20 sqrt(beta/alpha), and the tail bound 2 beta/(alpha^2 Y^3); over a "
      "box in alpha or beta at alpha = beta = 1, scaled by 1/sqrt(alpha beta) like the bound; " +
      std::to_string(fps.boxes) + " boxes";
  cl.verdict = verdict_le(unit.value, unit_bound);
  cl.margin = scaled ? (unit_bound - unit.value) / sqrt(p.alpha * p.beta) : fpb - fps.value;
  cl.details = {{"sup_fprime", interval_pair(fps.value)},
                {"argmax", fps.argmax},
                {"ratio_paper_to_sharp", interval_pair(fpb / fps.value)}};
  if (cl.verdict == Verdict::refuted) cl.witness = {{"y", fps.argmax}};
  return cl;
}

// The claims in the order of the certificate, each with the claims it uses (claim_graph.hpp).
// The identity checks on a cover only for a point: over a parameter box the two sides of an
// identity do not cancel in interval arithmetic, so the parameters would need a cover of their
// own.
std::vector<ClaimRule<ConstantsCtx>> constants_rules(bool point) {
  std::vector<ClaimRule<ConstantsCtx>> rules = {
      {{"E:equil", {}, ""}, claim_equil_rule},
      {{"R:Pstructure", {"E:equil"}, ""}, claim_pstructure_rule},
      {{"E:xbar",
        {"R:Pstructure"},
        "R:Pstructure: xbar is defined by it (E:hcircdef), and over a box where Krawczyk fails "
        "the bracket rests on its test (P increasing beyond x_inf)"},
       claim_xbar},
      {{"P:explicitformula", {}, ""}, claim_explicit_formula_rule},
      {{"P:explicitformula/derivative", {}, ""}, claim_potential_derivative_rule},
      {{"E:stochasticbarrier/closed-form", {}, ""}, claim_barrier_closed_form_rule},
      {{"E:energyLevel/field",
        {"P:explicitformula/derivative"},
        "its tail x < xbar 2^-20 is bounded by P:explicitformula/derivative"},
       claim_energy_level_rule},
      {{"structural-identity/field", {}, ""}, claim_structural_identity_rule},
      {{"E:barrierderivatives/product-rule", {}, ""}, claim_barrier_derivatives_rule},
      {{"E:levelsetscompact",
        {"R:Pstructure", "E:xbar"},
        "E:xbar: a claim of the same label, whose root the verdict reads"},
       claim_levelsetscompact},
      {{"E:fbound", {}, ""}, claim_fbound},
      {{"E:fprimebound", {}, ""}, claim_fprimebound},
  };
  if (!point) {
    std::erase_if(rules, [](const auto& r) {
      return r.decl.id == "P:explicitformula/derivative" ||
             r.decl.id == "E:stochasticbarrier/closed-form" || r.decl.id == "E:energyLevel/field" ||
             r.decl.id == "structural-identity/field" ||
             r.decl.id == "E:barrierderivatives/product-rule";
    });
  }
  return rules;
}

std::vector<Constant> constant_list(const ConstantsCtx& x) {
  const Interval xbar = x.xbar();
  return {
      x.k_xi,
      x.k_h,
      x.k_yb,
      {"xbar", xbar, "root of P(x) = h0 + 1 on (x_inf, inf), Krawczyk"},
      x.k_xd,
      x.k_pl,
      x.k_vp,
      x.k_db,
      {"f_sup", x.f_sup, "sup |f| over R (paper: 1/alpha, E:fbound)"},
      x.k_fpb,
      {"fprime_sup", x.fps.value, "sharp sup |f'| over R, branch and bound"},
  };
}

void add_constants_findings(const ConstantsCtx& x, Certificate& c) {
  const Params<Interval>& p = x.p;
  const Interval &fpb = x.fpb, &xd = x.xd;
  const MaximumResult& fps = x.fps;
  add_finding(c, [&] {
    return "E:fprimebound is valid but loose: the paper's bound is " +
           fmt_interval(fpb / fps.value) +
           " times the sharp sup |f'| = " + fmt_interval(fps.value) +
           " (attained near y = " + fmt_short(fps.argmax) +
           "; by calculus 3 sqrt(3)/(8 sqrt(alpha beta)) at y = sqrt(beta/(3 alpha))).";
  });
  // Erratum in the proof of L:collision_avoid: V(phi^2(y)/d) where V(phi(y)/d) is meant. The
  // two differ wherever phi != 1, e.g. at phi = x_dagger/2.
  add_finding(c, [&] {
    const Interval phi_w = xd / 2.0;
    return "Erratum (proof of L:collision_avoid, the display for xi'(y)): V(phi^2(y)/d) is "
           "written where the substitution of E:localpara gives V(phi(y)/d); they differ, e.g. "
           "at phi = x_dagger/2: V(phi/d) - v0 = " +
           fmt_interval(V(p, phi_w / p.d) - p.v0) +
           " but V(phi^2/d) - v0 = " + fmt_interval(V(p, sqr(phi_w) / p.d) - p.v0) +
           "; the next inequality of the proof uses V(phi/d) again, so only the display is "
           "affected.";
  });
  c.findings.push_back(
      "E:fbound |f| <= 1/alpha is sharp: |f(y)| -> 1/alpha as |y| -> inf, "
      "but the sup is not attained.");
}

}  // namespace

std::vector<ClaimDecl> constants_claim_decls() {
  return declarations(constants_rules(true));
}

Certificate certify_constants(const Scenario& s) {
  ConstantsCtx x = constants_context(s);
  Certificate c;
  c.proof = "constants";
  c.scenario = s;
  c.claims = run_claims(constants_rules(!s.is_box()), x);
  // An identity's time is its own, not that of the batch its first rule ran.
  for (Claim& cl : c.claims) {
    for (const Claim& own : x.identities) {
      if (cl.id == own.id) cl.seconds = own.seconds;
    }
  }
  c.constants = constant_list(x);
  add_constants_findings(x, c);
  return c;
}

const std::vector<std::string>& constant_names() {
  static const std::vector<std::string> names = {
      "x_inf",     "h0",           "ybar",      "xbar",  "x_dagger",
      "phi_lower", "varpi_dagger", "delta_bar", "f_sup", "fprime_bound_paper",
      "fprime_sup"};
  return names;
}

BoundClaim parse_bound_claim(const std::string& text) {
  static const char* ops[] = {"<=", ">=", "<", ">"};
  for (const char* op : ops) {
    const std::size_t at = text.find(op);
    if (at == std::string::npos) continue;
    auto trim = [](std::string x) {
      const auto b = x.find_first_not_of(" \t");
      const auto e = x.find_last_not_of(" \t");
      return b == std::string::npos ? std::string() : x.substr(b, e - b + 1);
    };
    BoundClaim c{trim(text.substr(0, at)), op, trim(text.substr(at + std::string(op).size()))};
    const auto& names = constant_names();
    if (std::find(names.begin(), names.end(), c.name) == names.end()) {
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      throw BadInput("--claim \"" + text + "\": unknown constant \"" + c.name + "\" (one of " +
                     all + ")");
    }
    try {
      (void)Interval::from_decimal(c.bound);
    } catch (const std::invalid_argument& e) {
      throw BadInput("--claim \"" + text + "\": the bound must be a decimal: " + e.what());
    }
    return c;
  }
  throw BadInput("--claim \"" + text + "\": expected NAME < DECIMAL (or <=, >, >=)");
}

Claim check_bound_claim(const Certificate& c, const BoundClaim& claim) {
  const Constant* k = c.constant(claim.name);
  if (k == nullptr) throw BadInput("--claim: no constant " + claim.name + " in this certificate");
  const Interval b = Interval::from_decimal(claim.bound);
  Claim cl;
  cl.id = "user:" + claim.text();
  cl.statement = claim.text() + " (the constant's exact value against the exact decimal)";
  cl.method = "comparison of the certified enclosure " + fmt_interval(k->value) +
              " with the enclosure of the decimal";
  if (claim.op == "<") cl.verdict = verdict_lt(k->value, b);
  if (claim.op == "<=") cl.verdict = verdict_le(k->value, b);
  if (claim.op == ">") cl.verdict = verdict_lt(b, k->value);
  if (claim.op == ">=") cl.verdict = verdict_le(b, k->value);
  const bool upper = claim.op[0] == '<';
  cl.margin = upper ? b - k->value : k->value - b;
  if (cl.verdict == Verdict::refuted) cl.witness = interval_json(k->value);
  return cl;
}

}  // namespace ovm
