#include "ovm/certificates/barrier.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <queue>
#include <sstream>

#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/guard.hpp"
#include "ovm/io/figure.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/prover.hpp"

namespace ovm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finite(const Interval& x) {
  return std::isfinite(x.lo()) && std::isfinite(x.hi());
}

// a / b for a report (the paper's bound against the certified value), or null / "undefined"
// where the enclosure of b contains 0 (e.g. a sup whose attained lower end underflows).
bool divides(const Interval& b) {
  return b.lo() > 0 || b.hi() < 0;
}
nlohmann::json ratio_pair(const Interval& a, const Interval& b) {
  return divides(b) ? interval_pair(a / b) : nlohmann::json();
}
std::string fmt_ratio(const Interval& a, const Interval& b) {
  return divides(b) ? fmt_interval(a / b)
                    : std::string("undefined (0 in the denominator's enclosure)");
}

bool is_box(const Params<Interval>& p) {
  return !p.alpha.is_point() || !p.beta.is_point() || !p.x0.is_point() || !p.y0.is_point() ||
         !p.v0.is_point() || !p.d.is_point();
}

// sup of phi_dagger'' = f'(phi) f(phi) >= 0 over the values phi in [lo, hi] of phi_dagger;
// the lower end is evaluated at a point of [inner_lo, inner_hi], a range phi_dagger attains.
// Over a (wide) parameter box the bounds keep the box's width: values are split down to 2^-12 of
// the range only (else the search runs to its budget, most of a piece's time in the atlas).
Interval sup_second_over_values(const Params<Interval>& p, double lo, double hi, double inner_lo,
                                double inner_hi, double* argmax) {
  auto g = [&](const auto& x) { return phi_dagger_second(p, x); };
  const double min_width = is_wide(p) ? (hi - lo) * 0x1p-12 : 0.0;
  const MaximumResult m = maximize(g, Interval(lo, hi), 1e-15, 100000, min_width);
  double at = std::fmin(std::fmax(m.argmax, inner_lo), inner_hi);
  double lb = 0.0;
  if (inner_lo <= inner_hi) {
    for (double x : {at, inner_lo, inner_hi}) {
      const double v = g(Interval(x)).lo();
      if (v > lb) {
        lb = v;
        at = x;
      }
    }
  }
  if (argmax) *argmax = at;
  return Interval(std::fmin(std::fmax(lb, 0.0), m.value.hi()), m.value.hi());
}

// x cut into `split` equal pieces (one when x is a point).
std::vector<Interval> pieces_of(const Interval& x, int split) {
  std::vector<Interval> out;
  const int n = x.is_point() ? 1 : split;
  double lo = x.lo();
  for (int i = 1; i <= n; ++i) {
    const double hi = i == n ? x.hi() : x.lo() + (x.hi() - x.lo()) * i / n;
    out.emplace_back(lo, std::fmax(lo, hi));
    lo = hi;
  }
  return out;
}

// x > 0 cut into pieces no wider than `rel` relative to their lower end (geometrically), which
// meet end to end and cover x; at most 4096.
std::vector<Interval> geometric_pieces(const Interval& x, double rel) {
  const double ratio = x.hi() / x.lo();
  const int n =
      static_cast<int>(std::clamp(std::ceil(std::log(ratio) / std::log1p(rel)), 1.0, 4096.0));
  std::vector<Interval> out;
  double lo = x.lo();
  for (int i = 1; i <= n; ++i) {
    const double hi = i == n ? x.hi() : std::fmax(lo, x.lo() * std::pow(ratio, double(i) / n));
    out.emplace_back(lo, hi);
    lo = hi;
  }
  return out;
}

// E:stochasticbarrier in s = y + ybar: phi' = f(phi) (E:barrierODE), phi(0) = x_dagger,
// with the model's f evaluated on the parameters (alpha, beta) carried as states.
ode::Integrator<3> barrier_integrator(const Params<Interval>& p, const ode::Options& options) {
  ode::Options opt = options;
  opt.positive = {0, 1, 2};
  opt.names = {"phi_dagger", "alpha", "beta"};
  return ode::Integrator<3>(
      [&](const auto& u) {
        Params<ode::Var> q{u[1],
                           u[2],
                           ode::constant(u[0], p.d),
                           ode::constant(u[0], p.v0),
                           ode::constant(u[0], p.x0),
                           ode::constant(u[0], p.y0),
                           ode::constant(u[0], p.tanh2)};
        return std::array{f(q, u[0]), 0.0 * u[1], 0.0 * u[2]};
      },
      opt);
}

// One step of a piece, with the closed form phi_dagger(y) (in w = K0 - y = K1 - s) beside it.
void add_step(const Params<Interval>& p, const BarrierConstants<Interval>& b, int piece,
              const ode::Step<3>& st, BarrierEnclosure& e) {
  BarrierStep bs{piece,
                 st.t,
                 st.enclosure[0],
                 st.end[0],
                 phi_dagger(p, b.K1, st.t),
                 phi_dagger(p, b.K1, Interval(st.t.hi()))};
  e.overlap = e.overlap && bs.enclosure.overlaps(bs.closed_over) && bs.end.overlaps(bs.closed_end);
  e.max_width_ode = std::fmax(e.max_width_ode, bs.end.width());
  e.max_width_closed = std::fmax(e.max_width_closed, bs.closed_end.width());
  e.steps.push_back(bs);
}

// One piece (x_dagger, alpha, beta) = start: its steps up to s = (2 ybar).lo, then on to
// (2 ybar).hi, every one in e.steps (the claims that scan the steps cover [0, (2 ybar).hi], so
// the whole range of s for every parameter of the piece); returns the enclosure of
// phi_dagger(ybar), the hull of the steps over [(2 ybar).lo, (2 ybar).hi].
Interval enclose_piece(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                       const ode::Integrator<3>& integ, const ode::Box<3>& start,
                       BarrierEnclosure& e) {
  const Interval two_ybar = 2.0 * b.ybar;
  const int piece = e.pieces++;
  const ode::Result<3> r = integ.integrate(start, 0.0, two_ybar.lo());
  for (const auto& st : r.steps) add_step(p, b, piece, st, e);
  Interval at = r.end[0];
  bool ok = r.ok;
  std::string why = r.diagnostic;
  if (ok && two_ybar.hi() > two_ybar.lo()) {
    const ode::Result<3> rest = integ.integrate(r.end, two_ybar.lo(), two_ybar.hi());
    for (const auto& st : rest.steps) {
      at = Interval::hull(at, st.enclosure[0]);
      add_step(p, b, piece, st, e);
    }
    ok = rest.ok;
    why = rest.diagnostic;
  }
  if (!ok && e.ok) {
    e.ok = false;
    e.diagnostic = "piece " + std::to_string(piece) + ": " + why;
  }
  return at;
}

}  // namespace

BarrierEnclosure enclose_phi_dagger(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                                    int split, const ode::Options& options, double max_rel) {
  BarrierEnclosure e;
  const ode::Integrator<3> integ = barrier_integrator(p, options);
  e.closed_at_ybar = phi_dagger(p, b.K1, 2.0 * b.ybar);
  bool first = true;
  const bool geometric = max_rel > 0 && b.x_dagger.lo() > 0;
  for (const Interval& x0 :
       geometric ? geometric_pieces(b.x_dagger, max_rel) : pieces_of(b.x_dagger, split)) {
    for (const Interval& a : pieces_of(p.alpha, split)) {
      for (const Interval& be : pieces_of(p.beta, split)) {
        const Interval at = enclose_piece(p, b, integ, {x0, a, be}, e);
        e.at_ybar = first ? at : Interval::hull(e.at_ybar, at);
        first = false;
      }
    }
  }
  if (!e.ok) {
    e.overlap = false;
    e.at_ybar = Interval(0.0, kInf);
    return e;
  }
  e.overlap = e.overlap && e.at_ybar.overlaps(e.closed_at_ybar);
  return e;
}

Verdict verdict_inf_phi_dagger_ge(const Params<Interval>& p, const BarrierEnclosure& e,
                                  const Interval& bound) {
  if (!e.ok) return Verdict::inconclusive;
  for (const auto& st : e.steps) {
    if (!(st.enclosure.lo() > 0 && f(p, st.enclosure).hi() < 0)) return Verdict::inconclusive;
  }
  Interval at = e.closed_at_ybar;
  if (e.at_ybar.overlaps(at)) at = intersect(e.at_ybar, at);
  return verdict_le(bound, at);
}

SupResult sup_abs(const std::function<Interval(const Interval&)>& enclose, double lo, double hi,
                  double lb_max, double rel_tol, long max_boxes, double min_width) {
  auto upper = [&](const Interval& X) { return enclose(X).mag(); };
  auto lower = [&](double m) {
    return m > lb_max ? -std::numeric_limits<double>::infinity() : enclose(Interval(m)).mig();
  };
  return branch_and_bound(upper, lower, Interval(lo, hi), rel_tol, max_boxes, min_width, 0.0);
}

SupResult sup_transition(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                         int derivative, double rel_tol) {
  const Interval ratio = b.ybar / b.varpi;
  const double t_max = std::fmin(1.0, ratio.hi());
  const double lb_max = std::fmin(1.0, ratio.lo());
  const double a = barrier_detail::kRhoTail;
  const int k = derivative;
  const double kfact = k == 1 ? 1.0 : 2.0;
  const Interval scale = k == 1 ? b.varpi : sqr(b.varpi);
  auto pick = [&](const Derivs& d) { return k == 1 ? d.d1 : d.d2; };
  auto enclose = [&](const Interval& T) {
    Interval g = pick(transition_enclosure(p, b, T, b.varpi * T));
    if (T.lo() >= a && T.hi() <= 1 - a) {
      // Phi^(k)(T) in k! c_k(m) + (k+1)! c_{k+1}(T) (T - m); phi^(k) = Phi^(k) / varpi^k.
      const double m = T.mid();
      const Jet<Interval> jm = phi_transition(p, b, Jet<Interval>::variable(Interval(m), k));
      const Jet<Interval> jt = phi_transition(p, b, Jet<Interval>::variable(T, k + 1));
      const Interval natural = kfact * jt[k] / scale;
      const Interval mv = (kfact * jm[k] + (kfact * (k + 1)) * jt[k + 1] * (T - m)) / scale;
      g = intersect(g, intersect(natural, mv));
    }
    return g;
  };
  // Over a parameter box the enclosures keep the width of the box: stop splitting at 2^-14.
  return sup_abs(enclose, 0.0, t_max, lb_max, rel_tol, 200000, is_box(p) ? 0x1p-14 : 0.0);
}

namespace {

// Over a wide parameter box phi_dagger is integrated where its ODE has no parameters: with
// phi = c psi, c = sqrt(beta/alpha), and s = r s', r = sqrt(alpha beta), phi' = f(phi) is
// psi' = -psi^2/(1 + psi^2), the model's f at alpha = beta = 1 (test_barrier checks the law),
// from psi(0) = x_dagger/c up to s' = 2 ybar/r, with the closed form psi - 1/psi = K1/r - s'.
// Lohner's method then carries one state over an interval of initial values instead of three
// over a box (which broke down on wide boxes: phi <= 0 in a step's enclosure). The signs the
// claims read off the steps (psi > 0, f < 0, G' < 0) and the intersection with the closed form
// are the same in both variables. A point scenario (or one whose decimals are ulp-wide
// intervals) keeps the certificate in phi and s.
struct Unit {
  bool on = false;
  Params<Interval> p;            // alpha = beta = 1 when on
  BarrierConstants<Interval> b;  // x_dagger, ybar, phi_lower, varpi, K1, K0, phi_varpi scaled
  Interval c{1.0};               // phi = c psi
};
Unit unit_scaling(const Params<Interval>& p, const BarrierConstants<Interval>& b) {
  Unit u{false, p, b, Interval(1.0)};
  if (!is_wide(p)) return u;
  u.on = true;
  u.c = sqrt(p.beta / p.alpha);
  const Interval r = sqrt(p.alpha * p.beta);
  u.p.alpha = u.p.beta = Interval(1.0);
  u.b.x_dagger = b.x_dagger / u.c;
  u.b.ybar = b.ybar / r;
  u.b.phi_lower = b.phi_lower / u.c;
  u.b.varpi = b.varpi / r;
  u.b.phi_varpi = b.phi_varpi / u.c;
  // psi - 1/psi increases in psi > 0: its range over the initial values, from their ends.
  auto k = [](double x) { return Interval(x) - 1.0 / Interval(x); };
  u.b.K1 = Interval::hull(k(u.b.x_dagger.lo()), k(u.b.x_dagger.hi()));
  u.b.K0 = u.b.K1 - u.b.ybar;
  return u;
}

// What the claims of the barrier certificate share: the parameter box, the constants, the
// enclosure of phi_dagger (E:stochasticbarrier computes it) and the values derived from it.
struct BarrierCtx {
  Params<Interval> p;
  BarrierConstants<Interval> b;
  ode::Options options;
  std::string constants_why;  // why the constants were not enclosed, if they were not
  Unit u;                     // the variables of the integration (unit_scaling)
  BarrierEnclosure e;         // in u's variables; not ok unless E:stochasticbarrier encloses it
  Interval phi_at_0, fpb, K0p, K1p, K2p;
  // L:phiprops: rho' <= 0 on a cover of [0, 1]; phi(ybar).
  bool rho_nonincreasing = true, flat_inside = false;
  double sup_rho_prime = -kInf;
  Interval inf_phi;
  // E:phibds (whole unless enclosed).
  SupResult s1, s2;
  Interval K1phi = Interval::whole(), K2phi = Interval::whole(), K2left;
  double argleft = 0;

  // phi_dagger(ybar), the minimum on [-ybar, ybar]: both enclosures are valid (in u's
  // variables, so times c).
  Interval psi_min() const {
    Interval m = e.closed_at_ybar;
    if (e.ok && e.at_ybar.overlaps(e.closed_at_ybar)) m = intersect(e.at_ybar, m);
    return m;
  }
  Interval to_phi(const Interval& psi) const { return u.on ? u.c * psi : psi; }
  Interval phi_min() const { return to_phi(psi_min()); }
  // E:barrierbounds: K_phi_dagger_0 = x_dagger (decreasing, positive), K_phi_dagger_1 =
  // abs(f(x_dagger)) (|f| increasing on (0, inf)), K_phi_dagger_2 by branch and bound over
  // values (computed once, after the enclosure of phi_dagger).
  Interval K0d() const { return b.x_dagger; }
  Interval K1d() const { return -f(p, b.x_dagger); }
  // Over a wide box in u's variables, where f' f = (f' f)_{1,1}(psi)/(alpha sqrt(alpha beta))
  // and the paper's fprime_bound_paper/alpha scales alike: K2d_unit against fpb_unit is the
  // comparison for every parameter (E:barrierbounds).
  const Interval& K2d_unit() {
    if (!K2d_) {
      const Interval m = psi_min();
      const Interval& xd = u.b.x_dagger;
      K2d_ = enclosure_or_whole(
          [&] { return sup_second_over_values(u.p, m.lo(), xd.hi(), m.hi(), xd.lo(), &arg2); });
    }
    return *K2d_;
  }
  Interval K2d() { return u.on ? K2d_unit() / (p.alpha * sqrt(p.alpha * p.beta)) : K2d_unit(); }
  double arg2 = 0;

 private:
  std::optional<Interval> K2d_;
};

// The constants over the whole box, or over pieces of it where a formula's domain needs;
// [-inf, inf] where even that fails (every claim is then inconclusive).
BarrierCtx barrier_context(const Scenario& s, const ode::Options& options) {
  BarrierCtx x;
  x.p = s.enclosure();
  x.options = options;
  x.b = enclose_over_pieces(
            x.p, [](const Params<Interval>& q) { return barrier_constants(q); },
            [](const auto& a, const auto& c) { return hull(a, c); }, &x.constants_why)
            .value_or(BarrierConstants<Interval>{
                Interval::whole(), Interval::whole(), Interval::whole(), Interval::whole(),
                Interval::whole(), Interval::whole(), Interval::whole()});
  x.u = unit_scaling(x.p, x.b);
  x.e.ok = false;
  x.e.diagnostic = "phi_dagger was not enclosed";
  x.e.at_ybar = x.e.closed_at_ybar = Interval(0.0, kInf);
  const Params<Interval>& p = x.p;
  const BarrierConstants<Interval>& b = x.b;
  x.phi_at_0 = enclosure_or_whole([&] { return phi_dagger(p, b.K1, b.ybar); });
  x.fpb = fprime_bound_paper(p);
  x.K0p = b.x_dagger + 2.0 * b.ybar / p.alpha;
  x.K1p = 1.0 / p.alpha;
  x.K2p = x.fpb / p.alpha;
  for (int i = 0; i < 512; ++i) {
    const Interval T(i / 512.0, (i + 1) / 512.0);
    const Derivs r = rho_enclosure(T);
    x.sup_rho_prime = std::fmax(x.sup_rho_prime, r.d1.hi());
    x.rho_nonincreasing = x.rho_nonincreasing && r.d1.hi() <= 0;
  }
  // varpi = (alpha v0/2)/(alpha + 4 beta/phi_lower^2) < v0/2 for every parameter, a bound
  // that does not widen with the box as the quotient's enclosure does.
  x.flat_inside = std::fmin(b.varpi.hi(), (p.v0 / 2.0).hi()) <= b.ybar.lo();
  x.inf_phi = x.flat_inside ? b.phi_varpi
                            : enclosure_or_whole([&] { return phi_enclosure(p, b, b.ybar).value; });
  return x;
}

Claim claim_integrator_vs_closed_form(BarrierCtx& x, const ClaimUses&) {
  // In u's variables one state: its initial values cut into pieces 2^-7 wide, relatively,
  // and steps no longer than 1/2 (a longer one, to the lower end of a wide 2 ybar/r, left an
  // end enclosure 4 times the set's width, from which the integration broke down).
  ode::Options options = x.options;
  if (x.u.on) options.h_max = std::fmin(options.h_max, 0.5);
  const BarrierEnclosure& e = x.e =
      enclose_phi_dagger(x.u.p, x.u.b, 4, options, x.u.on ? 0x1p-7 : 0.0);
  Claim cl;
  cl.id = "E:stochasticbarrier";
  cl.method =
      "validated Taylor integration (ode.hpp: order " +
      std::to_string(x.options.effective_order()) +
      ", high-order a-priori enclosure, Lohner QR) of phi' = f(phi), phi(-ybar) = x_dagger, "
      "in s = y + ybar, driven by the model's f; independently the closed form "
      "((K0 - y) + sqrt((K0 - y)^2 + 4 alpha beta))/(2 alpha) on every step. Over a wide "
      "parameter box in psi = phi sqrt(alpha/beta), s' = s/sqrt(alpha beta), where the ODE is "
      "the model's at alpha = beta = 1 (one state over an interval of initial values)";
  cl.statement =
      "the integrator's enclosure of phi_dagger and the closed form intersect on every step "
      "of [-ybar, ybar] (over the step and at its end)";
  cl.details = {{"steps", e.steps.size()},
                {"pieces", e.pieces},
                {"max_width_integrator", e.max_width_ode},
                {"max_width_closed_form", e.max_width_closed},
                {"integrator_diagnostic", e.diagnostic}};
  if (!e.ok) {
    cl.verdict = Verdict::inconclusive;
  } else if (!e.overlap) {
    cl.verdict = Verdict::refuted;
  } else {
    cl.verdict = Verdict::proved;
    cl.statement += "; largest width at a step end: integrator " + fmt_short(e.max_width_ode) +
                    ", closed form " + fmt_short(e.max_width_closed);
  }
  return cl;
}

Claim claim_defined_decreasing(BarrierCtx& x, const ClaimUses&) {
  const Params<Interval>& p = x.p;
  Claim cl;
  cl.id = "L:stochasticbarrier";
  cl.statement = "phi_dagger is defined on all of R and decreasing";
  cl.method =
      "alpha, beta > 0 on the whole parameter box, so (K0 - y)^2 + 4 alpha beta > 0 and the "
      "closed form is a positive smooth solution on R, unique since f is Lipschitz "
      "(E:fprimebound), with phi_dagger' = -1/(alpha + beta/phi^2) < 0; on [-ybar, ybar] "
      "every validated step enclosure has phi > 0 and f(phi) < 0";
  bool ok = p.alpha.lo() > 0 && p.beta.lo() > 0 && x.e.ok;
  double sup_f = -kInf;
  double inf_phi = kInf;
  for (const auto& st : x.e.steps) {
    sup_f = std::fmax(sup_f, f(x.u.p, st.enclosure).hi());
    inf_phi = std::fmin(inf_phi, st.enclosure.lo());
  }
  ok = ok && sup_f < 0 && inf_phi > 0;
  cl.margin = Interval(-sup_f);
  cl.details = {{"sup_phi_dagger_prime_over_steps", sup_f}, {"inf_phi_dagger_over_steps", inf_phi}};
  cl.verdict = ok ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

Claim claim_lowerbarrier(BarrierCtx& x, const ClaimUses& u) {
  Claim cl;
  cl.id = "E:lowerbarrier";
  cl.statement =
      "phi_dagger(y) > (1/x_dagger + (y + ybar)/beta)^-1 for y in (-ybar, ybar], with "
      "equality at y = -ybar";
  cl.method =
      "G(s) = 1/phi_dagger - 1/x_dagger - s/beta (s = y + ybar) has G(0) = 0 and G'(s) = "
      "-alpha phi^2/(beta (alpha phi^2 + beta)), enclosed over every validated step: "
      "G' < 0 on [0, 2 ybar], so G < 0 for s > 0";
  bool ok = x.e.ok && u.proved("L:stochasticbarrier");
  double sup_g = -kInf;
  double min_gap = kInf;
  bool refuted = false;
  // In u's variables (the same signs; the bound is the same in psi = phi/c, s' = s/r).
  const Params<Interval>& q = x.u.p;
  for (const auto& st : x.e.steps) {
    const Interval ph = st.enclosure;
    const Interval gp = -q.alpha * sqr(ph) / (q.beta * (q.alpha * sqr(ph) + q.beta));
    sup_g = std::fmax(sup_g, gp.hi());
    const Interval bound = 1.0 / (1.0 / x.u.b.x_dagger + Interval(st.s.hi()) / q.beta);
    const Interval end = st.end.overlaps(st.closed_end) ? intersect(st.end, st.closed_end) : st.end;
    const Interval gap = end - bound;
    min_gap = std::fmin(min_gap, gap.lo());
    refuted = refuted || gap.hi() < 0;
  }
  ok = ok && sup_g < 0;
  cl.margin = x.phi_min() - x.b.phi_lower;  // the gap at y = ybar
  cl.details = {{"sup_G_prime", sup_g}, {"min_gap_at_step_ends", min_gap}};
  cl.verdict = refuted ? Verdict::refuted : ok ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

Claim claim_philowerbound(BarrierCtx& x, const ClaimUses& u) {
  Claim cl;
  cl.id = "E:philowerbound";
  cl.statement = "inf_{abs(y) <= ybar} phi_dagger(y) = phi_dagger(ybar) >= phi_lower";
  cl.method =
      "phi_dagger decreasing (L:stochasticbarrier), so the inf is phi_dagger(ybar), enclosed "
      "by the integrator and by the closed form (intersection) and compared with phi_lower; "
      "or E:lowerbarrier at y = ybar, whose right-hand side is exactly phi_lower (this holds "
      "for every parameter of a box)";
  cl.margin = x.phi_min() - x.b.phi_lower;
  cl.details = {{"phi_dagger_at_ybar_integrator", interval_pair(x.to_phi(x.e.at_ybar))},
                {"phi_dagger_at_ybar_closed_form", interval_pair(x.to_phi(x.e.closed_at_ybar))},
                {"phi_lower", interval_pair(x.b.phi_lower)}};
  const Verdict direct = verdict_inf_phi_dagger_ge(x.u.p, x.e, x.u.b.phi_lower);
  const bool via_barrier = u.proved("E:lowerbarrier");
  cl.verdict = direct == Verdict::refuted ? direct
               : (u.proved("L:stochasticbarrier") && (direct == Verdict::proved || via_barrier))
                   ? Verdict::proved
                   : Verdict::inconclusive;
  if (cl.verdict == Verdict::refuted) cl.witness = {{"y", "ybar"}};
  return cl;
}

Claim claim_barrierbounds(BarrierCtx& x, const ClaimUses& u) {
  const Params<Interval>& p = x.p;
  const Interval K0d = x.K0d(), K1d = x.K1d(), K2d = x.K2d();
  Claim cl;
  cl.id = "E:barrierbounds";
  cl.statement =
      "on [-ybar, ybar]: abs(phi_dagger) <= K_phi_dagger_0, abs(phi_dagger') <= K_phi_dagger_1, "
      "abs(phi_dagger'') <= K_phi_dagger_2 (hi ends: " +
      fmt_upper(K0d.hi(), 6) + ", " + fmt_upper(K1d.hi(), 6) + ", " + fmt_upper(K2d.hi(), 6) +
      "), each below the paper's x_dagger + 2 ybar/alpha, 1/alpha, fprime_bound_paper/alpha (" +
      fmt_upper(x.K0p.hi(), 6) + ", " + fmt_upper(x.K1p.hi(), 6) + ", " + fmt_upper(x.K2p.hi(), 6) +
      ")";
  cl.method =
      "sup abs(phi_dagger) = phi_dagger(-ybar) = x_dagger (decreasing and positive); sup "
      "abs(f(phi)) at phi = x_dagger, since d abs(f)/dphi = 2 beta phi/(alpha phi^2 + beta)^2 > 0 "
      "(checked on the value range); sup f'(phi) f(phi) over the value range [phi_dagger(ybar), "
      "x_dagger] by branch and bound (mean-value form)";
  const Interval range(x.phi_min().lo(), x.b.x_dagger.hi());
  const Interval slope = 2.0 * p.beta * range / sqr(p.alpha * sqr(range) + p.beta);
  const bool mono = slope.lo() > 0;
  // Over a wide box each bound against the paper's for every parameter: K0p - K0d = 2 ybar/
  // alpha; K1d/K1p = abs(f_{1,1}(psi0)) (f = f_{1,1}(psi)/alpha), increasing in psi0 (mono),
  // so at most its value at the upper end of psi0 = x_dagger/c; K2d/K2p in u's variables.
  const bool on = x.u.on;
  const Interval fpb_unit = fprime_bound_paper(x.u.p);
  const Interval K1d_unit = -f(x.u.p, Interval(x.u.b.x_dagger.hi()));
  const Verdict v0 = on ? verdict_le(Interval(0.0), 2.0 * x.b.ybar / p.alpha)
                        : verdict_le(K0d, x.K0p),
                v1 = on ? verdict_le(K1d_unit, Interval(1.0)) : verdict_le(K1d, x.K1p),
                v2 = on ? verdict_le(x.K2d_unit(), fpb_unit) : verdict_le(K2d, x.K2p);
  cl.margin = on ? (fpb_unit - x.K2d_unit()) / (p.alpha * sqrt(p.alpha * p.beta)) : x.K2p - K2d;
  cl.details = {{"K_paper", {interval_pair(x.K0p), interval_pair(x.K1p), interval_pair(x.K2p)}},
                {"ratio_paper_to_certified",
                 {ratio_pair(x.K0p, K0d), ratio_pair(x.K1p, K1d), ratio_pair(x.K2p, K2d)}},
                {"argmax_phi_second_value", x.arg2}};
  if (v0 == Verdict::refuted || v1 == Verdict::refuted || v2 == Verdict::refuted) {
    cl.verdict = Verdict::refuted;
  } else {
    const bool all = u.proved("L:stochasticbarrier") && mono && finite(K2d) &&
                     v0 == Verdict::proved && v1 == Verdict::proved && v2 == Verdict::proved;
    cl.verdict = all ? Verdict::proved : Verdict::inconclusive;
  }
  return cl;
}

Claim claim_phiprops(BarrierCtx& x, const ClaimUses& u) {
  Claim cl;
  cl.id = "L:phiprops";
  cl.statement = "phi is nonincreasing and inf_{abs(y) <= ybar} phi(y) = phi(ybar) >= phi_lower";
  cl.method =
      "phi' = rho phi_dagger' + (rho'/varpi)(phi_dagger - phi_dagger(varpi)) "
      "(E:barrierderivatives) with rho in [0, 1], rho' <= 0 (enclosed on 512 boxes covering "
      "[0, 1], tails by explicit bounds), phi_dagger' < 0 and phi_dagger - phi_dagger(varpi) "
      ">= 0 on [0, varpi] (phi_dagger decreasing); phi(ybar) enclosed";
  cl.margin = x.inf_phi - x.b.phi_lower;
  cl.details = {{"sup_rho_prime_over_cover", x.sup_rho_prime},
                {"phi_at_ybar", interval_pair(x.inf_phi)},
                {"varpi_below_ybar", x.flat_inside}};
  // With varpi <= ybar: inf phi = phi_dagger(varpi) >= phi_dagger(ybar) >= phi_lower
  // (E:philowerbound), for every parameter; otherwise phi(ybar) is compared directly.
  const Verdict v = verdict_le(x.b.phi_lower, x.inf_phi);
  const bool structural = x.flat_inside && u.proved("E:philowerbound");
  cl.verdict = v == Verdict::refuted                                       ? v
               : !(u.proved("L:stochasticbarrier") && x.rho_nonincreasing) ? Verdict::inconclusive
               : structural                                                ? Verdict::proved
                                                                           : v;
  return cl;
}

Claim claim_phibarder(BarrierCtx& x, const ClaimUses& u) {
  Claim cl;
  cl.id = "E:phibarder";
  cl.statement = std::string("phi'(y) = -1/(alpha + beta/phi(y)^2) on [-ybar, 0] and ") +
                 (x.flat_inside ? "phi'(y) = 0 on [varpi_dagger, ybar]"
                                : "the flat part [varpi_dagger, ybar] may be empty");
  cl.method =
      "rho = 1 on (-inf, 0] and rho = 0 on [1, inf) by definition, so phi = phi_dagger on "
      "[-ybar, 0], where phi_dagger' = f(phi_dagger) = -1/(alpha + beta/phi^2) since phi > 0 "
      "(L:stochasticbarrier), and phi = phi_dagger(varpi) on [varpi, inf); checked: both sides "
      "of the formula intersect on every validated step of [-ybar, 0]";
  bool ok = u.proved("L:stochasticbarrier");
  const Params<Interval>& q = x.u.p;
  for (const auto& st : x.e.steps) {
    if (st.s.lo() > x.u.b.ybar.hi()) continue;  // s = y + ybar > ybar: y > 0
    const Interval ph = st.enclosure;
    ok = ok && f(q, ph).overlaps(-1.0 / (q.alpha + q.beta / sqr(ph)));
  }
  const Derivs left = rho_enclosure(Interval(-1.0, 0.0));
  const Derivs right = rho_enclosure(Interval(1.0, 2.0));
  ok = ok && left.value.is_point() && left.value.lo() == 1 && left.d1.mag() == 0 &&
       right.value.mag() == 0 && right.d1.mag() == 0;
  cl.verdict = ok ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

Claim claim_phibds(BarrierCtx& x, const ClaimUses& u) {
  const Params<Interval>& p = x.p;
  const BarrierConstants<Interval>& b = x.b;
  x.s1 = sup_transition(p, b, 1);
  x.s2 = sup_transition(p, b, 2);
  x.K2left = sup_second_over_values(p, x.phi_at_0.lo(), b.x_dagger.hi(), x.phi_at_0.hi(),
                                    b.x_dagger.lo(), &x.argleft);
  const Interval K1d = x.K1d();
  x.K1phi = Interval(std::fmax(K1d.lo(), x.s1.value.lo()), std::fmax(K1d.hi(), x.s1.value.hi()));
  x.K2phi = Interval(std::fmax(x.K2left.lo(), x.s2.value.lo()),
                     std::fmax(x.K2left.hi(), x.s2.value.hi()));
  Claim cl;
  cl.id = "E:phibds";
  cl.statement =
      "on [-ybar, ybar]: abs(phi) <= K_phi_0 = x_dagger, abs(phi') <= K_phi_1, abs(phi'') <= "
      "K_phi_2 (hi ends: " +
      fmt_upper(b.x_dagger.hi(), 6) + ", " + fmt_upper(x.K1phi.hi(), 6) + ", " +
      fmt_upper(x.K2phi.hi(), 6) + ")";
  cl.method =
      "abs(phi) <= phi(-ybar) = x_dagger (L:phiprops); on [-ybar, 0] phi = phi_dagger "
      "(E:barrierbounds, branch and bound over the values [phi_dagger(0), x_dagger]); on the "
      "transition [0, varpi] branch and bound in t = y/varpi with the mean-value form from "
      "order-3 jets of phi_transition, intersected with E:barrierderivatives evaluated with "
      "rigorous rho, rho', rho'' (tails near t = 0, 1 by explicit bounds); 0 on [varpi, ybar]. " +
      std::to_string(x.s1.boxes + x.s2.boxes) + " boxes";
  cl.details = {{"sup_abs_phi_prime_transition", interval_pair(x.s1.value)},
                {"argmax_t_phi_prime", x.s1.argmax},
                {"sup_abs_phi_second_transition", interval_pair(x.s2.value)},
                {"argmax_t_phi_second", x.s2.argmax},
                {"sup_abs_phi_second_left", interval_pair(x.K2left)},
                {"converged", x.s1.converged && x.s2.converged}};
  const bool ok =
      u.proved("L:stochasticbarrier") && x.rho_nonincreasing && finite(x.K1phi) && finite(x.K2phi);
  cl.verdict = ok ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

// The claims in the order of the certificate, each with the claims it uses: the paper's
// (blueprint/labels.json) that are computed, and beyond them those the verdict reads.
const std::vector<ClaimRule<BarrierCtx>>& barrier_rules() {
  static const std::string decreasing =
      "L:stochasticbarrier: the verdict reads that phi_dagger is decreasing";
  static const std::vector<ClaimRule<BarrierCtx>> rules = {
      {{"E:stochasticbarrier", {}, ""}, claim_integrator_vs_closed_form},
      {{"L:stochasticbarrier", {"E:stochasticbarrier", "E:fbound", "E:fprimebound"}, ""},
       claim_defined_decreasing},
      {{"E:philowerbound", {"L:stochasticbarrier", "E:lowerbarrier"}, ""}, claim_philowerbound},
      {{"E:lowerbarrier", {"L:stochasticbarrier"}, decreasing}, claim_lowerbarrier},
      {{"E:barrierbounds", {"L:stochasticbarrier", "E:fbound", "E:fprimebound"}, ""},
       claim_barrierbounds},
      {{"L:phiprops", {"L:stochasticbarrier", "E:philowerbound", "E:lowerbarrier"}, ""},
       claim_phiprops},
      {{"E:phibarder", {"L:phiprops", "L:stochasticbarrier"}, decreasing}, claim_phibarder},
      {{"E:phibds", {"L:phiprops", "E:barrierbounds", "L:stochasticbarrier"}, decreasing},
       claim_phibds},
  };
  return rules;
}

std::vector<Constant> barrier_constant_list(BarrierCtx& x) {
  return {
      {"phi_dagger_min", x.phi_min(),
       "sharp min of phi_dagger on [-ybar, ybar] = phi_dagger(ybar)"},
      {"K_phi_dagger_0", x.K0d(),
       "sup abs(phi_dagger) on [-ybar, ybar] = x_dagger (E:barrierbounds)"},
      {"K_phi_dagger_1", x.K1d(), "sup abs(phi_dagger') = abs(f(x_dagger)) (E:barrierbounds)"},
      {"K_phi_dagger_2", x.K2d(), "sup abs(phi_dagger'') (E:barrierbounds), branch and bound"},
      {"K_phi_0", x.b.x_dagger, "sup abs(phi) on [-ybar, ybar] = x_dagger (E:phibds)"},
      {"K_phi_1", x.K1phi, "sup abs(phi') on [-ybar, ybar] (E:phibds)"},
      {"K_phi_2", x.K2phi, "sup abs(phi'') on [-ybar, ybar] (E:phibds), branch and bound"},
  };
}

std::vector<std::string> barrier_findings(BarrierCtx& x) {
  const Interval phi_min = x.phi_min();
  const Interval K0d = x.K0d(), K1d = x.K1d(), K2d = x.K2d();
  return {"Sharpness of E:philowerbound: phi_dagger_min = " + fmt_interval(phi_min) +
              " against phi_lower = " + fmt_interval(x.b.phi_lower) + ", ratio " +
              fmt_ratio(phi_min, x.b.phi_lower) + ".",
          "E:lowerbarrier holds with equality at y = -ybar (both sides equal x_dagger); the strict "
          "inequality holds on (-ybar, ybar], which is what the proof of L:stochasticbarrier uses.",
          "E:barrierbounds: the paper's bounds x_dagger + 2 ybar/alpha, 1/alpha, "
          "fprime_bound_paper/alpha are " +
              fmt_ratio(x.K0p, K0d) + ", " + fmt_ratio(x.K1p, K1d) + ", " + fmt_ratio(x.K2p, K2d) +
              " times the certified sups.",
          "E:phibds: the transition of phi has width varpi_dagger = " + fmt_interval(x.b.varpi) +
              ", so phi'' reaches " + fmt_interval(x.K2phi) +
              " there (sup abs(phi_dagger'') is only " + fmt_interval(K2d) + ")."};
}

// The steps of the first piece (the only one for a point scenario): JSON, table, figure.
void add_integrator_steps(const BarrierCtx& x, Certificate& c) {
  const BarrierEnclosure& e = x.e;
  nlohmann::json steps = nlohmann::json::array();
  std::ostringstream md;
  md << "## phi_dagger: validated integrator against the closed form\n\n"
     << e.steps.size() << " steps over s = y + ybar in [0, 2 ybar] (" << e.pieces
     << " piece(s) of the parameter box); largest width at a step end: integrator "
     << fmt_short(e.max_width_ode) << ", closed form " << fmt_short(e.max_width_closed)
     << "; every step's enclosures intersect: " << (e.overlap ? "yes" : "**no**") << "."
     << (x.u.on ? " Over this wide parameter box the steps are in s' = s/sqrt(alpha beta) and "
                  "psi = phi sqrt(alpha/beta), where the ODE has no parameters."
                : "")
     << "\n\n";
  md << "| y at step end | integrator | closed form |\n|---|---|---|\n";
  for (const auto& st : e.steps) {
    if (st.piece != 0) break;
    steps.push_back({{"s", interval_pair(st.s)},
                     {"enclosure", interval_pair(st.enclosure)},
                     {"end", interval_pair(st.end)},
                     {"closed_form_end", interval_pair(st.closed_end)}});
    md << "| " << fmt_short((Interval(st.s.hi()) - x.u.b.ybar).mid()) << " | "
       << fmt_interval(st.end) << " | " << fmt_interval(st.closed_end) << " |\n";
  }
  md << "\n";
  c.extra["integrator_steps"] = steps;
  c.extra["max_width_integrator"] = e.max_width_ode;
  c.extra["max_width_closed_form"] = e.max_width_closed;
  c.markdown_extra = md.str();
}

}  // namespace

std::vector<ClaimDecl> barrier_claim_decls() {
  return declarations(barrier_rules());
}

Certificate certify_barrier(const Scenario& s, const ode::Options& options) {
  BarrierCtx x = barrier_context(s, options);
  Certificate c;
  c.proof = "barrier";
  c.scenario = s;
  c.claims = run_claims(barrier_rules(), x);
  if (!x.constants_why.empty()) {
    for (Claim& cl : c.claims) cl.details["constants_not_enclosed"] = x.constants_why;
  }
  c.constants = barrier_constant_list(x);
  c.findings = barrier_findings(x);
  add_integrator_steps(x, c);
  return c;
}

namespace {

// barrier-curves.dat: phi_dagger, phi and the lower bounds at the midpoint parameters.
void write_barrier_curves(const Params<double>& p, const BarrierConstants<double>& b,
                          const std::filesystem::path& dir) {
  std::ostringstream d;
  d.precision(17);
  d << "# y phi_dagger phi phi_lower lower_barrier (midpoint parameters, double)\n";
  const int n = 2000;
  for (int i = 0; i <= n; ++i) {
    const double y = -b.ybar + 2 * b.ybar * i / n;
    d << y << " " << phi_dagger(p, b.K0, y) << " " << phi(p, b, y) << " " << b.phi_lower << " "
      << 1.0 / (1.0 / b.x_dagger + (y + b.ybar) / p.beta) << "\n";
  }
  write_file_atomic(dir / "barrier-curves.dat", d.str());
}

// barrier-widths.dat: the widths of the integrator's and the closed form's enclosures.
void write_barrier_widths(const Certificate& c, const BarrierConstants<double>& b,
                          const std::filesystem::path& dir) {
  std::ostringstream d;
  d.precision(17);
  d << "# y width_integrator width_closed_form (at the step ends)\n";
  for (const auto& st : c.extra.value("integrator_steps", nlohmann::json::array())) {
    const double s_end = st["s"][1].get<double>();
    const double wi = st["end"][1].get<double>() - st["end"][0].get<double>();
    const double wc =
        st["closed_form_end"][1].get<double>() - st["closed_form_end"][0].get<double>();
    d << s_end - b.ybar << " " << std::fmax(wi, 1e-18) << " " << std::fmax(wc, 1e-18) << "\n";
  }
  write_file_atomic(dir / "barrier-widths.dat", d.str());
}

}  // namespace

void write_barrier(const Certificate& c, const std::filesystem::path& dir) {
  Certificate out = c;
  const Params<double> p = midpoint(out.scenario.enclosure());
  const BarrierConstants<double> b = barrier_constants(p);
  write_barrier_curves(p, b, dir);
  write_barrier_widths(c, b, dir);
  const std::string script =
      "set terminal pngcairo size 900,900 noenhanced\n"
      "set output 'barrier.png'\n"
      "set multiplot layout 2,1\n"
      "set title 'Barrier: phi_dagger, flattened phi and the lower bounds'\n"
      "set xlabel 'y'\nset key top right\nset yrange [0:*]\n"
      "plot 'barrier-curves.dat' u 1:2 w l lw 2 t 'phi_dagger', '' u 1:3 w l lw 2 dt 2 t 'phi', "
      "'' u 1:5 w l t 'E:lowerbarrier bound', '' u 1:4 w l t 'phi_lower'\n"
      "set title 'Enclosure widths of phi_dagger at the step ends'\n"
      "set logscale y\nset format y '%.0e'\nset yrange [*:*]\n"
      "plot 'barrier-widths.dat' u 1:2 w lp t 'validated integrator', '' u 1:3 w lp t 'closed "
      "form'\n"
      "unset multiplot\n";
  write_file_atomic(dir / "barrier.gp", script);
  const FigureOutcome fig = run_gnuplot(dir, "barrier.gp", "barrier.png");
  out.markdown_extra +=
      "## Figure\n\n" +
      (fig.drawn
           ? std::string(
                 "![phi_dagger, phi, the lower bounds and the enclosure widths](barrier.png)\n\n")
           : "Not drawn: " + fig.note + "\n\n") +
      "Data: `barrier-curves.dat`, `barrier-widths.dat`; script: `barrier.gp`.\n\n";
  write_certificate(out, dir);
}

}  // namespace ovm
