// Directed rounding without switching the rounding mode: a Boost.Interval rounding policy
// that computes each operation in round-to-nearest and recovers the exact error with an
// error-free transformation (TwoSum for + and -, FMA for *, / and sqrt). The sign of the
// error says on which side of the rounded result the exact value lies, so every bound is the
// correctly rounded directed result. Where the transformation is not exact (underflow,
// overflow, infinities) the bound falls back to the neighbouring double, which is always
// valid for round-to-nearest. The only assumption is that the mode is round-to-nearest,
// which the start-up self-test (selftest.hpp) checks.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace ovm {

// The neighbouring doubles (next_up(+inf) = +inf, next_down(-inf) = -inf).
inline double next_up(double x) {
  if (std::isnan(x) || x == std::numeric_limits<double>::infinity()) return x;
  if (x == 0) return std::numeric_limits<double>::denorm_min();
  const auto b = std::bit_cast<std::uint64_t>(x);
  return std::bit_cast<double>(x > 0 ? b + 1 : b - 1);
}
inline double next_down(double x) {
  return -next_up(-x);
}

struct ErrorFreeRounding {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kMax = std::numeric_limits<double>::max();
  // Products, quotients and square roots whose exact error is representable: away from the
  // subnormal range and from overflow.
  static constexpr double kTiny = 0x1p-960;
  static constexpr double kHuge = 0x1p+1000;

  // Bounds from a rounded result r and the sign of (exact - r): -1, 0, +1, or 2 when unknown.
  static double down(double r, int sign) { return sign == 0 || sign == 1 ? r : next_down(r); }
  static double up(double r, int sign) { return sign == 0 || sign == -1 ? r : next_up(r); }
  // A product or quotient of operands of equal signs is >= 0, of opposite signs <= 0: a
  // widened bound that crossed 0 after underflow is brought back to 0.
  static double nonneg_if(bool cond, double lo) { return cond && lo < 0 ? 0.0 : lo; }
  static double nonpos_if(bool cond, double hi) { return cond && hi > 0 ? -0.0 : hi; }
  static int sign_of(double err) {
    if (err > 0) return 1;
    if (err < 0) return -1;
    return err == 0 ? 0 : 2;  // NaN: unknown
  }

  // x + y: TwoSum (exact in round-to-nearest whenever x + y does not overflow).
  static int add_sign(double x, double y, double s) {
    if (!std::isfinite(s)) return 2;
    const double bp = s - x;
    const double ap = s - bp;
    return sign_of((x - ap) + (y - bp));
  }
  static double add_down(double x, double y) {
    const double s = x + y;
    if (std::isnan(s)) return -kInf;
    if (std::isinf(s)) return (std::isfinite(x) && std::isfinite(y) && s > 0) ? kMax : s;
    return down(s, add_sign(x, y, s));
  }
  static double add_up(double x, double y) {
    const double s = x + y;
    if (std::isnan(s)) return kInf;
    if (std::isinf(s)) return (std::isfinite(x) && std::isfinite(y) && s < 0) ? -kMax : s;
    return up(s, add_sign(x, y, s));
  }
  static double sub_down(double x, double y) { return add_down(x, -y); }
  static double sub_up(double x, double y) { return add_up(x, -y); }

  // x * y: the error fma(x, y, -p) is exact when p is neither tiny nor huge.
  static int mul_sign(double x, double y, double p) {
    const double a = std::fabs(p);
    if (!(a >= kTiny && a <= kHuge)) return p == 0 && (x == 0 || y == 0) ? 0 : 2;
    return sign_of(std::fma(x, y, -p));
  }
  static double mul_down(double x, double y) {
    const double p = x * y;
    if (std::isnan(p)) return -kInf;
    if (std::isinf(p)) return (std::isfinite(x) && std::isfinite(y) && p > 0) ? kMax : p;
    return nonneg_if(std::signbit(x) == std::signbit(y), down(p, mul_sign(x, y, p)));
  }
  static double mul_up(double x, double y) {
    const double p = x * y;
    if (std::isnan(p)) return kInf;
    if (std::isinf(p)) return (std::isfinite(x) && std::isfinite(y) && p < 0) ? -kMax : p;
    return nonpos_if(std::signbit(x) != std::signbit(y), up(p, mul_sign(x, y, p)));
  }

  // x / y: the remainder fma(-q, y, x) = x - q y is exact for a rounded-to-nearest q when
  // q and x are neither tiny nor huge; sign(exact - q) = sign(remainder) * sign(y).
  static int div_sign(double x, double y, double q) {
    const double a = std::fabs(q), ax = std::fabs(x);
    if (q == 0 && x == 0) return 0;
    if (!(a >= kTiny && a <= kHuge && ax >= kTiny && ax <= kHuge && std::isfinite(y))) return 2;
    const double r = std::fma(-q, y, x);
    return sign_of(y > 0 ? r : -r);
  }
  static double div_down(double x, double y) {
    const double q = x / y;
    if (std::isnan(q)) return -kInf;
    if (std::isinf(q)) return (std::isfinite(x) && y != 0 && q > 0) ? kMax : q;
    return nonneg_if(std::signbit(x) == std::signbit(y), down(q, div_sign(x, y, q)));
  }
  static double div_up(double x, double y) {
    const double q = x / y;
    if (std::isnan(q)) return kInf;
    if (std::isinf(q)) return (std::isfinite(x) && y != 0 && q < 0) ? -kMax : q;
    return nonpos_if(std::signbit(x) != std::signbit(y), up(q, div_sign(x, y, q)));
  }

  // sqrt x: the residual fma(-s, s, x) = x - s^2 is exact away from underflow.
  static int sqrt_sign(double x, double s) {
    if (x == 0 || std::isinf(x)) return 0;
    if (!(x >= kTiny)) return 2;
    return sign_of(std::fma(-s, s, x));
  }
  static double sqrt_down(double x) {
    const double s = std::sqrt(x);
    return std::isnan(s) ? -kInf : down(s, sqrt_sign(x, s));
  }
  static double sqrt_up(double x) {
    const double s = std::sqrt(x);
    return std::isnan(s) ? kInf : up(s, sqrt_sign(x, s));
  }

  static double median(double x, double y) { return x / 2 + y / 2; }
  static double int_down(double x) { return std::floor(x); }
  static double int_up(double x) { return std::ceil(x); }
  template <class U>
  static double conv_down(const U& v) {
    const double r = static_cast<double>(v);
    if constexpr (std::is_floating_point_v<U> && sizeof(U) <= sizeof(double)) return r;
    return static_cast<long double>(r) <= static_cast<long double>(v) ? r : next_down(r);
  }
  template <class U>
  static double conv_up(const U& v) {
    const double r = static_cast<double>(v);
    if constexpr (std::is_floating_point_v<U> && sizeof(U) <= sizeof(double)) return r;
    return static_cast<long double>(r) >= static_cast<long double>(v) ? r : next_up(r);
  }
};

}  // namespace ovm
