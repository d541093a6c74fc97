// Validated quadrature by Taylor expansion on pieces: on [l, u] with centre m,
//   int g = sum_{k<n} g_k(m) int (s - m)^k ds + g_n(xi) int (s - m)^n ds,
// where g_n(xi) lies in the order-n jet coefficient over the whole piece and n is even, so
// (s - m)^n >= 0 and the mean value theorem for integrals applies.
#pragma once

#include <stdexcept>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"

namespace ovm {

namespace quadrature_detail {
inline Interval moment(const Interval& l, const Interval& u, int k) {
  // int_l^u s^k ds for the shifted variable s = t - m.
  Interval pl(1.0), pu(1.0);
  for (int i = 0; i <= k; ++i) {
    pl = pl * l;
    pu = pu * u;
  }
  return (pu - pl) / static_cast<double>(k + 1);
}
}  // namespace quadrature_detail

// Encloses int_a^b g(s) ds for doubles a <= b.
template <class G>
Interval integrate(G&& g, double a, double b, int pieces = 16, int order = 12) {
  if (!(a <= b) || pieces < 1 || order < 2 || order % 2 != 0) {
    throw std::invalid_argument("integrate: need a <= b, pieces >= 1 and an even order >= 2");
  }
  Interval total(0.0);
  const Interval A(a), W = (Interval(b) - A) / static_cast<double>(pieces);
  double l = a;
  for (int i = 1; i <= pieces; ++i) {
    const double u = i == pieces ? b : (A + W * static_cast<double>(i)).mid();
    if (u <= l) continue;
    const double m = Interval(l, u).mid();
    const Interval dl = Interval(l) - m, du = Interval(u) - m;
    const Jet<Interval> at_m = g(Jet<Interval>::variable(Interval(m), order));
    const Jet<Interval> over = g(Jet<Interval>::variable(Interval(l, u), order));
    Interval piece(0.0);
    for (int k = 0; k < order; ++k) piece += at_m[k] * quadrature_detail::moment(dl, du, k);
    piece += over[order] * quadrature_detail::moment(dl, du, order);
    total += piece;
    l = u;
  }
  return total;
}

}  // namespace ovm
