#include "ovm/arithmetic/interval.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace ovm {

namespace {
void check_order(double lo, double hi) {
  if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
    throw DomainError("interval with invalid endpoints [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
  }
}
}  // namespace

Interval::Interval(double x) : v_((check_order(x, x), x)) {}
Interval::Interval(double lo, double hi) : v_((check_order(lo, hi), lo), hi) {}

Interval Interval::hull(const Interval& a, const Interval& b) {
  return Interval(boost::numeric::hull(a.v_, b.v_));
}
Interval Interval::whole() {
  return Interval(-std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity());
}

double Interval::mid() const {
  if (std::isinf(lo()) && std::isinf(hi())) return 0.0;
  if (std::isinf(lo())) return hi() > 0 ? 0.0 : hi();
  if (std::isinf(hi())) return lo() < 0 ? 0.0 : lo();
  const double m = 0.5 * lo() + 0.5 * hi();
  return std::fmin(std::fmax(m, lo()), hi());
}
double Interval::width() const {
  return boost::numeric::width(v_);
}
double Interval::rad() const {
  return (Interval(width()) / 2.0).hi();
}
double Interval::mag() const {
  return std::fmax(std::fabs(lo()), std::fabs(hi()));
}
double Interval::mig() const {
  if (lo() <= 0 && 0 <= hi()) return 0.0;
  return std::fmin(std::fabs(lo()), std::fabs(hi()));
}

Interval& Interval::operator+=(const Interval& o) {
  return *this = *this + o;
}
Interval& Interval::operator-=(const Interval& o) {
  return *this = *this - o;
}
Interval& Interval::operator*=(const Interval& o) {
  return *this = *this * o;
}
Interval& Interval::operator/=(const Interval& o) {
  return *this = *this / o;
}

Interval operator-(const Interval& a) {
  return Interval(-a.boost());
}
Interval operator+(const Interval& a, const Interval& b) {
  return Interval(a.boost() + b.boost());
}
Interval operator-(const Interval& a, const Interval& b) {
  return Interval(a.boost() - b.boost());
}
Interval operator*(const Interval& a, const Interval& b) {
  return Interval(a.boost() * b.boost());
}
Interval operator/(const Interval& a, const Interval& b) {
  if (b.lo() <= 0 && 0 <= b.hi()) {
    throw DomainError("division by an interval containing 0: [" + hex(b.lo()) + ", " + hex(b.hi()) +
                      "]");
  }
  return Interval(a.boost() / b.boost());
}

Interval sqr(const Interval& x) {
  return Interval(boost::numeric::square(x.boost()));
}
Interval abs(const Interval& x) {
  return Interval(boost::numeric::abs(x.boost()));
}
Interval min(const Interval& a, const Interval& b) {
  return Interval(std::fmin(a.lo(), b.lo()), std::fmin(a.hi(), b.hi()));
}
Interval max(const Interval& a, const Interval& b) {
  return Interval(std::fmax(a.lo(), b.lo()), std::fmax(a.hi(), b.hi()));
}
Interval intersect(const Interval& a, const Interval& b) {
  const double lo = std::fmax(a.lo(), b.lo());
  const double hi = std::fmin(a.hi(), b.hi());
  if (lo > hi) throw DomainError("intersection of disjoint intervals");
  return Interval(lo, hi);
}

std::string hex(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

}  // namespace ovm
