// One-dimensional interval provers: Krawczyk existence-and-uniqueness, zero exclusion by
// bisection, and branch-and-bound enclosure of a maximum. Each takes the function as a
// callable that accepts an Interval and a Jet<Interval> (for the derivative), so it is
// evaluated from the model templates, never from a re-typed formula.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/provers/split_tree.hpp"

namespace ovm {

// The value and the derivative of g over X, from one order-1 jet evaluation.
template <class G>
std::pair<Interval, Interval> value_and_slope(G&& g, const Interval& x) {
  const Jet<Interval> j = g(Jet<Interval>::variable(x, 1));
  return {j[0], j[1]};
}

struct KrawczykResult {
  bool proved = false;  // a unique zero lies in `root` (hence in `box`)
  Interval root;        // the Krawczyk image K, which contains the zero
  Interval box;         // the box X with K inside its interior
  int attempts = 0;
  std::string why;  // when not proved
};

namespace detail {

// Grows the uniqueness box r.box while Krawczyk's test still holds with the same C: every box
// that passes holds exactly one zero, so the zero exclusion outside it (done by callers) need
// not resolve g near the root, where g is smaller than its rounding error.
template <class G>
void grow_uniqueness_box(G& g, double m, double C, const Interval& gm, KrawczykResult& r) {
  for (int i = 0; i < 40; ++i) {
    const Interval W(m - 4.0 * (m - r.box.lo()), m + 4.0 * (r.box.hi() - m));
    try {
      const Interval KW = m - C * gm + (1.0 - C * value_and_slope(g, W).second) * (W - m);
      if (!W.interior_contains(KW)) break;
      r.box = W;
    } catch (const DomainError&) {
      break;
    }
  }
}

// Contracts r.root: K(K) is again a valid enclosure of the unique zero.
template <class G>
void contract_root(G& g, double C, KrawczykResult& r) {
  for (int i = 0; i < 8; ++i) {
    const double mk = r.root.mid();
    const Interval gpk = value_and_slope(g, r.root).second;
    const Interval Kk = mk - C * g(Interval(mk)) + (1.0 - C * gpk) * (r.root - mk);
    const Interval next = intersect(r.root, Kk);
    if (next.width() >= r.root.width()) break;
    r.root = next;
  }
}

}  // namespace detail

// Krawczyk's test K(X) = m - C g(m) + (1 - C g'(X)) (X - m) subset int(X), which proves a
// unique zero of g in X for every parameter in the parameter box that g is evaluated over.
// The box is grown around `guess` by epsilon inflation until the test succeeds, then the
// enclosure is contracted by iterating K.
template <class G>
KrawczykResult krawczyk(G&& g, double guess, int max_attempts = 80) {
  KrawczykResult r;
  double rad = std::fmax(std::fabs(guess), 1.0) * 0x1p-50;
  double m = guess;
  for (r.attempts = 1; r.attempts <= max_attempts; ++r.attempts) {
    const Interval X(m - rad, m + rad);
    try {
      const Interval gm = g(Interval(m));
      const Interval gpx = value_and_slope(g, X).second;
      const double C = 1.0 / gpx.mid();
      if (!std::isfinite(C)) {
        r.why = "derivative enclosure is not usable";
        return r;
      }
      const Interval K = m - C * gm + (1.0 - C * gpx) * (X - m);
      if (X.interior_contains(K)) {
        r.proved = true;
        r.box = X;
        r.root = K;
        detail::grow_uniqueness_box(g, m, C, gm, r);
        detail::contract_root(g, C, r);
        return r;
      }
      m = K.mid();
      rad = std::fmax(2.0 * rad, 1.5 * K.rad());
    } catch (const DomainError& e) {
      r.why = e.what();
      rad *= 0.5;
    }
  }
  if (r.why.empty()) r.why = "Krawczyk test did not succeed after inflation";
  return r;
}

// For every parameter of the box that g is evaluated over, a unique zero in X: g' has a sign on
// X (so each g is strictly monotone there) and g has opposite signs at X's two ends. Where the
// zeros spread over a wide parameter box, Krawczyk's contraction fails but this needs none.
// root = box = X when proved.
template <class G>
KrawczykResult monotone_bracket(G&& g, const Interval& X) {
  KrawczykResult r;
  r.attempts = 1;
  r.root = r.box = X;
  try {
    const Interval slope = value_and_slope(g, X).second;
    const Interval at_lo = g(Interval(X.lo())), at_hi = g(Interval(X.hi()));
    const bool up = slope.lo() > 0 && at_lo.hi() < 0 && at_hi.lo() > 0;
    const bool down = slope.hi() < 0 && at_lo.lo() > 0 && at_hi.hi() < 0;
    r.proved = up || down;
    if (!r.proved) r.why = "g' has no sign on the bracket or g no opposite signs at its ends";
  } catch (const DomainError& e) {
    r.why = e.what();
  }
  return r;
}

struct ExclusionResult {
  bool proved = false;  // g has no zero anywhere in the domain
  long boxes = 0;
  std::optional<Interval> undecided;  // a box that could not be decided
};

namespace detail {

// Whether 0 is not in g(X): by the natural enclosure or, where g is strictly monotone on X,
// its endpoint values (an infinite end gives none). A DomainError decides nothing.
template <class G>
bool zero_excluded_on(G& g, const Interval& X) {
  auto endpoint = [&](double x) -> std::optional<Interval> {
    if (!std::isfinite(x)) return std::nullopt;
    return g(Interval(x));
  };
  try {
    const auto [gx, slope] = value_and_slope(g, X);
    if (gx.lo() > 0 || gx.hi() < 0) return true;
    if (slope.lo() > 0 || slope.hi() < 0) {
      // Monotone on X: the sign at the end where g is smallest (or largest) decides.
      const bool up = slope.lo() > 0;
      const auto at_lo = endpoint(X.lo());
      const auto at_hi = endpoint(X.hi());
      if (up) return (at_lo && at_lo->lo() > 0) || (at_hi && at_hi->hi() < 0);
      return (at_lo && at_lo->hi() < 0) || (at_hi && at_hi->lo() > 0);
    }
  } catch (const DomainError&) {
  }
  return false;
}

// The point where X is split: the midpoint, or for an infinite end a point 2|a| + 1 beyond
// the finite end a (or 0); nothing when X cannot be split.
inline std::optional<double> exclusion_split(const Interval& X) {
  if (!std::isfinite(X.lo()) || !std::isfinite(X.hi())) {
    const double a = std::isfinite(X.lo()) ? X.lo() : (std::isfinite(X.hi()) ? X.hi() : 0.0);
    const double split =
        std::isfinite(X.hi()) ? std::fmin(a, 0.0) * 2 - 1 : std::fmax(a, 0.0) * 2 + 1;
    if (!std::isfinite(split) || !X.contains(split) || split == X.lo() || split == X.hi()) {
      return std::nullopt;
    }
    return split;
  }
  const double mid = X.mid();
  if (mid <= X.lo() || mid >= X.hi()) return std::nullopt;
  return mid;
}

}  // namespace detail

// Proves 0 not in g(X) for the whole domain (ends may be infinite) by bisection, using the
// natural enclosure and, where g is strictly monotone on a box, its endpoint values.
template <class G>
ExclusionResult excludes_zero(G&& g, const Interval& domain, long max_boxes = 20000) {
  ExclusionResult r;
  std::vector<Interval> stack{domain};
  while (!stack.empty()) {
    const Interval X = stack.back();
    stack.pop_back();
    if (++r.boxes > max_boxes) {
      r.undecided = X;
      return r;
    }
    if (detail::zero_excluded_on(g, X)) continue;
    const std::optional<double> split = detail::exclusion_split(X);
    if (!split) {
      r.undecided = X;
      return r;
    }
    stack.emplace_back(X.lo(), *split);
    stack.emplace_back(*split, X.hi());
  }
  r.proved = true;
  return r;
}

struct MaximumResult {
  Interval value;  // lo: a value attained at `argmax` (a lower bound of the sup); hi: proved
  double argmax = 0.0;
  long boxes = 0;
  bool converged = false;  // hi - lo within the requested tolerance
};

namespace detail {

// branch_and_bound's bound of a box X: a value of g attained at its midpoint raises lb (and
// moves argmax there), then upper(X); a DomainError in lower gives no value, in upper an
// unbounded box.
template <class Upper, class Lower>
double bound_box(Upper& upper, Lower& lower, const Interval& X, double& lb, double& argmax) {
  const double m = X.mid();
  try {
    const double v = lower(m);
    if (v > lb) {
      lb = v;
      argmax = m;
    }
  } catch (const DomainError&) {
  }
  try {
    return upper(X);
  } catch (const DomainError&) {
    return std::numeric_limits<double>::infinity();
  }
}

}  // namespace detail

// Branch and bound for sup g over a compact domain, with g known through upper(X), a proved
// bound of g over the box X, and lower(m), a value of g attained at the point m (-inf when
// there is none). The box with the largest bound is bisected until that bound is within
// rel_tol of the best attained value, the box budget is spent, or boxes reach min_width. A
// DomainError in upper counts as an unbounded box, in lower as no value. `tree` (optional)
// gets the bisection tree ('s' a split): every leaf's upper() is at most the result's value.hi.
template <class Upper, class Lower>
MaximumResult branch_and_bound(Upper&& upper, Lower&& lower, const Interval& domain, double rel_tol,
                               long max_boxes, double min_width = 0.0,
                               double lb = -std::numeric_limits<double>::infinity(),
                               std::string* tree = nullptr) {
  struct Box {
    Interval x;
    double ub;
    int node;
    bool operator<(const Box& o) const { return ub < o.ub; }
  };
  SplitTree nodes;
  MaximumResult r;
  auto bound = [&](const Interval& X) { return detail::bound_box(upper, lower, X, lb, r.argmax); };
  std::priority_queue<Box> queue;
  queue.push({domain, bound(domain), SplitTree::root()});
  while (true) {
    const Box top = queue.top();
    ++r.boxes;
    const double tol = rel_tol * std::fmax(std::fabs(lb), std::numeric_limits<double>::min());
    const double mid = top.x.mid();
    const bool tight = top.ub - lb <= tol;
    if (tight || r.boxes >= max_boxes || mid <= top.x.lo() || mid >= top.x.hi() ||
        top.x.width() <= min_width) {
      r.converged = tight;
      r.value = Interval(std::fmin(lb, top.ub), top.ub);
      if (tree) *tree = nodes.preorder();
      return r;
    }
    queue.pop();
    const Interval left(top.x.lo(), mid), right(mid, top.x.hi());
    const auto [lo, hi] = nodes.split(top.node, 's');
    queue.push({left, bound(left), lo});
    queue.push({right, bound(right), hi});
  }
}

// sup g over a compact domain with the mean-value form g(X) in g(m) + g'(X)(X - m),
// intersected with the natural enclosure; boxes no wider than min_width are not split (over a
// parameter box, where the bounds keep the box's width and never meet the attained values).
template <class G>
MaximumResult maximize(G&& g, const Interval& domain, double rel_tol = 1e-13,
                       long max_boxes = 200000, double min_width = 0.0) {
  auto upper = [&](const Interval& X) {
    const auto [gx, slope] = value_and_slope(g, X);
    const double m = X.mid();
    const Interval mv = g(Interval(m)) + slope * (X - m);
    return std::fmin(gx.hi(), mv.hi());
  };
  auto lower = [&](double m) { return g(Interval(m)).lo(); };
  return branch_and_bound(upper, lower, domain, rel_tol, max_boxes, min_width);
}

}  // namespace ovm

namespace ovm {

// The verdict of a <= b between enclosures: proved when every point of a is <= every point
// of b, refuted when every point of a exceeds every point of b, inconclusive otherwise.
inline Verdict verdict_le(const Interval& a, const Interval& b) {
  if (a.hi() <= b.lo()) return Verdict::proved;
  if (a.lo() > b.hi()) return Verdict::refuted;
  return Verdict::inconclusive;
}
inline Verdict verdict_lt(const Interval& a, const Interval& b) {
  if (a.hi() < b.lo()) return Verdict::proved;
  if (a.lo() >= b.hi()) return Verdict::refuted;
  return Verdict::inconclusive;
}

}  // namespace ovm
