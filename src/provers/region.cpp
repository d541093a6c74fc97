#include "ovm/provers/region.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/certificates/guard.hpp"
#include "ovm/certificates/part_claims.hpp"
#include "ovm/io/progress.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/parallel.hpp"
#include "ovm/provers/prover.hpp"

namespace ovm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using J = Jet<Interval>;

// The danger region {x_min <= x <= phi(y), |y| <= ybar} of one parameter box.
struct Danger {
  const Params<Interval>& p;
  BarrierConstants<Interval> b;
  Interval x_min;  // phi_lower / 2
};

// d digamma/dx over X x Y, given phi' over Y (an order-1 jet in x).
Interval digamma_dx(const Params<Interval>& p, const Interval& X, const Interval& Y,
                    const Interval& phi_prime) {
  return digamma_from(p, J::variable(X, 1), J(Y), J(phi_prime))[1];
}
// d digamma/dy over X x Y, given phi' and phi'' over Y (phi' as an order-1 jet in y).
Interval digamma_dy(const Params<Interval>& p, const Interval& X, const Interval& Y,
                    const Derivs& phi) {
  J phi_prime(phi.d1, 1);
  phi_prime[1] = phi.d2;
  return digamma_from(p, J(X), J::variable(Y, 1), phi_prime)[1];
}
bool is_point(const Params<Interval>& p) {
  return p.alpha.is_point() && p.beta.is_point() && p.d.is_point() && p.v0.is_point() &&
         p.x0.is_point() && p.y0.is_point();
}
bool has_sign(const Interval& x) {
  return x.lo() >= 0 || x.hi() <= 0;
}

// y <= 0, where phi = phi_dagger and phi' = f(phi) < 0 (E:phibarder). There d digamma/dx =
// -phi'(y) (P''(x) - 2 beta y/x^3) > 0 (proved below on a cover of [-ybar, 0]), so the sup over the
// section [x_min, phi(y)] is at x = phi(y), where digamma = -f(phi) P'(phi) (the y terms
// cancel since -f(phi) (alpha + beta/phi^2) = 1). phi_dagger maps [-ybar, 0] onto
// [phi_dagger(0), x_dagger], so the sup is a one-dimensional one over these values.
Region2dMaximum left_part(const Danger& r, double lb, double abs_tol, long max_boxes) {
  const Params<Interval>& p = r.p;
  Region2dMaximum m;
  const Interval phi_0 = phi_dagger(p, r.b.K0, Interval(0.0));
  const Interval values(phi_0.lo(), r.b.x_dagger.hi());
  const Interval section(r.x_min.lo(), r.b.x_dagger.hi());
  // d digamma/dx > 0 on 64 slices of [-ybar, 0], bisected where the test fails.
  const int slices = 64;
  const double y_lo = -r.b.ybar.hi();
  std::vector<Interval> todo;
  for (int i = slices; i-- > 0;) {
    todo.emplace_back(y_lo + (0.0 - y_lo) * i / slices,
                      i + 1 == slices ? 0.0 : y_lo + (0.0 - y_lo) * (i + 1) / slices);
  }
  for (int tests = 0; !todo.empty(); ++tests) {
    const Interval Y = todo.back();
    todo.pop_back();
    const Interval slope = digamma_dx(p, section, Y, phi_enclosure(p, r.b, Y).d1);
    if (slope.lo() > 0) continue;
    const double mid = Y.mid();
    if (tests < 4096 && mid > Y.lo() && mid < Y.hi()) {
      todo.emplace_back(mid, Y.hi());
      todo.emplace_back(Y.lo(), mid);
      continue;
    }
    // Not proved increasing in x on Y: no bound from this part.
    m.value = Interval(-kInf, kInf);
    m.worst_x_lo = section.lo();
    m.worst_x_hi = section.hi();
    m.worst_y_lo = Y.lo();
    m.worst_y_hi = Y.hi();
    return m;
  }
  auto G = [&](const auto& phi) {
    using S = std::decay_t<decltype(phi)>;
    return digamma_from(p, phi, S(0.0), f(p, phi));
  };
  // Attained: phi in [phi_dagger(0), x_dagger] for every parameter, and in the section.
  const double inner_lo = std::fmax(phi_0.hi(), r.x_min.hi()), inner_hi = r.b.x_dagger.lo();
  auto upper = [&](const Interval& X) {
    const auto [gx, slope] = value_and_slope(G, X);
    const double c = X.mid();
    return std::fmin(gx.hi(), (G(Interval(c)) + slope * (X - c)).hi());
  };
  auto lower = [&](double phi) {
    return phi < inner_lo || phi > inner_hi ? -kInf : G(Interval(phi)).lo();
  };
  const double rel_tol = std::isfinite(lb) && lb != 0 ? abs_tol / std::fabs(lb) : 1e-10;
  // Over a parameter box lo and hi cannot meet: stop splitting at 2^-12 of the value range.
  const double min_width = is_point(p) ? 0.0 : values.width() * 0x1p-12;
  const MaximumResult s = branch_and_bound(upper, lower, values, rel_tol, max_boxes, min_width, lb);
  m.value = s.value;
  m.boxes = s.boxes;
  m.converged = s.converged;
  if (s.argmax >= inner_lo && s.argmax <= inner_hi) {
    m.attained = lower(s.argmax);
    m.argmax_x = s.argmax;
    // The y with phi_dagger(y) = phi: alpha phi - beta/phi = K0 - y (E:stochasticbarrier).
    m.argmax_y = std::fmin((r.b.K0 - (p.alpha * s.argmax - p.beta / s.argmax)).mid(), 0.0);
  }
  m.worst_x_lo = values.lo();
  m.worst_x_hi = values.hi();
  m.worst_y_lo = -r.b.ybar.hi();
  m.worst_y_hi = 0.0;
  return m;
}

// The transition 0 <= y <= varpi in t = y/varpi in [t.lo, t.hi] (a slice of [0, 1]), by
// branch and bound in (x, t): x-sections clipped to the enclosure of phi; where d digamma/dx
// has a sign the bound is taken at the x-edge, and where d digamma/dt = varpi d digamma/dy
// has one at the t-edge; otherwise the mean-value form in t about the centre.
Region2dMaximum transition_part(const Danger& r, const Interval& t_slice, double lb, double abs_tol,
                                long max_boxes) {
  const Params<Interval>& p = r.p;
  const BarrierConstants<Interval>& b = r.b;
  auto y_of = [&](const Interval& T) -> std::optional<Interval> {
    const Interval Y = b.varpi * T;
    if (Y.lo() > b.ybar.hi()) return std::nullopt;
    return Interval(Y.lo(), std::fmin(Y.hi(), b.ybar.hi()));
  };
  auto bound = [&](const Interval& X0, const Interval& T) {
    BoxBound out;
    const std::optional<Interval> Y = y_of(T);
    if (!Y) {
      out.empty = true;
      return out;
    }
    const Derivs ph = transition_enclosure(p, b, T, *Y);
    if (ph.value.hi() < r.x_min.lo() || X0.lo() > ph.value.hi()) {
      out.empty = true;
      return out;
    }
    const Interval X = intersect(X0, Interval(r.x_min.lo(), ph.value.hi()));
    out.x = X;
    const Interval natural = digamma_from(p, X, *Y, ph.d1);
    // x: the sup over X lies on the edge where d digamma/dx has a sign.
    Interval Xe = X;
    const Interval sx = X.is_point() ? Interval(0.0) : digamma_dx(p, X, *Y, ph.d1);
    if (!X.is_point() && has_sign(sx)) {
      Xe = Interval(sx.lo() >= 0 ? X.hi() : X.lo());
      out.split_x = false;
    }
    // t: the edge where d digamma/dt has a sign, else the mean-value form about tm.
    const double tm = T.mid();
    const std::optional<Interval> Ym = y_of(Interval(tm));
    const Derivs phm = Ym ? transition_enclosure(p, b, Interval(tm), *Ym) : ph;
    const Interval st = b.varpi * digamma_dy(p, Xe, *Y, ph);
    Interval form = natural;
    if (T.is_point()) {
      form = digamma_from(p, Xe, *Y, ph.d1);
    } else if (has_sign(st)) {
      const Interval te(st.lo() >= 0 ? T.hi() : T.lo());
      const std::optional<Interval> Ye = y_of(te);
      if (Ye) form = digamma_from(p, Xe, *Ye, transition_enclosure(p, b, te, *Ye).d1);
    } else if (Ym) {
      form = digamma_from(p, Xe, *Ym, phm.d1) + st * (T - tm);
    }
    out.ub = std::fmin(natural.hi(), form.hi());
    if (!Ym) return out;
    // The floor: digamma at a point of the box (for every parameter of the box).
    const double want = out.split_x ? X.mid() : Xe.lo();
    out.floor = digamma_from(p, Interval(want), *Ym, phm.d1).hi();
    // A point of the region for every parameter: x in [x_min, phi(varpi tm)], y <= ybar.
    const double in_lo = r.x_min.hi(), in_hi = phm.value.lo();
    if (Ym->hi() <= b.ybar.lo() && in_lo <= in_hi) {
      const double x = std::fmin(std::fmax(want, in_lo), in_hi);
      out.attained = digamma_from(p, Interval(x), *Ym, phm.d1).lo();
      out.at_x = x;
      out.at_s = tm;
    }
    return out;
  };
  const Interval x_range(r.x_min.lo(), b.x_dagger.hi());
  Region2dMaximum m =
      maximize_2d(bound, x_range, t_slice, x_range.width(), 1.0, abs_tol, max_boxes, lb);
  // Back from t to y = varpi t.
  m.argmax_y = (b.varpi * m.argmax_y).mid();
  m.worst_y_lo = (b.varpi * m.worst_y_lo).lo();
  m.worst_y_hi = (b.varpi * m.worst_y_hi).hi();
  return m;
}

// The pieces of [0, t_max] that the transition is split into: a fixed number, so that the
// result does not depend on the number of threads.
constexpr int kTransitionSlices = 32;

}  // namespace

Region2dMaximum certify_digamma_max(const Params<Interval>& p, long max_boxes, int threads) {
  const Danger r{p, barrier_constants(p), phi_lower(p) / 2.0};
  const BarrierConstants<Interval>& b = r.b;
  // Absolute tolerance relative to the scale of digamma near its sup (-varpi_dagger).
  const double abs_tol = 1e-9 * (b.varpi.lo() > 0 ? b.varpi.lo() : std::fmax(b.ybar.hi(), 1e-300));

  // y >= varpi: phi' = 0, so digamma = -y <= -varpi, attained at y = varpi when varpi <= ybar
  // (x = x_min is in the section since phi(varpi) = phi_dagger(varpi) >= phi_lower).
  Region2dMaximum flat;
  flat.value = Interval(-kInf, -b.varpi.lo());
  if (b.varpi.hi() <= b.ybar.lo() && r.x_min.hi() <= b.phi_varpi.lo()) {
    flat.attained = -b.varpi.hi();
    flat.value = Interval(flat.attained, -b.varpi.lo());
    flat.argmax_x = r.x_min.hi();
    flat.argmax_y = b.varpi.hi();
  }
  flat.converged = true;
  flat.worst_x_lo = r.x_min.lo();
  flat.worst_x_hi = b.phi_varpi.hi();
  flat.worst_y_lo = b.varpi.lo();
  flat.worst_y_hi = b.ybar.hi();
  const double lb = flat.attained;

  // The left part and the slices of the transition, independent tasks merged in order.
  const double t_max = std::fmin(1.0, (b.ybar / b.varpi).hi());
  std::vector<Region2dMaximum> parts(1 + kTransitionSlices);
  // The budget of a slice: over a parameter box, whose pieces are resolved only to the width
  // that the parameters leave, a share of max_boxes; at a point, four times that.
  const long slice_boxes = std::max(200L, (is_point(p) ? 4 : 1) * max_boxes / kTransitionSlices);
  parallel_for(1 + kTransitionSlices, threads, [&](int i) {
    if (i == 0) {
      parts[0] = left_part(r, lb, abs_tol, max_boxes);
      return;
    }
    const double lo = t_max * (i - 1) / kTransitionSlices;
    const double hi = i == kTransitionSlices ? t_max : t_max * i / kTransitionSlices;
    parts[i] = transition_part(r, Interval(lo, hi), lb, abs_tol, slice_boxes);
  });
  parts.push_back(flat);

  Region2dMaximum out = flat;
  out.boxes = 0;
  out.converged = true;
  double hi = -kInf;
  for (const Region2dMaximum& m : parts) {
    out.boxes += m.boxes;
    out.converged = out.converged && m.converged;
    if (m.attained > out.attained) {
      out.attained = m.attained;
      out.argmax_x = m.argmax_x;
      out.argmax_y = m.argmax_y;
    }
    if (m.value.hi() > hi) {
      hi = m.value.hi();
      out.worst_x_lo = m.worst_x_lo;
      out.worst_x_hi = m.worst_x_hi;
      out.worst_y_lo = m.worst_y_lo;
      out.worst_y_hi = m.worst_y_hi;
    }
  }
  out.value = Interval(std::fmin(out.attained, hi), hi);
  return out;
}

RegionCover certify_digamma_max_cover(const Params<Interval>& p, int max_parameter_boxes,
                                      int threads) {
  RegionCover r;
  // Breadth first, so that the pieces shrink evenly.
  std::deque<Params<Interval>> stack{p};
  bool first = true;
  while (!stack.empty()) {
    const Params<Interval> q = stack.front();
    stack.pop_front();
    Region2dMaximum m;
    std::string why;
    try {
      m = certify_digamma_max(q, 30000, threads);
    } catch (const DomainError& e) {
      // An enclosure left a formula's domain on this piece: unbounded unless split.
      why = e.what();
      m.value = Interval(-kInf, kInf);
    }
    ++r.parameter_boxes;
    r.boxes += m.boxes;
    if (r.parameter_boxes > 1) {
      progress_note("certify-region: parameter box " + std::to_string(r.parameter_boxes) + " (" +
                    std::to_string(stack.size()) + " queued): sup digamma in " +
                    fmt_interval(m.value));
    }
    Params<Interval> left, right;
    const bool undecided = m.value.hi() > 0 && m.value.lo() <= 0;
    if (undecided &&
        r.parameter_boxes + static_cast<int>(stack.size()) + 2 <= max_parameter_boxes &&
        bisect_widest(q, left, right)) {
      stack.push_back(left);
      stack.push_back(right);
      continue;
    }
    if (!why.empty() && r.why.empty()) r.why = why;
    r.value = first ? m.value : Interval::hull(r.value, m.value);
    if (first || m.attained > r.best.attained) r.best = m;
    if (first || m.value.hi() > r.worst.value.hi()) r.worst = m;
    first = false;
    if (m.value.lo() > 0) break;  // refuted: a point of the region where digamma > 0
  }
  r.complete = stack.empty();
  return r;
}

Certificate certify_region(const Scenario& s, int max_parameter_boxes, int threads) {
  const Params<Interval> p = s.enclosure();
  Certificate c;
  c.proof = "region";
  c.scenario = s;
  RegionCover cover;
  cover.value = Interval::whole();  // unless the claim encloses it
  c.claims.push_back(guarded_claim("E:digammaclaim", [&] {
    cover = certify_digamma_max_cover(p, max_parameter_boxes, threads);
    const Region2dMaximum& m = cover.worst;
    Claim cl;
    cl.id = "E:digammaclaim";
    cl.statement =
        "digamma(x, y) <= 0 on {phi_lower/2 <= x <= phi(y), |y| <= ybar}; sup "
        "digamma in " +
        fmt_interval(cover.value);
    cl.method =
        "y <= 0: digamma increasing in x (interval test on a cover of [-ybar, 0]), so its sup "
        "over a "
        "section is -f(phi) P'(phi) at x = phi(y), maximized over the values [phi_dagger(0), "
        "x_dagger] by a 1-D branch and bound; y >= varpi_dagger: digamma = -y; the transition: "
        "branch and bound in (x, t = y/varpi_dagger) on " +
        std::to_string(kTransitionSlices) +
        " slices of t (x-sections clipped to the enclosure of phi, bounds at an edge where "
        "digamma is monotone in x or t, else the mean-value form in t); " +
        std::to_string(cover.boxes) + " boxes in " + std::to_string(cover.parameter_boxes) +
        " parameter box(es)";
    cl.verdict = cover.complete ? verdict_le(cover.value, Interval(0.0)) : Verdict::refuted;
    cl.margin = -cover.value;
    cl.details = {
        {"argmax", {cover.best.argmax_x, cover.best.argmax_y}},
        {"worst_box", {{"x", {m.worst_x_lo, m.worst_x_hi}}, {"y", {m.worst_y_lo, m.worst_y_hi}}}},
        {"parameter_boxes", cover.parameter_boxes},
        {"converged", m.converged}};
    if (!cover.why.empty()) cl.details["why"] = cover.why;
    if (cl.verdict == Verdict::refuted) {
      cl.witness = {{"x", cover.best.argmax_x}, {"y", cover.best.argmax_y}};
    }
    return cl;
  }));
  apply_declared_uses(c);  // part_claims.cpp: its uses are the barrier part's claims
  c.constants.push_back(
      {"digamma_max", cover.value, "sup digamma over the danger region (E:digammaclaim)"});
  const bool proved = c.claims[0].verdict == Verdict::proved;
  c.findings.push_back(
      "E:digammaclaim: on y <= 0, E:phibarder gives digamma = [alpha (V(x/d) - v0) + beta y (1/x^2 "
      "- "
      "1/phi^2)] / (alpha + beta/phi^2), which is < 0 on the danger region; on [0, "
      "varpi_dagger] the bracket of digamma is <= 0 by E:varpidef, and beyond digamma = -y. "
      "The certified sup of digamma is " +
      fmt_interval(cover.value) + " (near (x, y) = (" + fmt_double(cover.best.argmax_x) + ", " +
      fmt_double(cover.best.argmax_y) + "))" +
      (proved ? ": digamma is strictly negative on the danger region, not only <= 0."
              : ": the sign could not be decided everywhere (see the worst box)."));
  return c;
}

}  // namespace ovm
