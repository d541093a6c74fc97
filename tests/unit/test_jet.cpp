// Taylor coefficients of Jet<Interval> compositions against independent references:
// closed forms (exp(x0)/k!, (-1)^(k+1)/(k x0^k) for log, the binomial series for sqrt, the
// geometric series for division, the partial fractions of 1/(1 - x^2) for atanh, the known
// series of log cosh at 0) and, for tanh and log cosh away from 0, the derivative polynomials
// d^k/dx^k tanh = P_k(tanh x) with P_0(T) = T, P_{k+1} = P_k'(T) (1 - T^2), evaluated at
// x0 = atanh(q) for a dyadic q, where the coefficient P_k(q)/k! is rational.
// Rational references are computed exactly (dyadic numerators and denominators at 8192 bits,
// every operation checked exact) and compared with one directed division each, which makes
// the containment test exact; irrational ones use MPFR's directed rounding at 256 bits.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"
#include "ovm/arithmetic/jet2.hpp"
#include "random_args.hpp"

namespace {

using ovm::Interval;
using J = ovm::Jet<Interval>;

// An exact dyadic rational: every operation must be exact (MPFR's ternary value 0).
class Exact {
 public:
  Exact(double d = 0) {  // NOLINT: a double is a dyadic rational
    mpfr_init2(v_, 8192);
    mpfr_set_d(v_, d, MPFR_RNDN);
  }
  Exact(const Exact& o) {
    mpfr_init2(v_, 8192);
    mpfr_set(v_, o.v_, MPFR_RNDN);
  }
  Exact& operator=(const Exact& o) {
    mpfr_set(v_, o.v_, MPFR_RNDN);
    return *this;
  }
  ~Exact() { mpfr_clear(v_); }
  mpfr_srcptr get() const { return v_; }
  friend Exact operator+(const Exact& a, const Exact& b) { return a.op(mpfr_add, b); }
  friend Exact operator-(const Exact& a, const Exact& b) { return a.op(mpfr_sub, b); }
  friend Exact operator*(const Exact& a, const Exact& b) { return a.op(mpfr_mul, b); }
  static inline bool inexact = false;  // set by any inexact operation

 private:
  using Op = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t);
  Exact op(Op f, const Exact& b) const {
    Exact r;
    if (f(r.v_, v_, b.v_, MPFR_RNDN) != 0) inexact = true;
    return r;
  }
  mpfr_t v_;
};

Exact power(const Exact& x, int k) {
  Exact r(1.0);
  for (int i = 0; i < k; ++i) r = r * x;
  return r;
}
Exact factorial(int k) {
  Exact r(1.0);
  for (int i = 2; i <= k; ++i) r = r * Exact(i);
  return r;
}

// num / den lies in I (exact comparison).
::testing::AssertionResult contains_ratio(const Interval& I, const Exact& num, const Exact& den) {
  mpfr_t d, u;
  mpfr_inits2(256, d, u, static_cast<mpfr_ptr>(nullptr));
  mpfr_div(d, num.get(), den.get(), MPFR_RNDD);
  mpfr_div(u, num.get(), den.get(), MPFR_RNDU);
  const bool ok = mpfr_cmp_d(d, I.lo()) >= 0 && mpfr_cmp_d(u, I.hi()) <= 0;
  const double approx = mpfr_get_d(d, MPFR_RNDN);
  mpfr_clears(d, u, static_cast<mpfr_ptr>(nullptr));
  if (ok) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << rnd::show(I) << " misses " << approx;
}
::testing::AssertionResult contains_exact(const Interval& I, const Exact& v) {
  return contains_ratio(I, v, Exact(1.0));
}
// [lo, hi] (MPFR numbers, lo <= true value <= hi) lies in I.
::testing::AssertionResult contains_bounds(const Interval& I, mpfr_srcptr lo, mpfr_srcptr hi) {
  if (mpfr_cmp_d(lo, I.lo()) >= 0 && mpfr_cmp_d(hi, I.hi()) <= 0) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << rnd::show(I) << " misses ~" << mpfr_get_d(lo, MPFR_RNDN);
}
// A coefficient enclosure is not trivially wide.
::testing::AssertionResult tight(const Interval& I, double rel = 1e-9) {
  const double scale = std::fmax(I.mag(), 1e-3);
  if (I.width() <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << rnd::show(I) << " is wider than " << rel << " * " << scale;
}

// f(x) at 256 bits in both directions, for an increasing MPFR function.
struct Bounds {
  mpfr_t lo, hi;
  Bounds() { mpfr_inits2(256, lo, hi, static_cast<mpfr_ptr>(nullptr)); }
  ~Bounds() { mpfr_clears(lo, hi, static_cast<mpfr_ptr>(nullptr)); }
  Bounds(const Bounds&) = delete;
  Bounds& operator=(const Bounds&) = delete;
};
void increasing(Bounds& b, int (*f)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t), double x) {
  mpfr_set_d(b.lo, x, MPFR_RNDN);
  mpfr_set_d(b.hi, x, MPFR_RNDN);
  f(b.lo, b.lo, MPFR_RNDD);
  f(b.hi, b.hi, MPFR_RNDU);
}

constexpr int kOrder = 16;

TEST(Jet, ExpCoefficientsAreExpOverFactorial) {
  for (double x0 : {0.0, 1.0, -2.5, 0.1, 10.0, -30.0}) {
    const J e = ovm::exp(J::variable(Interval(x0), 24));
    Bounds b;
    increasing(b, mpfr_exp, x0);
    for (int k = 0; k <= 24; ++k) {
      Bounds c;
      const Exact f = factorial(k);
      mpfr_div(c.lo, b.lo, f.get(), MPFR_RNDD);
      mpfr_div(c.hi, b.hi, f.get(), MPFR_RNDU);
      EXPECT_TRUE(contains_bounds(e[k], c.lo, c.hi)) << "exp at " << x0 << ", k = " << k;
      EXPECT_TRUE(tight(e[k], 1e-10)) << "exp at " << x0 << ", k = " << k;
    }
  }
  // At the exact decimal 1/10 (an interval base point): exp(1/10)/k!.
  const J e = ovm::exp(J::variable(Interval::from_decimal("0.1"), 8));
  Bounds b;
  mpfr_set_str(b.lo, "0.1", 10, MPFR_RNDD);
  mpfr_set_str(b.hi, "0.1", 10, MPFR_RNDU);
  mpfr_exp(b.lo, b.lo, MPFR_RNDD);
  mpfr_exp(b.hi, b.hi, MPFR_RNDU);
  for (int k = 0; k <= 8; ++k) {
    Bounds c;
    mpfr_div(c.lo, b.lo, factorial(k).get(), MPFR_RNDD);
    mpfr_div(c.hi, b.hi, factorial(k).get(), MPFR_RNDU);
    EXPECT_TRUE(contains_bounds(e[k], c.lo, c.hi)) << "exp at 1/10, k = " << k;
  }
}

TEST(Jet, LogCoefficientsAreAlternatingPowers) {
  for (double x0 : {1.0, 0.5, 3.0, 7.25, 1e-3}) {
    const J l = ovm::log(J::variable(Interval(x0), kOrder));
    Bounds b;
    increasing(b, mpfr_log, x0);
    EXPECT_TRUE(contains_bounds(l[0], b.lo, b.hi)) << x0;
    for (int k = 1; k <= kOrder; ++k) {
      // log(x0 + t) = log x0 + sum (-1)^(k+1) t^k / (k x0^k)
      EXPECT_TRUE(
          contains_ratio(l[k], Exact(k % 2 == 1 ? 1.0 : -1.0), Exact(k) * power(Exact(x0), k)))
          << "log at " << x0 << ", k = " << k;
      EXPECT_TRUE(tight(l[k], 1e-10)) << "log at " << x0 << ", k = " << k;
    }
  }
  EXPECT_FALSE(Exact::inexact);
}

// The coefficients of the polynomial P_k with d^k/dx^k tanh x = P_k(tanh x).
std::vector<std::vector<Exact>> tanh_derivative_polynomials(int n) {
  std::vector<std::vector<Exact>> P(static_cast<std::size_t>(n) + 1);
  P[0] = {Exact(0.0), Exact(1.0)};
  for (int k = 0; k < n; ++k) {
    const auto& p = P[static_cast<std::size_t>(k)];
    std::vector<Exact> d(p.size() + 1, Exact(0.0));  // P_k'(T) (1 - T^2)
    for (std::size_t i = 1; i < p.size(); ++i) {
      const Exact c = p[i] * Exact(static_cast<double>(i));
      d[i - 1] = d[i - 1] + c;
      d[i + 1] = d[i + 1] - c;
    }
    P[static_cast<std::size_t>(k) + 1] = d;
  }
  return P;
}
Exact evaluate(const std::vector<Exact>& p, const Exact& x) {
  Exact r(0.0);
  for (std::size_t i = p.size(); i-- > 0;) r = r * x + p[i];
  return r;
}

constexpr double kDyadic[] = {0.0, 0.5, -0.25, 0.9, 1e-3, 0.999, -0.6875};

TEST(Jet, TanhCoefficientsAreDerivativePolynomials) {
  const auto P = tanh_derivative_polynomials(kOrder);
  for (double q : kDyadic) {
    // tanh(atanh(q) + t) = sum P_k(q)/k! t^k, with the base point enclosed by atanh(q).
    const J t = ovm::tanh(J::variable(ovm::atanh(Interval(q)), kOrder));
    for (int k = 0; k <= kOrder; ++k) {
      EXPECT_TRUE(
          contains_ratio(t[k], evaluate(P[static_cast<std::size_t>(k)], Exact(q)), factorial(k)))
          << "tanh at atanh(" << q << "), k = " << k;
      EXPECT_TRUE(tight(t[k], 1e-8)) << "tanh at atanh(" << q << "), k = " << k;
    }
  }
  // The series at 0 from the tables: t - t^3/3 + 2t^5/15 - 17t^7/315 + 62t^9/2835.
  const J t = ovm::tanh(J::variable(Interval(0.0), 9));
  const double num[] = {0, 1, 0, -1, 0, 2, 0, -17, 0, 62};
  const double den[] = {1, 1, 1, 3, 1, 15, 1, 315, 1, 2835};
  for (int k = 0; k <= 9; ++k) EXPECT_TRUE(contains_ratio(t[k], num[k], den[k])) << k;
  EXPECT_FALSE(Exact::inexact);
}

TEST(Jet, LogCoshCoefficients) {
  const auto P = tanh_derivative_polynomials(kOrder);
  for (double q : kDyadic) {
    // (log cosh)' = tanh: the coefficient k >= 1 is P_{k-1}(q)/k!; log cosh(atanh q) is
    // -log(1 - q^2)/2.
    const J l = ovm::log_cosh(J::variable(ovm::atanh(Interval(q)), kOrder));
    Bounds b;
    const Exact u = Exact(1.0) - Exact(q) * Exact(q);
    mpfr_log(b.lo, u.get(), MPFR_RNDU);
    mpfr_log(b.hi, u.get(), MPFR_RNDD);
    mpfr_div_si(b.lo, b.lo, -2, MPFR_RNDD);
    mpfr_div_si(b.hi, b.hi, -2, MPFR_RNDU);
    EXPECT_TRUE(contains_bounds(l[0], b.lo, b.hi)) << q;
    for (int k = 1; k <= kOrder; ++k) {
      EXPECT_TRUE(contains_ratio(l[k], evaluate(P[static_cast<std::size_t>(k) - 1], Exact(q)),
                                 factorial(k)))
          << "log_cosh at atanh(" << q << "), k = " << k;
      EXPECT_TRUE(tight(l[k], 1e-8)) << "log_cosh at atanh(" << q << "), k = " << k;
    }
  }
  // The series at 0: x^2/2 - x^4/12 + x^6/45 - 17x^8/2520 + 31x^10/14175 - 691x^12/935550.
  const J l = ovm::log_cosh(J::variable(Interval(0.0), 12));
  const double num[] = {0, 0, 1, 0, -1, 0, 1, 0, -17, 0, 31, 0, -691};
  const double den[] = {1, 1, 2, 1, 12, 1, 45, 1, 2520, 1, 14175, 1, 935550};
  for (int k = 0; k <= 12; ++k) EXPECT_TRUE(contains_ratio(l[k], num[k], den[k])) << k;
  // Even: the jet at -x0 has coefficients (-1)^k c_k.
  const J a = ovm::log_cosh(J::variable(Interval(1.25), 8));
  const J b = ovm::log_cosh(J::variable(Interval(-1.25), 8));
  for (int k = 0; k <= 8; ++k) {
    const Interval s = k % 2 == 0 ? b[k] : -b[k];
    EXPECT_TRUE(a[k].overlaps(s)) << k;
  }
  EXPECT_FALSE(Exact::inexact);
}

TEST(Jet, AtanhCoefficientsArePartialFractions) {
  for (double x0 : {0.0, 0.5, -0.75, 0.9375, 0.1}) {
    const J a = ovm::atanh(J::variable(Interval(x0), kOrder));
    Bounds b;
    increasing(b, mpfr_atanh, x0);
    EXPECT_TRUE(contains_bounds(a[0], b.lo, b.hi)) << x0;
    const Exact p = Exact(1.0) + Exact(x0), m = Exact(1.0) - Exact(x0);
    for (int k = 1; k <= kOrder; ++k) {
      // c_k = ((1 + x0)^-k - (-1)^k (1 - x0)^-k ... ) = [(1+x0)^k - (-1)^k (1-x0)^k] /
      //       (2k (1-x0)^k (1+x0)^k)
      const Exact sign(k % 2 == 0 ? 1.0 : -1.0);
      const Exact num = power(p, k) - sign * power(m, k);
      const Exact den = Exact(2.0 * k) * power(m, k) * power(p, k);
      EXPECT_TRUE(contains_ratio(a[k], num, den)) << "atanh at " << x0 << ", k = " << k;
      EXPECT_TRUE(tight(a[k], 1e-9)) << "atanh at " << x0 << ", k = " << k;
    }
  }
  // At 0: t + t^3/3 + t^5/5 + ...
  const J a = ovm::atanh(J::variable(Interval(0.0), 11));
  for (int k = 0; k <= 11; ++k) {
    EXPECT_TRUE(contains_ratio(a[k], Exact(k % 2 == 1 ? 1.0 : 0.0), Exact(k == 0 ? 1 : k))) << k;
  }
  EXPECT_FALSE(Exact::inexact);
}

TEST(Jet, SqrtCoefficientsAreBinomial) {
  for (double q : {1.0, 1.5, 0.25, 3.0, 0.625}) {
    // sqrt(q^2 + t) = q sum binom(1/2, k) (t / q^2)^k, binom(1/2, k) = N_k / (2^k k!) with
    // N_k = prod_{j<k} (1 - 2j).
    const J s = ovm::sqrt(J::variable(Interval(q * q), kOrder));
    ASSERT_EQ(q * q / q, q);  // q^2 is exact for these q
    Exact N(1.0);
    for (int k = 0; k <= kOrder; ++k) {
      if (k > 0) N = N * Exact(1.0 - 2.0 * (k - 1));
      const Exact num = N * Exact(q);
      const Exact den = power(Exact(2.0), k) * factorial(k) * power(Exact(q), 2 * k);
      EXPECT_TRUE(contains_ratio(s[k], num, den)) << "sqrt at " << q * q << ", k = " << k;
      EXPECT_TRUE(tight(s[k], 1e-9)) << "sqrt at " << q * q << ", k = " << k;
    }
  }
  // sqrt of a jet whose value is 0 has no Taylor series: DomainError, not a silent result.
  EXPECT_THROW(ovm::sqrt(J::variable(Interval(0.0), 3)), ovm::DomainError);
  EXPECT_FALSE(Exact::inexact);
}

TEST(Jet, DivisionCoefficientsAreGeometric) {
  for (double x0 : {1.0, -2.0, 0.75, 3.0}) {
    const J r = 1.0 / J::variable(Interval(x0), kOrder);
    for (int k = 0; k <= kOrder; ++k) {
      // 1/(x0 + t) = sum (-1)^k t^k / x0^(k+1)
      EXPECT_TRUE(contains_ratio(r[k], Exact(k % 2 == 0 ? 1.0 : -1.0), power(Exact(x0), k + 1)))
          << "1/(" << x0 << " + t), k = " << k;
      EXPECT_TRUE(tight(r[k], 1e-12));
    }
  }
  // (1 + t)/(1 - t) = 1 + 2t + 2t^2 + ...
  const J t = J::variable(Interval(0.0), kOrder);
  const J q = (1.0 + t) / (1.0 - t);
  for (int k = 0; k <= kOrder; ++k) EXPECT_TRUE(q[k].contains(k == 0 ? 1.0 : 2.0)) << k;
  EXPECT_THROW(1.0 / J::variable(Interval(-1.0, 1.0), 2), ovm::DomainError);
  EXPECT_THROW(ovm::log(J::variable(Interval(0.0, 1.0), 2)), ovm::DomainError);
}

// Compositions with a known result: each coefficient must contain the exact one.
TEST(Jet, CompositionIdentities) {
  constexpr int n = 12;
  // The k-th coefficients of the intermediate functions grow like (1/x0)^k, and so do the
  // widths of their enclosures: the tightness check only rules out trivially wide results.
  const auto is_identity = [](const J& j, double x0) {
    for (int k = 0; k <= j.order(); ++k) {
      const double want = k == 0 ? x0 : (k == 1 ? 1.0 : 0.0);
      if (!j[k].contains(want)) return ::testing::AssertionFailure() << "k = " << k;
      const double scale = 1e-10 * std::pow(2 / std::fmin(x0, 1.0), k);
      if (!(j[k].width() <= scale)) {
        return ::testing::AssertionFailure() << "loose at k = " << k << ": " << rnd::show(j[k]);
      }
    }
    return ::testing::AssertionSuccess();
  };
  for (double x0 : {0.3, 2.0, 0.01}) {
    const J x = J::variable(Interval(x0), n);
    EXPECT_TRUE(is_identity(ovm::exp(ovm::log(x)), x0)) << x0;
    EXPECT_TRUE(is_identity(ovm::log(ovm::exp(x)), x0)) << x0;
    EXPECT_TRUE(is_identity(ovm::sqr(ovm::sqrt(x)), x0)) << x0;
    EXPECT_TRUE(is_identity(ovm::sqrt(ovm::sqr(x)), x0)) << x0;
    EXPECT_TRUE(is_identity(ovm::atanh(ovm::tanh(x)), x0)) << x0;
    EXPECT_TRUE(is_identity(1.0 / (1.0 / x), x0)) << x0;
    EXPECT_TRUE(is_identity((x * x) / x, x0)) << x0;
    if (x0 < 1) {
      EXPECT_TRUE(is_identity(ovm::tanh(ovm::atanh(x)), x0)) << x0;
    }
    const J one = ovm::exp(x) * ovm::exp(-x);
    for (int k = 0; k <= n; ++k) EXPECT_TRUE(one[k].contains(k == 0 ? 1.0 : 0.0)) << k;
    // log cosh x = x - log 2 + log(1 + exp(-2x)): two enclosures of one series overlap.
    const J a = ovm::log_cosh(x);
    const J b = x - ovm::log(Interval(2.0)) + ovm::log(1.0 + ovm::exp(-2.0 * x));
    for (int k = 0; k <= n; ++k) EXPECT_TRUE(a[k].overlaps(b[k])) << x0 << ", k = " << k;
    // tanh x = (e^{2x} - 1)/(e^{2x} + 1).
    const J e2 = ovm::exp(2.0 * x);
    const J c = ovm::tanh(x), d = (e2 - 1.0) / (e2 + 1.0);
    for (int k = 0; k <= n; ++k) EXPECT_TRUE(c[k].overlaps(d[k])) << x0 << ", k = " << k;
  }
}

// Inclusion: the jet over a wide base interval X encloses the coefficients at every point of
// X, so it must overlap the (tight) point jets at random points of X.
TEST(Jet, WideBaseIntervalEnclosesPointJets) {
  using F = J (*)(const J&);
  const F fs[] = {
      [](const J& x) { return ovm::exp(x) * ovm::tanh(x); },
      [](const J& x) { return ovm::log_cosh(2.0 - x) + ovm::sqrt(sqr(x) + 1.0); },
      [](const J& x) { return ovm::atanh(ovm::tanh(x) * 0.5) / (x + 3.0); },
      [](const J& x) { return ovm::log(1.0 + sqr(x)) - x * ovm::exp(-x); },
  };
  rnd::Args g(0x1e7);
  long checked = 0;
  for (int i = 0; i < 400; ++i) {
    const double a = g.sign() * g.unit() * 2, b = a + g.unit() * std::ldexp(1.0, -g.between(0, 30));
    const Interval X(a, b);
    for (const F f : fs) {
      const J wide = f(J::variable(X, 6));
      for (int j = 0; j < 3; ++j) {
        const J point = f(J::variable(Interval(g.inside(a, b)), 6));
        for (int k = 0; k <= 6; ++k) {
          ++checked;
          EXPECT_TRUE(wide[k].overlaps(point[k]))
              << "base " << rnd::show(X) << ", k = " << k << ": " << rnd::show(wide[k]) << " vs "
              << rnd::show(point[k]);
        }
      }
    }
  }
  EXPECT_EQ(checked, 400 * 4 * 3 * 7);
}

TEST(Jet, SqrIsTheTightSquare) {
  const J x = J::variable(Interval(-1.0, 2.0), 3);
  const J s = ovm::sqr(x), p = x * x;
  EXPECT_EQ(s[0].lo(), 0.0);  // no negative values: the square of [-1, 2] is [0, 4]
  EXPECT_EQ(s[0].hi(), 4.0);
  EXPECT_LT(p[0].lo(), 0.0);  // the product a * a is [-2, 4]
  for (int k = 0; k <= 3; ++k) EXPECT_TRUE(p[k].contains(s[k])) << k;
  // (x0 + t)^2 = x0^2 + 2 x0 t + t^2, exactly.
  for (double x0 : {-3.0, 0.5, 1e-200}) {
    const J q = ovm::sqr(J::variable(Interval(x0), 4));
    EXPECT_TRUE(contains_exact(q[0], Exact(x0) * Exact(x0))) << x0;
    EXPECT_GE(q[0].lo(), 0.0) << x0;
    EXPECT_TRUE(q[1].contains(2 * x0)) << x0;
    EXPECT_EQ(q[2].lo(), 1.0);
    EXPECT_EQ(q[2].hi(), 1.0);
    EXPECT_TRUE(q[3].contains(0.0) && q[4].contains(0.0));
  }
}

TEST(Jet, DoubleJetAgreesWithIntervalJet) {
  const ovm::Jet<double> xd = ovm::Jet<double>::variable(0.7, 10);
  const J xi = J::variable(Interval(0.7), 10);
  const auto fd = ovm::log_cosh(xd) + ovm::tanh(xd) * ovm::exp(-xd) / ovm::sqrt(1.0 + xd);
  const auto fi = ovm::log_cosh(xi) + ovm::tanh(xi) * ovm::exp(-xi) / ovm::sqrt(1.0 + xi);
  for (int k = 0; k <= 10; ++k) {
    EXPECT_NEAR(fd[k], fi[k].mid(), 1e-12 * std::fmax(1.0, std::fabs(fd[k]))) << k;
  }
}

// A constant (order 0, as from a double) that accumulates jets by += or -= must become a jet
// of their order, as with the binary operators; otherwise the higher coefficients of the sum
// are silently dropped, and a prover reading the slope sees 0.
TEST(Jet, CompoundAssignmentKeepsTheHigherOrder) {
  const J x = J::variable(Interval(0.5), 3);
  J acc(0.0);
  acc += ovm::exp(x);
  acc -= x;
  const J direct = 0.0 + ovm::exp(x) - x;
  ASSERT_EQ(acc.order(), 3);
  for (int k = 0; k <= 3; ++k) {
    EXPECT_EQ(acc[k].lo(), direct[k].lo()) << k;
    EXPECT_EQ(acc[k].hi(), direct[k].hi()) << k;
  }
  EXPECT_FALSE(acc[1].contains(0.0));  // exp(0.5) - 1 > 0
}

TEST(Jet, OrderIsBounded) {
  EXPECT_THROW(J::variable(Interval(0.0), J::kMaxOrder + 1), std::invalid_argument);
  EXPECT_THROW(J::variable(Interval(0.0), -1), std::invalid_argument);
  EXPECT_NO_THROW(ovm::exp(J::variable(Interval(0.0), J::kMaxOrder)));
  using Small = ovm::Jet<Interval, 4>;
  EXPECT_THROW(Small::variable(Interval(0.0), 5), std::invalid_argument);
  EXPECT_NO_THROW(ovm::exp(Small::variable(Interval(0.0), 4)));
}

// The storage (the second template argument) changes nothing but the largest order: the same
// composition, constants mixed in, gives the same bits.
template <class Jt>
Jt composition(const Interval& x0, int order) {
  const Jt x = Jt::variable(x0, order);
  const Jt c(2.5);  // an order-0 constant, combined with the jets of higher order
  const Jt a = ovm::sqr(x) / (1.0 + x) - c * ovm::tanh(x) + ovm::log_cosh(x - c);
  return ovm::sqrt(ovm::exp(a) + 3.0) * ovm::log(2.0 + x) - ovm::atanh(x / 4.0) + c;
}

TEST(Jet, StorageDoesNotChangeTheBits) {
  for (const Interval& x0 : {Interval(0.3), Interval(0.25, 0.375), Interval(-0.5, 0.125)}) {
    const J big = composition<J>(x0, 6);
    const auto small = composition<ovm::Jet<Interval, 6>>(x0, 6);
    for (int k = 0; k <= 6; ++k) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(big[k].lo()),
                std::bit_cast<std::uint64_t>(small[k].lo()))
          << k;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(big[k].hi()),
                std::bit_cast<std::uint64_t>(small[k].hi()))
          << k;
    }
  }
}

TEST(Jet, StorageDoesNotChangeTheBitsOfBivariateJets) {
  auto f = [](const auto& x, const auto& y) {
    return ovm::exp(x * y) / (1.0 + ovm::sqr(x)) - ovm::tanh(y - 2.0 * x);
  };
  const Interval x0(0.5, 0.625), y0(-0.25);
  const auto big = f(ovm::jet2_x(x0, 5, 3), ovm::jet2_y(y0, 5, 3));
  const auto small =
      f(ovm::jet2_x<Interval, 5, 3>(x0, 5, 3), ovm::jet2_y<Interval, 5, 3>(y0, 5, 3));
  for (int i = 0; i <= 5; ++i) {
    for (int j = 0; j <= 3; ++j) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(big[i][j].lo()),
                std::bit_cast<std::uint64_t>(small[i][j].lo()))
          << i << " " << j;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(big[i][j].hi()),
                std::bit_cast<std::uint64_t>(small[i][j].hi()))
          << i << " " << j;
    }
  }
}

}  // namespace

TEST(Jet, DifferentPositiveOrdersAreRefused) {
  using J = ovm::Jet<ovm::Interval>;
  const J a = J::variable(ovm::Interval(1.0), 1);
  const J b = J::variable(ovm::Interval(1.0), 3);
  EXPECT_THROW(a + b, std::invalid_argument);
  EXPECT_THROW(a * b, std::invalid_argument);
  EXPECT_THROW(a / b, std::invalid_argument);
  // A constant (order 0) combines with any order.
  EXPECT_NO_THROW(J(ovm::Interval(2.0)) * b);
  EXPECT_EQ((J(ovm::Interval(2.0)) + b).order(), 3);
}
