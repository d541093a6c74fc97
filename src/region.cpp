#include "ovm/region.hpp"

#include <cmath>
#include <deque>
#include <optional>
#include <vector>

#include "ovm/barrier_model.hpp"
#include "ovm/jet.hpp"
#include "ovm/model.hpp"
#include "ovm/progress.hpp"
#include "ovm/prover.hpp"

namespace ovm {

Region2dMaximum certify_digamma_max(const Params<Interval>& p, long max_boxes) {
  const BarrierConstants<Interval> b = barrier_constants(p);
  const Interval x_min = b.phi_lower / 2.0;
  // For every parameter of the box, the region lies inside [x_min.lo, phi(Y).hi] x Y.
  auto section = [&](const Interval& Y) -> std::optional<Interval> {
    const double hi = phi_enclosure(p, b, Y).value.hi();
    if (hi < x_min.lo()) return std::nullopt;
    return Interval(x_min.lo(), hi);
  };
  // A point is in the region for every parameter when the bounds hold for the enclosures.
  auto inside = [&](double x, double y) {
    return std::fabs(y) <= b.ybar.lo() && x >= x_min.hi() &&
           x <= phi_enclosure(p, b, Interval(y)).value.lo();
  };
  // The x-derivative of digamma over X x Y (an order-1 jet in x, for every y of Y): where it
  // has a sign, the sup over X is attained at one edge of X and X need not be split.
  auto x_slope = [&](const Interval& X, const Interval& Y, const Interval& phi_prime) {
    using J = Jet<Interval>;
    return digamma_from(p, J::variable(X, 1), J(Y), J(phi_prime))[1];
  };
  auto g = [&](const Interval& X, const Interval& Y) {
    const Interval phi_prime = phi_enclosure(p, b, Y).d1;
    const Interval natural = digamma_from(p, X, Y, phi_prime);
    if (X.is_point()) return natural;
    const Interval slope = x_slope(X, Y, phi_prime);
    if (slope.lo() < 0 && slope.hi() > 0) return natural;
    const double edge = slope.lo() >= 0 ? X.hi() : X.lo();
    const double at_edge = digamma_from(p, Interval(edge), Y, phi_prime).hi();
    return Interval(natural.lo(), std::fmin(natural.hi(), at_edge));
  };
  auto split_x = [&](const Interval& X, const Interval& Y) {
    const Interval slope = x_slope(X, Y, phi_enclosure(p, b, Y).d1);
    return slope.lo() < 0 && slope.hi() > 0;
  };
  const Interval y_range(-b.ybar.hi(), b.ybar.hi());
  // Absolute tolerance relative to the scale of digamma (which is -y for y >= varpi).
  const double tol = 1e-10 * std::fmax(b.ybar.hi(), 1e-300);
  return maximize_2d(g, section, inside, y_range, tol, max_boxes, split_x);
}

RegionCover certify_digamma_max_cover(const Params<Interval>& p, int max_parameter_boxes) {
  RegionCover r;
  // Breadth first, so that the pieces shrink evenly.
  std::deque<Params<Interval>> stack{p};
  bool first = true;
  while (!stack.empty()) {
    const Params<Interval> q = stack.front();
    stack.pop_front();
    const Region2dMaximum m = certify_digamma_max(q);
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
    r.value = first ? m.value : Interval::hull(r.value, m.value);
    if (first || m.value.lo() > r.best.value.lo()) r.best = m;
    if (first || m.value.hi() > r.worst.value.hi()) r.worst = m;
    first = false;
    if (m.value.lo() > 0) break;  // refuted: a point of the region where digamma > 0
  }
  r.complete = stack.empty();
  return r;
}

Certificate certify_region(const Scenario& s, int max_parameter_boxes) {
  const Params<Interval> p = s.enclosure();
  Certificate c;
  c.proof = "region";
  c.scenario = s;
  RegionCover cover;
  c.claims.push_back(timed_claim([&] {
    cover = certify_digamma_max_cover(p, max_parameter_boxes);
    const Region2dMaximum& m = cover.worst;
    Claim cl;
    cl.id = "E:digammaclaim";
    cl.statement =
        "digamma(x, y) <= 0 on {phi_lower/2 <= x <= phi(y), |y| <= ybar}; sup "
        "digamma in " +
        fmt_interval(cover.value);
    cl.method =
        "branch and bound over a cover of the danger region (x-sections clipped to the interval "
        "enclosure of phi), digamma from the interval enclosures of phi' on y <= 0, the "
        "transition [0, varpi_dagger] and y >= varpi_dagger; " +
        std::to_string(cover.boxes) + " boxes in " + std::to_string(cover.parameter_boxes) +
        " parameter box(es)";
    cl.verdict = cover.complete ? verdict_le(cover.value, Interval(0.0)) : Verdict::refuted;
    cl.margin = -cover.value;
    cl.details = {
        {"argmax", {cover.best.argmax_x, cover.best.argmax_y}},
        {"worst_box", {{"x", {m.worst_x_lo, m.worst_x_hi}}, {"y", {m.worst_y_lo, m.worst_y_hi}}}},
        {"parameter_boxes", cover.parameter_boxes},
        {"converged", m.converged}};
    if (cl.verdict == Verdict::refuted) {
      cl.witness = {{"x", cover.best.argmax_x}, {"y", cover.best.argmax_y}};
    }
    return cl;
  }));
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
