// Model parameters, as points (double) or as enclosures of points or boxes (Interval).
#pragma once

#include <cmath>

#include "ovm/arithmetic/interval.hpp"

namespace ovm {

template <class P>
struct Params {
  P alpha, beta, d, v0;  // E:B_dynamic, E:function_V
  P x0, y0;              // E:ZinitialDef
  P tanh2;               // tanh(2), the offset of V (E:function_V)
};

template <class P>
Params<P> make_params(const P& alpha, const P& beta, const P& d, const P& v0, const P& x0,
                      const P& y0) {
  return Params<P>{alpha, beta, d, v0, x0, y0, tanh(P(2.0))};
}

// Midpoints of an enclosure, for floating-point work (simulation, starting guesses).
inline Params<double> midpoint(const Params<Interval>& p) {
  return make_params(p.alpha.mid(), p.beta.mid(), p.d.mid(), p.v0.mid(), p.x0.mid(), p.y0.mid());
}

// Whether some parameter is wider than `rel` relative to its magnitude: a parameter box, not
// a point scenario whose decimals (0.1, 1e-8) are enclosed in an interval one ulp wide.
inline bool is_wide(const Params<Interval>& p, double rel = 0x1p-30) {
  for (const Interval* x : {&p.alpha, &p.beta, &p.d, &p.v0, &p.x0, &p.y0}) {
    if (x->width() > rel * x->mag()) return true;
  }
  return false;
}

// Splits a parameter box in two across its relatively widest parameter (for provers that
// subdivide the parameter space); returns false when the box is a point.
inline bool bisect_widest(const Params<Interval>& p, Params<Interval>& left,
                          Params<Interval>& right) {
  Interval Params<Interval>::*fields[] = {&Params<Interval>::alpha, &Params<Interval>::beta,
                                          &Params<Interval>::d,     &Params<Interval>::v0,
                                          &Params<Interval>::x0,    &Params<Interval>::y0};
  Interval Params<Interval>::*widest = nullptr;
  double best = 0;
  for (auto f : fields) {
    const Interval& x = p.*f;
    // Relative width; for a range that reaches 0 (y0 may), relative to max(mag, 1), or the
    // piece next to 0 would keep relative width 1 and be split forever.
    const double scale = x.lo() <= 0 && x.hi() >= 0 ? std::fmax(x.mag(), 1.0) : x.mag();
    const double rel = x.width() / std::fmax(scale, 1e-300);
    const double m = x.mid();
    if (rel > best && m > x.lo() && m < x.hi()) {
      best = rel;
      widest = f;
    }
  }
  if (widest == nullptr || best < 1e-14) return false;
  const Interval& x = p.*widest;
  left = p;
  right = p;
  left.*widest = Interval(x.lo(), x.mid());
  right.*widest = Interval(x.mid(), x.hi());
  return true;
}

}  // namespace ovm
