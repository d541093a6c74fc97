// Branch and bound in two dimensions over a region given by its y-range and, for each y-box,
// an enclosure of the x-section: encloses sup g over the region. Boxes are clipped to the
// section before evaluation, so the cover is never smaller than the region; the lower end
// comes only from points proved to lie in the region.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <queue>

#include "ovm/interval.hpp"
#include "ovm/rounding.hpp"

namespace ovm {

struct Region2dMaximum {
  Interval value;  // lo: g at `argmax` (a point of the region); hi: proved bound over the region
  double argmax_x = 0, argmax_y = 0;
  long boxes = 0;
  bool converged = false;
  double worst_x_lo = 0, worst_x_hi = 0, worst_y_lo = 0, worst_y_hi = 0;  // the box giving hi
};

// g(X, Y) -> Interval; section(Y) -> optional<Interval> (a superset of the x-section of the
// region over Y, nullopt when empty); inside(x, y) -> bool (true only if proved in region);
// split_x(X, Y) -> bool: whether splitting X can help (false where g's bound over X is already
// exact in x, e.g. attained at an edge); by default the wider side is split.
struct SplitWider {
  bool operator()(const Interval&, const Interval&) const { return true; }
};
template <class G, class Section, class Inside, class SplitX = SplitWider>
Region2dMaximum maximize_2d(G&& g, Section&& section, Inside&& inside, const Interval& y_range,
                            double abs_tol, long max_boxes, SplitX&& split_x = SplitX()) {
  struct Box {
    Interval x, y;
    double ub;
    bool operator<(const Box& o) const { return ub < o.ub; }
  };
  Region2dMaximum r;
  double lb = -std::numeric_limits<double>::infinity();
  std::priority_queue<Box> queue;
  auto push = [&](const Interval& X0, const Interval& Y) {
    const std::optional<Interval> s = section(Y);
    if (!s) return;
    if (X0.hi() < s->lo() || X0.lo() > s->hi()) return;
    const Interval X = intersect(X0, *s);
    // Attained values at the centre and on both x-edges (where g is monotone in x, its sup
    // over the box lies on an edge), stepping a few doubles inward until the point is proved
    // to be in the region.
    const double my = Y.mid();
    auto attained = [&](double mx, double (*inward)(double)) {
      for (int k = 0; k < 16 && X.contains(mx); ++k, mx = inward(mx)) {
        if (!inside(mx, my)) continue;
        const Interval gm = g(Interval(mx), Interval(my));
        if (gm.lo() > lb) {
          lb = gm.lo();
          r.argmax_x = mx;
          r.argmax_y = my;
        }
        return;
      }
    };
    attained(X.mid(), next_up);
    attained(X.lo(), next_up);
    attained(X.hi(), next_down);
    queue.push({X, Y, g(X, Y).hi()});
  };
  const std::optional<Interval> s0 = section(y_range);
  if (!s0) {
    r.value = Interval(-std::numeric_limits<double>::infinity());
    r.converged = true;
    return r;
  }
  push(*s0, y_range);
  while (!queue.empty()) {
    const Box top = queue.top();
    ++r.boxes;
    const bool tight = top.ub - lb <= abs_tol;
    const double mx = top.x.mid(), my = top.y.mid();
    const bool splittable_x = mx > top.x.lo() && mx < top.x.hi();
    const bool splittable_y = my > top.y.lo() && my < top.y.hi();
    if (tight || r.boxes >= max_boxes || (!splittable_x && !splittable_y)) {
      r.converged = tight;
      r.value = Interval(std::fmin(lb, top.ub), top.ub);
      r.worst_x_lo = top.x.lo();
      r.worst_x_hi = top.x.hi();
      r.worst_y_lo = top.y.lo();
      r.worst_y_hi = top.y.hi();
      return r;
    }
    queue.pop();
    // Split the side that is wider relative to the whole domain's scale.
    const bool along_x =
        splittable_x &&
        (!splittable_y || (top.x.width() >= top.y.width() && split_x(top.x, top.y)));
    if (along_x) {
      push(Interval(top.x.lo(), mx), top.y);
      push(Interval(mx, top.x.hi()), top.y);
    } else {
      push(top.x, Interval(top.y.lo(), my));
      push(top.x, Interval(my, top.y.hi()));
    }
  }
  // Every box was outside the region after clipping.
  r.value = Interval(std::fmin(lb, -std::numeric_limits<double>::infinity()), lb);
  r.converged = true;
  return r;
}

}  // namespace ovm
