// Truncated Taylor series (jets) in one variable: c[k] = f^(k)(t0) / k!, for k <= order.
// Over T = Interval every coefficient is an enclosure; the recurrences are the standard ones
// of automatic differentiation, so the model templates run on jets unchanged.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "ovm/arithmetic/interval.hpp"

namespace ovm {

// The largest order of a Jet unless its second argument says otherwise.
inline constexpr int kJetCapacity = 40;

// N: the largest order the jet can hold (its storage; the results do not depend on it).
template <class T, int N = kJetCapacity>
class Jet {
 public:
  static constexpr int kMaxOrder = N;

  Jet() : order_(0) { c_.fill(T(0.0)); }
  template <class C>
  requires std::is_constructible_v<T, C> Jet(const C& value, int order = 0)
      : order_(check(order)) {  // NOLINT: a constant
    c_.fill(T(0.0));
    c_[0] = T(value);
  }
  // The independent variable t0 + (t - t0).
  static Jet variable(const T& t0, int order) {
    Jet j(t0, order);
    if (order >= 1) j.c_[1] = T(1.0);
    return j;
  }

  int order() const { return order_; }
  const T& operator[](int k) const { return c_[k]; }
  T& operator[](int k) { return c_[k]; }
  const T& value() const { return c_[0]; }

  // An order-0 jet is a constant (its higher coefficients are 0), so the result has the
  // higher order. Two jets of different positive orders are truncated differently: their
  // combination would have wrong higher coefficients, so it is refused.
  int combined_order(const Jet& o) const {
    if (order_ > 0 && o.order_ > 0 && order_ != o.order_) {
      throw std::invalid_argument("jets of different orders " + std::to_string(order_) + " and " +
                                  std::to_string(o.order_) + " cannot be combined");
    }
    return std::max(order_, o.order_);
  }
  Jet& operator+=(const Jet& o) {
    order_ = combined_order(o);
    for (int k = 0; k <= order_; ++k) c_[k] = c_[k] + o.c_[k];
    return *this;
  }
  Jet& operator-=(const Jet& o) {
    order_ = combined_order(o);
    for (int k = 0; k <= order_; ++k) c_[k] = c_[k] - o.c_[k];
    return *this;
  }

 private:
  static int check(int order) {
    if (order < 0 || order > kMaxOrder) throw std::invalid_argument("jet order out of range");
    return order;
  }
  std::array<T, kMaxOrder + 1> c_;
  int order_;
};

namespace jet_detail {
template <class T, int N>
int common_order(const Jet<T, N>& a, const Jet<T, N>& b) {
  return a.combined_order(b);
}
// sum_{i=lo}^{hi} a_i b_{k-i}
template <class T, int N>
T convolution(const Jet<T, N>& a, const Jet<T, N>& b, int k, int lo, int hi) {
  T s(0.0);
  for (int i = lo; i <= hi; ++i) s = s + a[i] * b[k - i];
  return s;
}
// The jet g with g' = a' q, g(t0) = g0: g_k = (1/k) sum_{i=1}^k i a_i q_{k-i}.
template <class T, int N>
T integrate_step(const Jet<T, N>& a, const Jet<T, N>& q, int k) {
  T s(0.0);
  for (int i = 1; i <= k; ++i) s = s + (a[i] * q[k - i]) * static_cast<double>(i);
  return s / static_cast<double>(k);
}
}  // namespace jet_detail

template <class T, int N>
Jet<T, N> operator-(const Jet<T, N>& a) {
  Jet<T, N> r(T(0.0), a.order());
  for (int k = 0; k <= a.order(); ++k) r[k] = -a[k];
  return r;
}
template <class T, int N>
Jet<T, N> operator+(Jet<T, N> a, const Jet<T, N>& b) {
  if (b.order() > a.order()) return Jet<T, N>(b) += a;
  return a += b;
}
template <class T, int N>
Jet<T, N> operator-(Jet<T, N> a, const Jet<T, N>& b) {
  if (b.order() > a.order()) return -(Jet<T, N>(b) -= a);
  return a -= b;
}
template <class T, int N>
Jet<T, N> operator*(const Jet<T, N>& a, const Jet<T, N>& b) {
  const int n = jet_detail::common_order(a, b);
  Jet<T, N> r(T(0.0), n);
  for (int k = 0; k <= n; ++k) r[k] = jet_detail::convolution(a, b, k, 0, k);
  return r;
}
template <class T, int N>
Jet<T, N> operator/(const Jet<T, N>& a, const Jet<T, N>& b) {
  const int n = jet_detail::common_order(a, b);
  Jet<T, N> r(T(0.0), n);
  for (int k = 0; k <= n; ++k) r[k] = (a[k] - jet_detail::convolution(b, r, k, 1, k)) / b[0];
  return r;
}

// Mixed operations with a constant of the coefficient type (or a double).
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator+(Jet<T, N> a, const C& b) {
  a[0] = a[0] + T(b);
  return a;
}
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator+(const C& a, Jet<T, N> b) {
  b[0] = T(a) + b[0];
  return b;
}
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator-(Jet<T, N> a, const C& b) {
  a[0] = a[0] - T(b);
  return a;
}
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator-(const C& a, const Jet<T, N>& b) {
  Jet<T, N> r = -b;
  r[0] = T(a) + r[0];
  return r;
}
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator*(Jet<T, N> a, const C& b) {
  const T s(b);
  for (int k = 0; k <= a.order(); ++k) a[k] = a[k] * s;
  return a;
}
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator*(const C& a, Jet<T, N> b) {
  const T s(a);
  for (int k = 0; k <= b.order(); ++k) b[k] = s * b[k];
  return b;
}
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator/(Jet<T, N> a, const C& b) {
  const T s(b);
  for (int k = 0; k <= a.order(); ++k) a[k] = a[k] / s;
  return a;
}
template <class T, int N, class C>
requires std::is_constructible_v<T, C> Jet<T, N>
operator/(const C& a, const Jet<T, N>& b) {
  return Jet<T, N>(T(a), b.order()) / b;
}

// The square, with sqr on the coefficient pairs that meet themselves (tighter than a * a).
template <class T, int N>
Jet<T, N> sqr(const Jet<T, N>& a) {
  Jet<T, N> r(T(0.0), a.order());
  for (int k = 0; k <= a.order(); ++k) {
    T s(0.0);
    for (int i = 0; 2 * i < k; ++i) s = s + a[i] * a[k - i];
    s = s * 2.0;
    if (k % 2 == 0) s = s + sqr(a[k / 2]);
    r[k] = s;
  }
  return r;
}

template <class T, int N>
Jet<T, N> sqrt(const Jet<T, N>& a) {
  Jet<T, N> r(sqrt(a[0]), a.order());
  for (int k = 1; k <= a.order(); ++k) {
    r[k] = (a[k] - jet_detail::convolution(r, r, k, 1, k - 1)) / (2.0 * r[0]);
  }
  return r;
}

template <class T, int N>
Jet<T, N> exp(const Jet<T, N>& a) {
  Jet<T, N> r(exp(a[0]), a.order());
  for (int k = 1; k <= a.order(); ++k) r[k] = jet_detail::integrate_step(a, r, k);
  return r;
}

template <class T, int N>
Jet<T, N> log(const Jet<T, N>& a) {
  Jet<T, N> r(log(a[0]), a.order());
  for (int k = 1; k <= a.order(); ++k) {
    T s(0.0);
    for (int i = 1; i < k; ++i) s = s + (r[i] * a[k - i]) * static_cast<double>(i);
    r[k] = (a[k] - s / static_cast<double>(k)) / a[0];
  }
  return r;
}

// tanh: t' = (1 - t^2) a', with s = 1 - t^2 built alongside.
template <class T, int N>
Jet<T, N> tanh(const Jet<T, N>& a) {
  const int n = a.order();
  Jet<T, N> t(tanh(a[0]), n);
  Jet<T, N> s(1.0 - sqr(t[0]), n);
  for (int k = 1; k <= n; ++k) {
    t[k] = jet_detail::integrate_step(a, s, k);
    s[k] = -jet_detail::convolution(t, t, k, 0, k);
  }
  return t;
}

// log cosh: L' = tanh(a) a'.
template <class T, int N>
Jet<T, N> log_cosh(const Jet<T, N>& a) {
  const Jet<T, N> t = tanh(a);
  Jet<T, N> r(log_cosh(a[0]), a.order());
  for (int k = 1; k <= a.order(); ++k) r[k] = jet_detail::integrate_step(a, t, k);
  return r;
}

// atanh: A' = a' / (1 - a^2).
template <class T, int N>
Jet<T, N> atanh(const Jet<T, N>& a) {
  const Jet<T, N> q = 1.0 / (1.0 - sqr(a));
  Jet<T, N> r(atanh(a[0]), a.order());
  for (int k = 1; k <= a.order(); ++k) r[k] = jet_detail::integrate_step(a, q, k);
  return r;
}

}  // namespace ovm
