// Jets in two variables as jets of jets: in Jet<Jet<T>> the outer index is the power of
// (x - x0), the inner one the power of (y - y0), so c[i][j] = d^i_x d^j_y f(x0, y0) / (i! j!).
// Truncation is per variable (i <= nx, j <= ny), which products respect, so the model's
// templates run on them unchanged. Also: the derivative and the truncation of a jet.
#pragma once

#include <algorithm>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"

namespace ovm {

// NX, NY: the largest orders in x and in y (the storage, see Jet).
template <class T, int NX = kJetCapacity, int NY = kJetCapacity>
using Jet2 = Jet<Jet<T, NY>, NX>;

// The variables x and y of a bivariate jet of orders (nx, ny) about (x0, y0).
template <class T, int NX = kJetCapacity, int NY = kJetCapacity>
Jet2<T, NX, NY> jet2_x(const T& x0, int nx, int ny) {
  Jet2<T, NX, NY> j(Jet<T, NY>(x0, ny), nx);
  if (nx >= 1) j[1] = Jet<T, NY>(1.0, ny);
  return j;
}
template <class T, int NX = kJetCapacity, int NY = kJetCapacity>
Jet2<T, NX, NY> jet2_y(const T& y0, int nx, int ny) {
  return Jet2<T, NX, NY>(Jet<T, NY>::variable(y0, ny), nx);
}

// d/dt of a jet of order n, a jet of order n - 1 (a constant's derivative is 0).
template <class T, int N>
Jet<T, N> derivative(const Jet<T, N>& a) {
  const int n = std::max(a.order() - 1, 0);
  Jet<T, N> r(T(0.0), n);
  for (int k = 0; k < a.order(); ++k) r[k] = a[k + 1] * static_cast<double>(k + 1);
  return r;
}

// The same jet truncated to order n <= a.order().
template <class T, int N>
Jet<T, N> truncated(const Jet<T, N>& a, int n) {
  Jet<T, N> r(T(0.0), n);
  for (int k = 0; k <= std::min(n, a.order()); ++k) r[k] = a[k];
  return r;
}

// d/dx and d/dy of a bivariate jet, each truncated to orders (nx, ny).
template <class T, int NX, int NY>
Jet<Jet<T, NY>, NX> d_dx(const Jet<Jet<T, NY>, NX>& a, int nx, int ny) {
  const Jet<Jet<T, NY>, NX> d = truncated(derivative(a), nx);
  Jet<Jet<T, NY>, NX> r(Jet<T, NY>(T(0.0), ny), nx);
  for (int i = 0; i <= nx; ++i) r[i] = truncated(d[i], ny);
  return r;
}
template <class T, int NX, int NY>
Jet<Jet<T, NY>, NX> d_dy(const Jet<Jet<T, NY>, NX>& a, int nx, int ny) {
  Jet<Jet<T, NY>, NX> r(Jet<T, NY>(T(0.0), ny), nx);
  for (int i = 0; i <= std::min(nx, a.order()); ++i) r[i] = truncated(derivative(a[i]), ny);
  return r;
}

}  // namespace ovm
