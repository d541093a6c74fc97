// The rigorous interval type: Boost.Interval endpoints with outward-rounded arithmetic,
// and elementary functions with correctly rounded directed bounds (MPFR, see elementary.cpp).
#pragma once

#ifdef __FAST_MATH__
#error "ovmcert must not be built with -ffast-math: it breaks IEEE rounding, hence soundness"
#endif

#include <boost/numeric/interval.hpp>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ovm/arithmetic/rounding.hpp"

namespace ovm {

// Raised when an interval operation leaves its domain (log of an interval reaching 0,
// division by an interval containing 0, ...). Never silently clipped.
class DomainError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

namespace bi = boost::numeric::interval_lib;
// Outward rounding by error-free transformations in round-to-nearest (rounding.hpp): the
// correctly rounded directed bounds, without the cost of switching the rounding mode.
using BoostInterval =
    boost::numeric::interval<double, bi::policies<ErrorFreeRounding, bi::checking_strict<double>>>;

class Interval {
 public:
  Interval() : v_(0.0) {}
  Interval(double x);  // NOLINT: a double is exactly a point interval
  Interval(double lo, double hi);
  explicit Interval(const BoostInterval& v) : v_(v) {}

  // The smallest interval of doubles that contains the exact decimal `text`
  // (for example "0.1"); throws std::invalid_argument on anything but a finite decimal.
  static Interval from_decimal(std::string_view text);
  static Interval hull(const Interval& a, const Interval& b);
  static Interval whole();

  double lo() const { return v_.lower(); }
  double hi() const { return v_.upper(); }
  double mid() const;    // a double inside the interval
  double width() const;  // rounded up
  double rad() const;    // rounded up
  double mag() const;    // max |x|
  double mig() const;    // min |x|
  bool is_point() const { return lo() == hi(); }
  bool contains(double x) const { return lo() <= x && x <= hi(); }
  bool contains(const Interval& o) const { return lo() <= o.lo() && o.hi() <= hi(); }
  bool interior_contains(const Interval& o) const { return lo() < o.lo() && o.hi() < hi(); }
  bool overlaps(const Interval& o) const { return lo() <= o.hi() && o.lo() <= hi(); }
  const BoostInterval& boost() const { return v_; }

  Interval& operator+=(const Interval& o);
  Interval& operator-=(const Interval& o);
  Interval& operator*=(const Interval& o);
  Interval& operator/=(const Interval& o);  // DomainError if o contains 0

 private:
  BoostInterval v_;
};

Interval operator-(const Interval& a);
Interval operator+(const Interval& a, const Interval& b);
Interval operator-(const Interval& a, const Interval& b);
Interval operator*(const Interval& a, const Interval& b);
Interval operator/(const Interval& a, const Interval& b);
inline Interval operator+(const Interval& a, double b) {
  return a + Interval(b);
}
inline Interval operator+(double a, const Interval& b) {
  return Interval(a) + b;
}
inline Interval operator-(const Interval& a, double b) {
  return a - Interval(b);
}
inline Interval operator-(double a, const Interval& b) {
  return Interval(a) - b;
}
inline Interval operator*(const Interval& a, double b) {
  return a * Interval(b);
}
inline Interval operator*(double a, const Interval& b) {
  return Interval(a) * b;
}
inline Interval operator/(const Interval& a, double b) {
  return a / Interval(b);
}
inline Interval operator/(double a, const Interval& b) {
  return Interval(a) / b;
}

// Certain comparisons: true only if the relation holds for every pair of points.
inline bool certainly_lt(const Interval& a, const Interval& b) {
  return a.hi() < b.lo();
}
inline bool certainly_le(const Interval& a, const Interval& b) {
  return a.hi() <= b.lo();
}
inline bool certainly_gt(const Interval& a, const Interval& b) {
  return a.lo() > b.hi();
}
inline bool certainly_ge(const Interval& a, const Interval& b) {
  return a.lo() >= b.hi();
}

Interval sqr(const Interval& x);
Interval abs(const Interval& x);
Interval min(const Interval& a, const Interval& b);
Interval max(const Interval& a, const Interval& b);
Interval intersect(const Interval& a, const Interval& b);  // DomainError if disjoint

// Elementary functions: each endpoint correctly rounded in its direction.
Interval sqrt(const Interval& x);  // domain [0, inf)
Interval exp(const Interval& x);
Interval expm1(const Interval& x);
Interval log(const Interval& x);    // domain (0, inf)
Interval log1p(const Interval& x);  // domain (-1, inf)
Interval tanh(const Interval& x);
Interval atanh(const Interval& x);     // domain (-1, 1)
Interval log_cosh(const Interval& x);  // log(cosh(x)), even and not monotone

// Point versions for the double instantiation of the model templates, so that model code
// calls one unqualified name for every scalar type.
inline double sqr(double x) {
  return x * x;
}
inline double abs(double x) {
  return std::fabs(x);
}
inline double min(double a, double b) {
  return std::fmin(a, b);
}
inline double max(double a, double b) {
  return std::fmax(a, b);
}
inline double sqrt(double x) {
  return std::sqrt(x);
}
inline double exp(double x) {
  return std::exp(x);
}
inline double expm1(double x) {
  return std::expm1(x);
}
inline double log(double x) {
  return std::log(x);
}
inline double log1p(double x) {
  return std::log1p(x);
}
inline double tanh(double x) {
  return std::tanh(x);
}
inline double atanh(double x) {
  return std::atanh(x);
}
inline double log_cosh(double x) {
  const double a = std::fabs(x);
  return a + std::log1p(std::exp(-2 * a)) - std::numbers::ln2;
}

// Exact binary representation of a double, e.g. "0x1.fc2d0aa2f4b8cp+0".
std::string hex(double x);

}  // namespace ovm
