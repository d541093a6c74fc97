// A high-precision reference trajectory of E:B_dynamic with alpha = beta = d = v0 = 1,
//   x' = y,  y' = -(tanh(x - 2) + tanh 2 - 1 + y) - y/x^2,
// by a Taylor series method at 256 bits (order 40, steps chosen so that the last two terms are
// below 1e-40 and h is at most x/4, well inside the radius of convergence set by x = 0). The
// recurrences are written here on MPFR numbers, independently of the model templates and of
// ode.hpp. Its error is far below the 1e-16 scale of the enclosures it checks. Not rigorous:
// a second computation for the tests.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "mpfr_ref.hpp"

namespace ref {

struct FlowPoint {
  Big t, x, y;
};

// The Taylor coefficients of (x, y) at (x0, y0), orders 0..n.
inline std::array<std::vector<Big>, 2> flow_coefficients(const Big& x0, const Big& y0, int n) {
  static const Big tanh2 = tanh(Big(2.0));
  std::vector<Big> x(n + 1), y(n + 1), T(n + 1), S(n + 1), s(n + 1), q(n + 1);
  x[0] = x0;
  y[0] = y0;
  for (int k = 0; k < n; ++k) {
    // T = tanh(x - 2), S = 1 - T^2 (T' = S x'), s = x^2, q = 1/s.
    if (k == 0) {
      T[0] = tanh(x[0] - Big(2.0));
    } else {
      Big acc;
      for (int i = 1; i <= k; ++i) acc = acc + Big(static_cast<double>(i)) * x[i] * S[k - i];
      T[k] = acc / Big(static_cast<double>(k));
    }
    Big tt;
    for (int i = 0; i <= k; ++i) tt = tt + T[i] * T[k - i];
    S[k] = (k == 0 ? Big(1.0) : Big(0.0)) - tt;
    Big ss;
    for (int i = 0; i <= k; ++i) ss = ss + x[i] * x[k - i];
    s[k] = ss;
    Big qq;
    for (int i = 1; i <= k; ++i) qq = qq + s[i] * q[k - i];
    q[k] = k == 0 ? Big(1.0) / s[0] : -qq / s[0];
    Big yq;
    for (int i = 0; i <= k; ++i) yq = yq + y[i] * q[k - i];
    const Big g = -(T[k] + (k == 0 ? tanh2 - Big(1.0) : Big(0.0)) + y[k]) - yq;
    const Big k1(static_cast<double>(k + 1));
    x[k + 1] = y[k] / k1;
    y[k + 1] = g / k1;
  }
  return {x, y};
}

// The trajectory from (x0, y0) at t0 at each of the ascending times (>= t0).
inline std::vector<FlowPoint> flow_reference(const Big& x0, const Big& y0, const Big& t0,
                                             const std::vector<Big>& times) {
  constexpr int n = 40;
  std::vector<FlowPoint> out;
  Big t = t0, x = x0, y = y0;
  std::size_t next = 0;
  while (next < times.size()) {
    const auto c = flow_coefficients(x, y, n);
    double m = 0;
    for (int k = n - 1; k <= n; ++k) {
      const double a = std::fmax(std::fabs(c[0][k].to_double()), std::fabs(c[1][k].to_double()));
      if (a > 0) m = std::fmax(m, std::pow(a / 1e-40, 1.0 / k));
    }
    const double h = std::fmin(m > 0 ? 1.0 / m : 1.0, std::fabs(x.to_double()) / 4.0);
    const Big t_end = t + Big(h);
    auto eval = [&](const Big& s, int i) {
      Big acc = c[i][n];
      for (int k = n - 1; k >= 0; --k) acc = acc * s + c[i][k];
      return acc;
    };
    while (next < times.size() && !(t_end < times[next])) {
      const Big s = times[next] - t;
      out.push_back({times[next], eval(s, 0), eval(s, 1)});
      ++next;
    }
    const Big s(h);
    x = eval(s, 0);
    y = eval(s, 1);
    t = t_end;
  }
  return out;
}

}  // namespace ref
