// Elementary functions on intervals with directed bounds from MPFR. Each bound is the MPFR
// result rounded toward -inf (lower) or +inf (upper); the conversion to double is rounded in
// the same direction, so every endpoint is a valid bound even for subnormal or overflowing
// results.
#include <mpfr.h>

#include <cmath>
#include <string>

#include "ovm/arithmetic/decimal.hpp"
#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/mpfr_value.hpp"

namespace ovm {

namespace {

using Mp = MpfrValue;

using MpfrUnary = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t);

double directed(MpfrUnary f, double x, mpfr_rnd_t rnd) {
  thread_local Mp arg(53), res(53);
  mpfr_set_d(arg.get(), x, MPFR_RNDN);  // exact: a double has 53 bits
  f(res.get(), arg.get(), rnd);
  return mpfr_get_d(res.get(), rnd);
}

// An increasing function: lower bound at lo rounded down, upper bound at hi rounded up.
Interval increasing(MpfrUnary f, const Interval& x) {
  return Interval(directed(f, x.lo(), MPFR_RNDD), directed(f, x.hi(), MPFR_RNDU));
}

[[noreturn]] void domain(const char* fn, const Interval& x, const char* allowed) {
  throw DomainError(std::string(fn) + " of [" + hex(x.lo()) + ", " + hex(x.hi()) +
                    "]: argument must lie in " + allowed);
}

// log(cosh(a)) for a >= 0, rounded in direction rnd (RNDD or RNDU).
double log_cosh_directed(double a, mpfr_rnd_t rnd) {
  const bool up = rnd == MPFR_RNDU;
  const mpfr_rnd_t opp = up ? MPFR_RNDD : MPFR_RNDU;
  constexpr mpfr_prec_t prec = 256;
  thread_local Mp x(prec), s(prec), t(prec), acc(prec);
  mpfr_set_d(x.get(), a, MPFR_RNDN);
  if (a < 0x1p-10) {
    // Alternating Taylor series x^2/2 - x^4/12 + x^6/45 - 17 x^8/2520 + ..., whose terms
    // decrease for |x| < pi/2: stopping after a positive term gives an upper bound, after a
    // negative term a lower bound.
    mpfr_sqr(s.get(), x.get(), MPFR_RNDN);          // exact: 106 bits
    mpfr_div_ui(acc.get(), s.get(), 2, MPFR_RNDN);  // exact
    mpfr_sqr(t.get(), s.get(), opp);
    mpfr_div_ui(t.get(), t.get(), 12, opp);
    mpfr_sub(acc.get(), acc.get(), t.get(), rnd);
    mpfr_pow_ui(t.get(), s.get(), 3, rnd);
    mpfr_div_ui(t.get(), t.get(), 45, rnd);
    mpfr_add(acc.get(), acc.get(), t.get(), rnd);
    if (!up) {
      mpfr_pow_ui(t.get(), s.get(), 4, MPFR_RNDU);
      mpfr_mul_ui(t.get(), t.get(), 17, MPFR_RNDU);
      mpfr_div_ui(t.get(), t.get(), 2520, MPFR_RNDU);
      mpfr_sub(acc.get(), acc.get(), t.get(), MPFR_RNDD);
    }
  } else {
    // log cosh a = a - log 2 + log1p(exp(-2a)), exact for a >= 0 and free of overflow.
    mpfr_mul_si(t.get(), x.get(), -2, MPFR_RNDN);  // exact
    mpfr_exp(t.get(), t.get(), rnd);
    mpfr_log1p(t.get(), t.get(), rnd);
    mpfr_const_log2(s.get(), opp);
    mpfr_sub(acc.get(), x.get(), s.get(), rnd);
    mpfr_add(acc.get(), acc.get(), t.get(), rnd);
  }
  const double r = mpfr_get_d(acc.get(), rnd);
  return r < 0 ? 0.0 : r;  // log cosh >= 0
}

double decimal_directed(const std::string& s, mpfr_rnd_t rnd) {
  thread_local Mp v(53);
  mpfr_strtofr(v.get(), s.c_str(), nullptr, 10, rnd);
  return mpfr_get_d(v.get(), rnd);
}

}  // namespace

Interval Interval::from_decimal(std::string_view text) {
  const std::string s(text);
  if (!parse_decimal(s)) throw std::invalid_argument("not a decimal number: \"" + s + "\"");
  const Interval r(decimal_directed(s, MPFR_RNDD), decimal_directed(s, MPFR_RNDU));
  if (std::isinf(r.lo()) || std::isinf(r.hi())) {
    throw std::invalid_argument("decimal out of the double range: \"" + s + "\"");
  }
  return r;
}

Interval sqrt(const Interval& x) {
  if (x.lo() < 0) domain("sqrt", x, "[0, inf)");
  return increasing(mpfr_sqrt, x);
}
Interval exp(const Interval& x) {
  return increasing(mpfr_exp, x);
}
Interval expm1(const Interval& x) {
  return increasing(mpfr_expm1, x);
}
Interval log(const Interval& x) {
  if (x.lo() <= 0) domain("log", x, "(0, inf)");
  return increasing(mpfr_log, x);
}
Interval log1p(const Interval& x) {
  if (x.lo() <= -1) domain("log1p", x, "(-1, inf)");
  return increasing(mpfr_log1p, x);
}
Interval tanh(const Interval& x) {
  return increasing(mpfr_tanh, x);
}
Interval atanh(const Interval& x) {
  if (x.lo() <= -1 || x.hi() >= 1) domain("atanh", x, "(-1, 1)");
  return increasing(mpfr_atanh, x);
}

Interval log_cosh(const Interval& x) {
  // Even, decreasing on (-inf, 0], increasing on [0, inf).
  const double a_lo = x.mig();
  const double a_hi = x.mag();
  return Interval(log_cosh_directed(a_lo, MPFR_RNDD), log_cosh_directed(a_hi, MPFR_RNDU));
}

}  // namespace ovm
