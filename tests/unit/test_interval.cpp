// Unit tests of ovm::Interval: construction, decimal enclosures (checked against MPFR),
// special values and domain errors of the elementary functions, division by intervals that
// contain 0, infinite endpoints, and the square's sign.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cfenv>
#include <cfloat>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "random_args.hpp"

namespace {

using ovm::DomainError;
using ovm::Interval;
using rnd::kInf;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The exact decimal s, rounded at 1024 bits in direction rnd, then to a double in the same
// direction (= the correctly rounded directed double of s).
double decimal_rounded(const std::string& s, mpfr_rnd_t rnd) {
  mpfr_t v;
  mpfr_init2(v, 1024);
  mpfr_strtofr(v, s.c_str(), nullptr, 10, rnd);
  const double d = mpfr_get_d(v, rnd);
  mpfr_clear(v);
  return d;
}

// The exact decimal s lies in I (exact comparison: lo <= RD(s) iff lo <= s for a double lo).
bool encloses_decimal(const Interval& I, const std::string& s) {
  mpfr_t d, u;
  mpfr_inits2(1024, d, u, static_cast<mpfr_ptr>(nullptr));
  mpfr_strtofr(d, s.c_str(), nullptr, 10, MPFR_RNDD);
  mpfr_strtofr(u, s.c_str(), nullptr, 10, MPFR_RNDU);
  const bool ok = mpfr_cmp_d(d, I.lo()) >= 0 && mpfr_cmp_d(u, I.hi()) <= 0;
  mpfr_clears(d, u, static_cast<mpfr_ptr>(nullptr));
  return ok;
}

TEST(Interval, ConstructionRejectsNaNAndReversedEnds) {
  EXPECT_THROW(Interval{kNaN}, DomainError);
  EXPECT_THROW(Interval(kNaN, 1.0), DomainError);
  EXPECT_THROW(Interval(0.0, kNaN), DomainError);
  EXPECT_THROW(Interval(2.0, 1.0), DomainError);
  const Interval x(-1.0, 3.0);
  EXPECT_EQ(x.lo(), -1.0);
  EXPECT_EQ(x.hi(), 3.0);
  EXPECT_TRUE(x.contains(0.0));
  EXPECT_FALSE(x.contains(3.5));
  EXPECT_EQ(x.width(), 4.0);
  EXPECT_EQ(x.rad(), 2.0);
  EXPECT_EQ(x.mag(), 3.0);
  EXPECT_EQ(x.mig(), 0.0);
  EXPECT_EQ(Interval(-5.0, -2.0).mig(), 2.0);
  EXPECT_TRUE(x.contains(x.mid()));
  EXPECT_TRUE(Interval::whole().contains(Interval::whole().mid()));
  EXPECT_TRUE(Interval(1.0, kInf).contains(Interval(1.0, kInf).mid()));
  EXPECT_TRUE(Interval(-kInf, -3.0).contains(Interval(-kInf, -3.0).mid()));
  const Interval tiny(rnd::ulps(0.0, 1), rnd::ulps(0.0, 3));
  EXPECT_TRUE(tiny.contains(tiny.mid()));
  EXPECT_EQ(ovm::hex(0.1), "0x1.999999999999ap-4");
}

TEST(Interval, WidthIsRoundedUp) {
  const Interval x(1.0, 1.0 + 0x1p-52);
  EXPECT_GE(x.width(), 0x1p-52);
  const Interval y(-DBL_MAX, DBL_MAX);
  EXPECT_EQ(y.width(), kInf);  // 2 DBL_MAX overflows; rounded up it is +inf
  const Interval z(-1e-300, 1.0);
  EXPECT_GT(z.width(), 1.0);  // 1 + 1e-300 rounded up
}

TEST(Interval, HullIntersectAndCertainComparisons) {
  const Interval a(0.0, 1.0), b(2.0, 3.0);
  EXPECT_EQ(Interval::hull(a, b).lo(), 0.0);
  EXPECT_EQ(Interval::hull(a, b).hi(), 3.0);
  EXPECT_THROW(ovm::intersect(a, b), DomainError);
  EXPECT_EQ(ovm::intersect(Interval(0.0, 2.5), b).lo(), 2.0);
  EXPECT_TRUE(ovm::certainly_lt(a, b));
  EXPECT_FALSE(ovm::certainly_lt(a, Interval(1.0, 2.0)));
  EXPECT_TRUE(ovm::certainly_le(a, Interval(1.0, 2.0)));
  EXPECT_FALSE(ovm::certainly_gt(a, Interval(0.5)));
  EXPECT_TRUE(ovm::certainly_ge(b, Interval(1.0, 2.0)));
}

TEST(FromDecimal, TenthIsNotTheDouble) {
  const Interval t = Interval::from_decimal("0.1");
  EXPECT_GT(t.width(), 0.0);
  EXPECT_TRUE(t.contains(0.1));  // the nearest double is one of the two ends
  EXPECT_TRUE(encloses_decimal(t, "0.1"));
  EXPECT_EQ(t.hi(), rnd::ulps(t.lo(), 1));  // the two doubles around 1/10
  // 3 * [lo, hi] must contain 3/10 exactly, which the point 0.1 does not give: 3 * 0.1 > 0.3.
  EXPECT_TRUE(encloses_decimal(3.0 * t, "0.3"));
}

TEST(FromDecimal, ExactDecimalsArePoints) {
  const std::vector<std::pair<std::string, double>> exact = {
      {"0.5", 0.5},       {"1", 1.0},
      {"-3.25", -3.25},   {"+7", 7.0},
      {"1e2", 100.0},     {"2.5E-1", 0.25},
      {"0", 0.0},         {"-0", 0.0},
      {"000.000", 0.0},   {".5", 0.5},
      {"5.", 5.0},        {"1.5e+3", 1500},
      {"0.0625", 0.0625}, {"9007199254740993e0", kNaN}};
  for (const auto& [s, v] : exact) {
    const Interval x = Interval::from_decimal(s);
    if (std::isnan(v)) {  // 2^53 + 1 is not a double: the two neighbours
      EXPECT_EQ(x.lo(), 9007199254740992.0) << s;
      EXPECT_EQ(x.hi(), 9007199254740994.0) << s;
      continue;
    }
    EXPECT_EQ(x.lo(), v) << s;
    EXPECT_EQ(x.hi(), v) << s;
  }
}

TEST(FromDecimal, RejectsNonDecimals) {
  for (const char* s : {"abc",   "",
                        "1e",    "inf",
                        "-inf",  "nan",
                        "NaN",   "infinity",
                        "0x10",  "1,5",
                        "1e400", "-1e400",
                        " 1",    "1 ",
                        ".",     "-",
                        "+",     "1.2.3",
                        "1e+",   "e5",
                        "--1",   "1e4.5",
                        "1e1e1", "0x1p3",
                        "1_000", "1e99999999999999999999"}) {
    EXPECT_THROW(Interval::from_decimal(s), std::invalid_argument) << '"' << s << '"';
  }
}

TEST(FromDecimal, UnderflowingDecimalsAreEnclosed) {
  for (const char* s :
       {"1e-400", "-1e-400", "4.9e-324", "2.2250738585072011e-308", "1e-99999999999999999999"}) {
    const Interval x = Interval::from_decimal(s);
    EXPECT_TRUE(encloses_decimal(x, s)) << s;
    EXPECT_LE(x.hi(), rnd::ulps(x.lo(), 1)) << s;
  }
}

// Random decimal strings: digits, a point anywhere, signs, exponents across the whole range
// (including beyond it, which must be rejected). Each enclosure must contain the exact decimal
// and be the tightest one (the two correctly rounded directed doubles).
TEST(FromDecimal, RandomDecimalsAreEnclosedTightly) {
  rnd::Args g(0xdec1a1);
  constexpr int kStrings = 20000;
  int accepted = 0, rejected = 0, points = 0;
  for (int i = 0; i < kStrings; ++i) {
    std::string s;
    const int sign = g.between(0, 2);
    if (sign == 1) s += '-';
    if (sign == 2) s += '+';
    const int digits = g.between(1, 30);
    const int point = g.between(-1, digits);  // -1: no point
    for (int k = 0; k < digits; ++k) {
      if (k == point) s += '.';
      s += static_cast<char>('0' + g.between(0, 9));
    }
    if (point == digits) s += '.';
    if (g.chance(0.8)) {
      s += g.coin() ? 'e' : 'E';
      const int e = g.between(-345, 330);
      if (e >= 0 && g.coin()) s += '+';
      s += std::to_string(e);
    }
    const double lo = decimal_rounded(s, MPFR_RNDD), hi = decimal_rounded(s, MPFR_RNDU);
    if (std::isinf(lo) || std::isinf(hi)) {
      ++rejected;
      EXPECT_THROW(Interval::from_decimal(s), std::invalid_argument) << s;
      continue;
    }
    Interval x;
    try {
      x = Interval::from_decimal(s);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "\"" << s << "\" rejected: " << e.what();
      continue;
    }
    ++accepted;
    points += x.is_point();
    EXPECT_TRUE(encloses_decimal(x, s)) << s;
    EXPECT_EQ(x.lo(), lo) << s;
    EXPECT_EQ(x.hi(), hi) << s;
  }
  std::cout << "[from_decimal] " << kStrings << " random decimals: " << accepted << " enclosed ("
            << points << " exact), " << rejected << " beyond the double range rejected\n";
  EXPECT_GT(rejected, 100);
  EXPECT_GT(accepted, 15000);
}

TEST(Elementary, SpecialValuesAreExact) {
  auto is = [](const Interval& x, double v) { return x.lo() == v && x.hi() == v; };
  EXPECT_TRUE(is(ovm::exp(Interval(0.0)), 1.0));
  EXPECT_TRUE(is(ovm::expm1(Interval(0.0)), 0.0));
  EXPECT_TRUE(is(ovm::log(Interval(1.0)), 0.0));
  EXPECT_TRUE(is(ovm::log1p(Interval(0.0)), 0.0));
  EXPECT_TRUE(is(ovm::sqrt(Interval(4.0)), 2.0));
  EXPECT_TRUE(is(ovm::sqrt(Interval(0.0)), 0.0));
  EXPECT_TRUE(is(ovm::tanh(Interval(0.0)), 0.0));
  EXPECT_TRUE(is(ovm::atanh(Interval(0.0)), 0.0));
  EXPECT_TRUE(is(ovm::log_cosh(Interval(0.0)), 0.0));
  // -0 is in sqrt's domain.
  const Interval s = ovm::sqrt(Interval(-0.0, 4.0));
  EXPECT_EQ(s.lo(), 0.0);
  EXPECT_EQ(s.hi(), 2.0);
}

TEST(Elementary, InfiniteEndpoints) {
  const Interval e = ovm::exp(Interval(-kInf, 0.0));
  EXPECT_EQ(e.lo(), 0.0);
  EXPECT_EQ(e.hi(), 1.0);
  EXPECT_EQ(ovm::exp(Interval(0.0, kInf)).hi(), kInf);
  EXPECT_EQ(ovm::expm1(Interval::whole()).lo(), -1.0);
  const Interval t = ovm::tanh(Interval::whole());
  EXPECT_EQ(t.lo(), -1.0);
  EXPECT_EQ(t.hi(), 1.0);
  const Interval l = ovm::log(Interval(1.0, kInf));
  EXPECT_EQ(l.lo(), 0.0);
  EXPECT_EQ(l.hi(), kInf);
  EXPECT_EQ(ovm::log1p(Interval(0.0, kInf)).hi(), kInf);
  EXPECT_EQ(ovm::sqrt(Interval(0.0, kInf)).hi(), kInf);
  const Interval c = ovm::log_cosh(Interval::whole());
  EXPECT_EQ(c.lo(), 0.0);
  EXPECT_EQ(c.hi(), kInf);
}

TEST(Elementary, LogCoshIsEvenAndNotMonotone) {
  const Interval a = ovm::log_cosh(Interval(-1.0, 2.0));
  EXPECT_EQ(a.lo(), 0.0);  // the minimum, at 0, inside the argument
  const Interval b = ovm::log_cosh(Interval(2.0));
  EXPECT_EQ(a.hi(), b.hi());
  const Interval c = ovm::log_cosh(Interval(-3.0, -2.0)), d = ovm::log_cosh(Interval(2.0, 3.0));
  EXPECT_EQ(c.lo(), d.lo());
  EXPECT_EQ(c.hi(), d.hi());
  EXPECT_GT(c.lo(), 1.0);  // log cosh 2 = 1.325...
  // Both sides of the series/closed-form switch at 2^-10 agree with x^2/2 to first order.
  for (double x : {0x1p-10, rnd::ulps(0x1p-10, -1), rnd::ulps(0x1p-10, 1)}) {
    const Interval r = ovm::log_cosh(Interval(x));
    EXPECT_LE(r.lo(), x * x / 2);
    EXPECT_GE(r.hi(), x * x / 2 * (1 - 0x1p-19));
    EXPECT_LE(r.hi(), rnd::ulps(r.lo(), 2));
  }
}

TEST(Elementary, OutOfDomainThrows) {
  const auto throws = [](Interval (*f)(const Interval&), const Interval& x) {
    try {
      f(x);
    } catch (const DomainError& e) {
      return std::string(e.what()).find("argument must lie in") != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(throws(ovm::log, Interval(0.0, 1.0)));
  EXPECT_TRUE(throws(ovm::log, Interval(-0.0, 1.0)));
  EXPECT_TRUE(throws(ovm::log, Interval(-1.0, 1.0)));
  EXPECT_TRUE(throws(ovm::log, Interval(-kInf, -1.0)));
  EXPECT_TRUE(throws(ovm::log1p, Interval(-1.0, 0.0)));
  EXPECT_TRUE(throws(ovm::log1p, Interval(-2.0)));
  EXPECT_TRUE(throws(ovm::atanh, Interval(-1.0, 0.0)));
  EXPECT_TRUE(throws(ovm::atanh, Interval(0.0, 1.0)));
  EXPECT_TRUE(throws(ovm::atanh, Interval(2.0, 3.0)));
  EXPECT_TRUE(throws(ovm::atanh, Interval::whole()));
  EXPECT_TRUE(throws(ovm::sqrt, Interval(-1e-300, 1.0)));
  EXPECT_TRUE(throws(ovm::sqrt, Interval(-rnd::ulps(0.0, 1), 0.0)));
  EXPECT_TRUE(throws(ovm::sqrt, Interval(-kInf, 0.0)));
  // Just inside the domain: no throw.
  EXPECT_NO_THROW(ovm::log(Interval(rnd::ulps(0.0, 1))));
  EXPECT_NO_THROW(ovm::log1p(Interval(rnd::ulps(-1.0, 1))));
  EXPECT_NO_THROW(ovm::atanh(Interval(rnd::ulps(-1.0, 1), rnd::ulps(1.0, -1))));
}

TEST(Arithmetic, DivisionByIntervalContainingZeroThrows) {
  for (const Interval& b : {Interval(0.0), Interval(-0.0), Interval(0.0, 1.0), Interval(-1.0, 0.0),
                            Interval(-1.0, 1.0), Interval(-0.0, 2.0), Interval::whole()}) {
    EXPECT_THROW(Interval(1.0) / b, DomainError) << rnd::show(b);
    EXPECT_THROW(1.0 / b, DomainError) << rnd::show(b);
    Interval a(2.0);
    EXPECT_THROW(a /= b, DomainError) << rnd::show(b);
  }
  EXPECT_NO_THROW(Interval(1.0) / Interval(rnd::ulps(0.0, 1), 1.0));
  EXPECT_EQ((Interval(1.0) / Interval(rnd::ulps(0.0, 1), 1.0)).hi(), kInf);
}

TEST(Arithmetic, InfiniteEndpointsGiveNoNaN) {
  const Interval pos(1.0, kInf), neg(-kInf, -1.0), unit(0.0, 1.0), zero(0.0);
  const std::vector<Interval> xs = {pos, neg, unit, zero, Interval::whole(), Interval(-2.0, 3.0)};
  for (const auto& a : xs) {
    for (const auto& b : xs) {
      for (const Interval& r : {a + b, a - b, a * b}) {
        EXPECT_FALSE(std::isnan(r.lo()) || std::isnan(r.hi())) << rnd::show(a) << rnd::show(b);
        EXPECT_LE(r.lo(), r.hi());
      }
      // Products of finite sample points lie inside.
      for (double x : {a.lo(), a.hi(), a.mid()}) {
        for (double y : {b.lo(), b.hi(), b.mid()}) {
          if (!std::isfinite(x) || !std::isfinite(y)) continue;
          EXPECT_TRUE((a * b).contains(x * y)) << rnd::show(a) << rnd::show(b);
          EXPECT_TRUE((a + b).contains(x + y)) << rnd::show(a) << rnd::show(b);
          EXPECT_TRUE((a - b).contains(x - y)) << rnd::show(a) << rnd::show(b);
        }
      }
    }
  }
  EXPECT_EQ((pos * unit).lo(), 0.0);
  EXPECT_EQ((pos * unit).hi(), kInf);
}

// The square of a real is >= 0: sqr's lower bound must never be negative (a * a of a
// mixed-sign interval is, which is why sqr exists), including squares that underflow.
TEST(Arithmetic, SquareIsNonnegativeAndTighterThanProduct) {
  const Interval m(-1.0, 2.0);
  EXPECT_EQ(ovm::sqr(m).lo(), 0.0);
  EXPECT_EQ(ovm::sqr(m).hi(), 4.0);
  EXPECT_LT((m * m).lo(), 0.0);
  EXPECT_EQ(ovm::sqr(Interval(-3.0, -2.0)).lo(), 4.0);
  for (double x : {1e-200, -1e-200, rnd::ulps(0.0, 1), -0x1p-1022, 0x1p-538, 1e-160}) {
    const Interval s = ovm::sqr(Interval(x));
    EXPECT_GE(s.lo(), 0.0) << "sqr(" << ovm::hex(x) << ") = " << rnd::show(s);
    EXPECT_GT(s.hi(), 0.0) << "sqr(" << ovm::hex(x) << ") = " << rnd::show(s);
    EXPECT_GE(ovm::sqr(Interval(std::fmin(x, 2 * x), std::fmax(x, 2 * x))).lo(), 0.0);
  }
}

TEST(Arithmetic, RoundingModeIsLeftToNearest) {
  volatile double a = 1.0, b = 3.0;
  const Interval r = ovm::exp(Interval(a) / Interval(b)) * Interval(b) + ovm::sqrt(Interval(b));
  EXPECT_LT(r.lo(), r.hi());
  EXPECT_EQ(std::fegetround(), FE_TONEAREST);
  EXPECT_EQ(a / b, 1.0 / 3.0);
}

}  // namespace
