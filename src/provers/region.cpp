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
// The slices of [-ybar, 0] that the test of d digamma/dx > 0 starts from.
constexpr int kLeftSlices = 64;
Interval left_slice(const Danger& r, int i) {
  const double y_lo = -r.b.ybar.hi();
  return Interval(y_lo + (0.0 - y_lo) * i / kLeftSlices,
                  i + 1 == kLeftSlices ? 0.0 : y_lo + (0.0 - y_lo) * (i + 1) / kLeftSlices);
}
// The x-sections of the left part: [x_min, x_dagger].
Interval left_section(const Danger& r) {
  return Interval(r.x_min.lo(), r.b.x_dagger.hi());
}
bool left_increasing(const Danger& r, const Interval& Y) {
  return digamma_dx(r.p, left_section(r), Y, phi_enclosure(r.p, r.b, Y).d1).lo() > 0;
}
// The values [phi_dagger(0), x_dagger] of phi on [-ybar, 0], and G(phi) = digamma at x = phi.
Interval left_values(const Danger& r) {
  return Interval(phi_dagger(r.p, r.b.K0, Interval(0.0)).lo(), r.b.x_dagger.hi());
}
template <class S>
S left_G(const Params<Interval>& p, const S& phi) {
  return digamma_from(p, phi, S(0.0), f(p, phi));
}
// A proved upper bound of G over X: the natural and the mean-value enclosures.
double left_upper(const Params<Interval>& p, const Interval& X) {
  auto G = [&](const auto& phi) { return left_G(p, phi); };
  const auto [gx, slope] = value_and_slope(G, X);
  const double c = X.mid();
  return std::fmin(gx.hi(), (G(Interval(c)) + slope * (X - c)).hi());
}

// d digamma/dx > 0 on 64 slices of [-ybar, 0], bisected where the test fails (depth first,
// in order, so the decisions, appended to slopes, are the preorder of the slices' bisection
// trees). Returns a slice where the test fails at the limit of bisection, if any.
std::optional<Interval> left_not_increasing(const Danger& r, std::string& slopes) {
  std::vector<Interval> todo;
  for (int i = kLeftSlices; i-- > 0;) todo.push_back(left_slice(r, i));
  for (int tests = 0; !todo.empty(); ++tests) {
    const Interval Y = todo.back();
    todo.pop_back();
    if (left_increasing(r, Y)) {
      slopes.push_back('l');
      continue;
    }
    const double mid = Y.mid();
    if (tests < 4096 && mid > Y.lo() && mid < Y.hi()) {
      slopes.push_back('s');
      todo.emplace_back(mid, Y.hi());
      todo.emplace_back(Y.lo(), mid);
      continue;
    }
    return Y;
  }
  return std::nullopt;
}

// The sup of G over the values [phi_dagger(0), x_dagger] by a 1-D branch and bound (its
// decisions into value_tree), where digamma is increasing in x on every section.
Region2dMaximum left_value_part(const Danger& r, const Interval& values, double lb, double abs_tol,
                                long max_boxes, std::string& value_tree) {
  const Params<Interval>& p = r.p;
  Region2dMaximum m;
  const Interval phi_0 = phi_dagger(p, r.b.K0, Interval(0.0));
  // Attained: phi in [phi_dagger(0), x_dagger] for every parameter, and in the section.
  const double inner_lo = std::fmax(phi_0.hi(), r.x_min.hi()), inner_hi = r.b.x_dagger.lo();
  auto upper = [&](const Interval& X) { return left_upper(p, X); };
  auto lower = [&](double phi) {
    return phi < inner_lo || phi > inner_hi ? -kInf : left_G(p, Interval(phi)).lo();
  };
  const double rel_tol = std::isfinite(lb) && lb != 0 ? abs_tol / std::fabs(lb) : 1e-10;
  // Over a parameter box lo and hi cannot meet: stop splitting at 2^-12 of the value range.
  const double min_width = is_point(p) ? 0.0 : values.width() * 0x1p-12;
  const MaximumResult s =
      branch_and_bound(upper, lower, values, rel_tol, max_boxes, min_width, lb, &value_tree);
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

Region2dMaximum left_part(const Danger& r, double lb, double abs_tol, long max_boxes,
                          DigammaCover* cover) {
  const Interval values = left_values(r);
  const Interval section = left_section(r);
  std::string slopes;
  if (const std::optional<Interval> Y = left_not_increasing(r, slopes)) {
    // Not proved increasing in x on Y: no bound from this part.
    Region2dMaximum m;
    m.value = Interval(-kInf, kInf);
    m.worst_x_lo = section.lo();
    m.worst_x_hi = section.hi();
    m.worst_y_lo = Y->lo();
    m.worst_y_hi = Y->hi();
    return m;
  }
  std::string value_tree;
  Region2dMaximum m = left_value_part(r, values, lb, abs_tol, max_boxes, value_tree);
  if (cover) {
    cover->left_slopes = std::move(slopes);
    cover->left_values = std::move(value_tree);
  }
  return m;
}

// The transition's bound on one box X0 x T of (x, t) (maximize_2d's bound()).
std::optional<Interval> transition_y(const BarrierConstants<Interval>& b, const Interval& T) {
  const Interval Y = b.varpi * T;
  if (Y.lo() > b.ybar.hi()) return std::nullopt;
  return Interval(Y.lo(), std::fmin(Y.hi(), b.ybar.hi()));
}
// The floor of a box: digamma at a point of it at t = tm (for every parameter of the box),
// and a point of the region for every parameter: x in [x_min, phi(varpi tm)], y <= ybar.
void transition_floor(const Danger& r, double want, double tm, const Interval& Ym,
                      const Derivs& phm, BoxBound& out) {
  const Params<Interval>& p = r.p;
  out.floor = digamma_from(p, Interval(want), Ym, phm.d1).hi();
  const double in_lo = r.x_min.hi(), in_hi = phm.value.lo();
  if (Ym.hi() <= r.b.ybar.lo() && in_lo <= in_hi) {
    const double x = std::fmin(std::fmax(want, in_lo), in_hi);
    out.attained = digamma_from(p, Interval(x), Ym, phm.d1).lo();
    out.at_x = x;
    out.at_s = tm;
  }
}

BoxBound transition_bound(const Danger& r, const Interval& X0, const Interval& T) {
  const Params<Interval>& p = r.p;
  const BarrierConstants<Interval>& b = r.b;
  auto y_of = [&](const Interval& T) { return transition_y(b, T); };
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
  if (Ym) transition_floor(r, out.split_x ? X.mid() : Xe.lo(), tm, *Ym, phm, out);
  return out;
}

// The pieces of [0, t_max] that the transition is split into: a fixed number, so that the
// result does not depend on the number of threads.
constexpr int kTransitionSlices = 32;
double transition_t_max(const BarrierConstants<Interval>& b) {
  return std::fmin(1.0, (b.ybar / b.varpi).hi());
}
Interval transition_slice(double t_max, int i) {  // i = 1 .. kTransitionSlices
  const double lo = t_max * (i - 1) / kTransitionSlices;
  const double hi = i == kTransitionSlices ? t_max : t_max * i / kTransitionSlices;
  return Interval(lo, hi);
}
Interval transition_x_range(const Danger& r) {
  return Interval(r.x_min.lo(), r.b.x_dagger.hi());
}

// The transition 0 <= y <= varpi in t = y/varpi in [t.lo, t.hi] (a slice of [0, 1]), by
// branch and bound in (x, t): x-sections clipped to the enclosure of phi; where d digamma/dx
// has a sign the bound is taken at the x-edge, and where d digamma/dt = varpi d digamma/dy
// has one at the t-edge; otherwise the mean-value form in t about the centre.
Region2dMaximum transition_part(const Danger& r, const Interval& t_slice, double lb, double abs_tol,
                                long max_boxes, std::string* tree) {
  const BarrierConstants<Interval>& b = r.b;
  auto bound = [&](const Interval& X0, const Interval& T) { return transition_bound(r, X0, T); };
  const Interval x_range = transition_x_range(r);
  Region2dMaximum m =
      maximize_2d(bound, x_range, t_slice, x_range.width(), 1.0, abs_tol, max_boxes, lb, tree);
  // Back from t to y = varpi t.
  m.argmax_y = (b.varpi * m.argmax_y).mid();
  m.worst_y_lo = (b.varpi * m.worst_y_lo).lo();
  m.worst_y_hi = (b.varpi * m.worst_y_hi).hi();
  return m;
}

}  // namespace

Region2dMaximum certify_digamma_max(const Params<Interval>& p, long max_boxes, int threads,
                                    DigammaCover* cover) {
  return certify_digamma_max(p, DangerShape{}, max_boxes, threads, cover);
}

BarrierConstants<Interval> shaped_barrier_constants(const Params<Interval>& p,
                                                    const DangerShape& shape) {
  if (!(shape.m.lo() > 0)) throw DomainError("the transition width factor m must be > 0");
  BarrierConstants<Interval> b = barrier_constants(p);
  b.varpi = shape.m * b.varpi;
  b.phi_varpi = phi_dagger(p, b.K0, b.varpi);
  return b;
}

namespace {

// y >= varpi: phi' = 0, so digamma = -y <= -varpi, attained at y = varpi when varpi <= ybar
// (x = x_min is in the section since phi(varpi) = phi_dagger(varpi) >= phi_lower).
Region2dMaximum flat_part(const Danger& r) {
  const BarrierConstants<Interval>& b = r.b;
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
  return flat;
}

// The parts merged in order: the best attained point, the hull of the values, the worst box.
Region2dMaximum merge_parts(const std::vector<Region2dMaximum>& parts,
                            const Region2dMaximum& flat) {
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

}  // namespace

namespace {

// The transition's margin: min over t of K rho(t) (1 - t) + varpi t (K, varpi >= 0), on
// kStructuralPieces pieces of [0, 1]: rho and 1 - t decrease, so on a piece the first term is
// at least its value at the upper end, the second at the lower end.
constexpr int kStructuralPieces = 1024;
double transition_margin(const Interval& K, const Interval& varpi, double* at) {
  const Interval k(std::fmax(K.lo(), 0.0)), w(std::fmax(varpi.lo(), 0.0));
  double out = kInf;
  for (int i = 0; i < kStructuralPieces; ++i) {
    const double lo = static_cast<double>(i) / kStructuralPieces;
    const double hi = static_cast<double>(i + 1) / kStructuralPieces;
    const Interval g = rho_enclosure(Interval(hi)).value * (1.0 - Interval(hi));
    const double m = (k * Interval(std::fmax(g.lo(), 0.0)) + w * lo).lo();
    if (m < out) {
      out = m;
      *at = lo;
    }
  }
  return out;
}

}  // namespace

StructuralMargins structural_margins(const Params<Interval>& p) {
  const BarrierConstants<Interval> b = barrier_constants(p);
  StructuralMargins s;
  const Interval half_v0 = p.v0 / 2.0;
  const Interval phi_0 = phi_dagger(p, b.K0, Interval(0.0));
  s.left = (half_v0 * p.alpha / (p.alpha + p.beta / sqr(phi_0))).lo();
  s.K = half_v0 * p.alpha / (p.alpha + p.beta / sqr(b.phi_varpi));
  s.transition = transition_margin(s.K, b.varpi, &s.t_at);
  s.flat = b.varpi.lo();
  return s;
}

Region2dMaximum structural_digamma_max(const Params<Interval>& p) {
  const BarrierConstants<Interval> b = barrier_constants(p);
  const Danger r{p, b, 0.5 * b.phi_lower};
  const StructuralMargins s = structural_margins(p);
  Region2dMaximum out = flat_part(r);
  const double margin = std::fmin(std::fmin(s.left, s.transition), s.flat);
  out.value = Interval(std::fmin(out.attained, -margin), -margin);
  out.boxes = kStructuralPieces;
  out.converged = false;
  if (margin == s.left) {
    out.worst_x_lo = phi_dagger(p, b.K0, Interval(0.0)).lo();
    out.worst_x_hi = b.x_dagger.hi();
    out.worst_y_lo = -b.ybar.hi();
    out.worst_y_hi = 0.0;
  } else if (margin == s.transition) {
    out.worst_x_lo = r.x_min.lo();
    out.worst_x_hi = b.x_dagger.hi();
    out.worst_y_lo = (b.varpi * s.t_at).lo();
    out.worst_y_hi = (b.varpi * (s.t_at + 1.0 / kStructuralPieces)).hi();
  }
  return out;
}

Region2dMaximum certify_digamma_max(const Params<Interval>& p, const DangerShape& shape,
                                    long max_boxes, int threads, DigammaCover* cover) {
  if (!(shape.c.lo() > 0)) throw DomainError("the cut factor c must be > 0");
  const BarrierConstants<Interval> shaped = shaped_barrier_constants(p, shape);
  const Danger r{p, shaped, shape.c * shaped.phi_lower};
  const BarrierConstants<Interval>& b = r.b;
  // Absolute tolerance relative to the scale of digamma near its sup (-varpi_dagger).
  const double abs_tol = 1e-9 * (b.varpi.lo() > 0 ? b.varpi.lo() : std::fmax(b.ybar.hi(), 1e-300));
  const Region2dMaximum flat = flat_part(r);
  const double lb = flat.attained;

  // The left part and the slices of the transition, independent tasks merged in order.
  const double t_max = transition_t_max(b);
  std::vector<Region2dMaximum> parts(1 + kTransitionSlices);
  if (cover) cover->transition.assign(kTransitionSlices, "");
  // The budget of a slice: over a parameter box, whose pieces are resolved only to the width
  // that the parameters leave, a share of max_boxes; at a point, four times that.
  const long slice_boxes = std::max(200L, (is_point(p) ? 4 : 1) * max_boxes / kTransitionSlices);
  parallel_for(1 + kTransitionSlices, threads, [&](int i) {
    if (i == 0) {
      parts[0] = left_part(r, lb, abs_tol, max_boxes, cover);
      return;
    }
    parts[i] =
        transition_part(r, transition_slice(t_max, i), lb, abs_tol, slice_boxes,
                        cover ? &cover->transition[static_cast<std::size_t>(i - 1)] : nullptr);
  });
  parts.push_back(flat);
  return merge_parts(parts, flat);
}

namespace {

// y <= 0: increasing in x on every leaf of the slices' trees.
std::string check_left_slopes(const Danger& r, const std::string& letters) {
  SplitTreeReader slopes(letters);
  for (int i = 0; i < kLeftSlices; ++i) {
    std::vector<Interval> todo = {left_slice(r, i)};
    while (!todo.empty()) {
      const Interval Y = todo.back();
      todo.pop_back();
      const char c = slopes.next();
      if (c == 'l') {
        if (!left_increasing(r, Y)) {
          return "y <= 0: digamma is not proved increasing in x on y in " + fmt_interval(Y);
        }
        continue;
      }
      if (c != 's') throw std::invalid_argument("a letter other than l, s in the slopes");
      todo.emplace_back(Y.mid(), Y.hi());
      todo.emplace_back(Y.lo(), Y.mid());
    }
  }
  slopes.finish();
  return "";
}

// y <= 0: G <= bound on every leaf of the values' tree.
std::string check_left_values(const Danger& r, const std::string& letters, double bound,
                              const std::string& at) {
  SplitTreeReader values(letters);
  std::vector<Interval> todo = {left_values(r)};
  while (!todo.empty()) {
    const Interval X = todo.back();
    todo.pop_back();
    const char c = values.next();
    if (c == 'l') {
      if (!(left_upper(r.p, X) <= bound)) {
        return "y <= 0: digamma at x = phi(y) is not bounded on phi in " + fmt_interval(X) + at;
      }
      continue;
    }
    if (c != 's') throw std::invalid_argument("a letter other than l, s in the values");
    todo.emplace_back(X.mid(), X.hi());
    todo.emplace_back(X.lo(), X.mid());
  }
  values.finish();
  return "";
}

// The transition's slice t_slice: every leaf misses the region or is bounded.
std::string check_transition_slice(const Danger& r, const std::string& letters,
                                   const Interval& t_slice, double bound, const std::string& at) {
  SplitTreeReader tree(letters);
  std::vector<std::pair<Interval, Interval>> boxes = {{transition_x_range(r), t_slice}};
  while (!boxes.empty()) {
    const auto [X0, T] = boxes.back();
    boxes.pop_back();
    const BoxBound bb = transition_bound(r, X0, T);
    const char c = tree.next();
    if (c == 'l') {
      if (!bb.empty && !(bb.ub <= bound)) {
        return "the transition: digamma is not bounded on x in " + fmt_interval(bb.x) + ", t in " +
               fmt_interval(T) + at;
      }
      continue;
    }
    if (bb.empty) throw std::invalid_argument("the cover splits a box outside the region");
    const Interval X = bb.x;
    if (c == 'x') {
      boxes.push_back({Interval(X.mid(), X.hi()), T});
      boxes.push_back({Interval(X.lo(), X.mid()), T});
    } else if (c == 't') {
      boxes.push_back({X, Interval(T.mid(), T.hi())});
      boxes.push_back({X, Interval(T.lo(), T.mid())});
    } else {
      throw std::invalid_argument("a letter other than l, x, t in the transition");
    }
  }
  tree.finish();
  return "";
}

}  // namespace

std::string check_digamma_cover(const Params<Interval>& p, const DigammaCover& cover,
                                double bound) {
  try {
    const Danger r{p, barrier_constants(p), phi_lower(p) / 2.0};
    const BarrierConstants<Interval>& b = r.b;
    const std::string at = " (" + fmt_short(bound) + ")";
    // y >= varpi: digamma = -y <= -varpi.
    if (!(-b.varpi.lo() <= bound)) return "y >= varpi_dagger: -varpi_dagger exceeds the bound" + at;
    if (std::string why = check_left_slopes(r, cover.left_slopes); !why.empty()) return why;
    if (std::string why = check_left_values(r, cover.left_values, bound, at); !why.empty()) {
      return why;
    }
    if (cover.transition.size() != static_cast<std::size_t>(kTransitionSlices)) {
      throw std::invalid_argument("the cover has " + std::to_string(cover.transition.size()) +
                                  " transition slices, not " + std::to_string(kTransitionSlices));
    }
    const double t_max = transition_t_max(b);
    for (int i = 1; i <= kTransitionSlices; ++i) {
      const std::string& letters = cover.transition[static_cast<std::size_t>(i - 1)];
      std::string why = check_transition_slice(r, letters, transition_slice(t_max, i), bound, at);
      if (!why.empty()) return why;
    }
    return "";
  } catch (const DomainError& e) {
    return std::string("an enclosure left a formula's domain: ") + e.what();
  } catch (const std::invalid_argument& e) {
    return std::string("a malformed cover: ") + e.what();
  }
}

RegionCover certify_digamma_max_cover(const Params<Interval>& p, int max_parameter_boxes,
                                      int threads) {
  return certify_digamma_max_cover(p, DangerShape{}, max_parameter_boxes, threads);
}

RegionCover certify_digamma_max_cover(const Params<Interval>& p, const DangerShape& shape,
                                      int max_parameter_boxes, int threads) {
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
      m = certify_digamma_max(q, shape, 30000, threads);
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

namespace {

Claim digamma_claim(const RegionCover& cover) {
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
}

std::string digamma_finding(const RegionCover& cover, bool proved) {
  return "E:digammaclaim: on y <= 0, E:phibarder gives digamma = [alpha (V(x/d) - v0) + beta y "
         "(1/x^2 "
         "- "
         "1/phi^2)] / (alpha + beta/phi^2), which is < 0 on the danger region; on [0, "
         "varpi_dagger] the bracket of digamma is <= 0 by E:varpidef, and beyond digamma = -y. "
         "The certified sup of digamma is " +
         fmt_interval(cover.value) + " (near (x, y) = (" + fmt_double(cover.best.argmax_x) + ", " +
         fmt_double(cover.best.argmax_y) + "))" +
         (proved ? ": digamma is strictly negative on the danger region, not only <= 0."
                 : ": the sign could not be decided everywhere (see the worst box).");
}

}  // namespace

Certificate certify_region(const Scenario& s, int max_parameter_boxes, int threads) {
  const Params<Interval> p = s.enclosure();
  Certificate c;
  c.proof = "region";
  c.scenario = s;
  RegionCover cover;
  cover.value = Interval::whole();  // unless the claim encloses it
  c.claims.push_back(guarded_claim("E:digammaclaim", [&] {
    cover = certify_digamma_max_cover(p, max_parameter_boxes, threads);
    return digamma_claim(cover);
  }));
  apply_declared_uses(c);  // part_claims.cpp: its uses are the barrier part's claims
  c.constants.push_back(
      {"digamma_max", cover.value, "sup digamma over the danger region (E:digammaclaim)"});
  c.findings.push_back(digamma_finding(cover, c.claims[0].verdict == Verdict::proved));
  return c;
}

}  // namespace ovm
