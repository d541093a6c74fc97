// Branch and bound in two dimensions (x, s) over a region known through a box bound: for a
// box X x S, bound() clips X to the region's x-section over S, returns a proved upper bound
// of g over the clipped box, and may return a value of g attained at a point proved to lie in
// the region. The box with the largest bound is split until that bound is within abs_tol of
// the best attained value or the box budget is spent; encloses sup g over the region.
#pragma once

#include <cmath>
#include <limits>
#include <queue>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/provers/split_tree.hpp"

namespace ovm {

struct Region2dMaximum {
  Interval value;  // lo: g at `argmax` (a point of the region); hi: proved bound over the region
  double attained = -std::numeric_limits<double>::infinity();  // the best value found here
  double argmax_x = 0, argmax_y = 0;
  long boxes = 0;
  bool converged = false;  // hi is within abs_tol of lo or of what the box can resolve
  double worst_x_lo = 0, worst_x_hi = 0, worst_y_lo = 0, worst_y_hi = 0;  // the box giving hi
};

struct BoxBound {
  bool empty = false;  // the box misses the region
  Interval x;          // the box's x-range clipped to the region's x-section
  double ub = std::numeric_limits<double>::infinity();  // proved bound of g over the box
  bool split_x = true;  // false where splitting x cannot help (g's bound is exact in x)
  double attained = -std::numeric_limits<double>::infinity();  // g at (at_x, at_s), a point
  double at_x = 0, at_s = 0;                                   // of the region
  // The upper end of g's enclosure at that point: over a parameter box no split brings ub
  // below it, so a box with ub within abs_tol of it is not split further.
  double floor = -std::numeric_limits<double>::infinity();
};

namespace detail {

// A box of maximize_2d's queue: (X, S) with X clipped by bound(), its bound and floor, whether
// splitting x can help, and its node in the bisection tree.
struct Box2d {
  Interval x, s;
  double ub, floor;
  bool split_x;
  int node;
  bool operator<(const Box2d& o) const { return ub < o.ub; }
};

// Bounds the box X x S and queues it unless it misses the region; a value it attains may
// become r's best.
template <class Bound>
void push_box(Bound& bound, const Interval& X, const Interval& S, int node,
              std::priority_queue<Box2d>& queue, Region2dMaximum& r) {
  const BoxBound b = bound(X, S);
  if (b.empty) return;
  if (b.attained > r.attained) {
    r.attained = b.attained;
    r.argmax_x = b.at_x;
    r.argmax_y = b.at_s;
  }
  queue.push({b.x, S, b.ub, b.floor, b.split_x, node});
}

// The search stops at `top`, the box with the largest bound: sup g in [min(best, ub), ub].
inline void stop_at(const Box2d& top, double best, bool converged, Region2dMaximum& r) {
  r.converged = converged;
  r.value = Interval(std::fmin(best, top.ub), top.ub);
  r.worst_x_lo = top.x.lo();
  r.worst_x_hi = top.x.hi();
  r.worst_y_lo = top.s.lo();
  r.worst_y_hi = top.s.hi();
}

}  // namespace detail

// bound(X, S) -> BoxBound. Boxes are split along the side that is wider relative to x_scale
// and s_scale (the extent of the whole region in each variable); lb is a value of g already
// known to be attained (-inf when none). The search stops, converged, when the box with the
// largest bound is within abs_tol of the best attained value or of its own floor (resolved as
// far as the parameter box and the rounding allow), and, not converged, when the box budget
// is spent. The result's worst box and argmax are in (x, s). `tree` (optional) gets the
// bisection tree of the boxes ('x' or 't' for a split in x or s): its leaves, each clipped by
// bound(), cover the region and every leaf's ub is at most the result's value.hi.
template <class Bound>
Region2dMaximum maximize_2d(Bound&& bound, const Interval& x_range, const Interval& s_range,
                            double x_scale, double s_scale, double abs_tol, long max_boxes,
                            double lb = -std::numeric_limits<double>::infinity(),
                            std::string* tree = nullptr) {
  Region2dMaximum r;
  std::priority_queue<detail::Box2d> queue;
  SplitTree nodes;
  auto push = [&](const Interval& X, const Interval& S, int node) {
    detail::push_box(bound, X, S, node, queue, r);
  };
  push(x_range, s_range, SplitTree::root());
  while (!queue.empty()) {
    const detail::Box2d top = queue.top();
    ++r.boxes;
    const double best = std::fmax(lb, r.attained);
    const bool tight = top.ub - best <= abs_tol;
    const double mx = top.x.mid(), ms = top.s.mid();
    const bool splittable_x = top.split_x && mx > top.x.lo() && mx < top.x.hi();
    const bool splittable_s = ms > top.s.lo() && ms < top.s.hi();
    const bool resolved = top.ub - top.floor <= abs_tol;
    if (tight || resolved || r.boxes >= max_boxes || (!splittable_x && !splittable_s)) {
      detail::stop_at(top, best, tight || resolved, r);
      if (tree) *tree = nodes.preorder();
      return r;
    }
    queue.pop();
    const bool along_x =
        splittable_x && (!splittable_s || top.x.width() / x_scale >= top.s.width() / s_scale);
    const auto [lo, hi] = nodes.split(top.node, along_x ? 'x' : 't');
    if (along_x) {
      push(Interval(top.x.lo(), mx), top.s, lo);
      push(Interval(mx, top.x.hi()), top.s, hi);
    } else {
      push(top.x, Interval(top.s.lo(), ms), lo);
      push(top.x, Interval(ms, top.s.hi()), hi);
    }
  }
  if (tree) *tree = nodes.preorder();
  // Every box missed the region.
  const double best = std::fmax(lb, r.attained);
  r.value = Interval(std::fmin(best, -std::numeric_limits<double>::infinity()), best);
  r.converged = true;
  return r;
}

}  // namespace ovm
