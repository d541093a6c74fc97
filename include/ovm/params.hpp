// Model parameters, as points (double) or as enclosures of points or boxes (Interval).
#pragma once

#include "ovm/interval.hpp"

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

}  // namespace ovm
