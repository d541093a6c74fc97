// The provers of prover.hpp on functions with known answers: Krawczyk must prove simple roots
// (checked against MPFR) and refuse where there is no root, a double root, or no unique root;
// excludes_zero must prove functions without zeros zero-free and never one with a zero;
// maximize must enclose known maxima; verdict_le / verdict_lt never prove a false claim.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <string>
#include <type_traits>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/provers/prover.hpp"
#include "random_args.hpp"

namespace {

using ovm::Interval;
using ovm::Verdict;
using rnd::kInf;

// [lo, hi] at 256 bits, lo <= the true value <= hi.
struct Ref {
  mpfr_t lo, hi;
  Ref() { mpfr_inits2(256, lo, hi, static_cast<mpfr_ptr>(nullptr)); }
  ~Ref() { mpfr_clears(lo, hi, static_cast<mpfr_ptr>(nullptr)); }
  Ref(const Ref&) = delete;
  Ref& operator=(const Ref&) = delete;
  // f(x) for an increasing MPFR function f.
  Ref(int (*f)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t), double x) : Ref() {
    mpfr_set_d(lo, x, MPFR_RNDN);
    mpfr_set_d(hi, x, MPFR_RNDN);
    f(lo, lo, MPFR_RNDD);
    f(hi, hi, MPFR_RNDU);
  }
  bool inside(const Interval& I) const {
    return mpfr_cmp_d(lo, I.lo()) >= 0 && mpfr_cmp_d(hi, I.hi()) <= 0;
  }
  // Some point of [lo, hi] lies in I (for values known only to lie in [lo, hi]).
  bool meets(const Interval& I) const {
    return mpfr_cmp_d(hi, I.lo()) >= 0 && mpfr_cmp_d(lo, I.hi()) <= 0;
  }
};

const auto x2_minus_2 = [](const auto& x) { return sqr(x) - 2.0; };

TEST(Krawczyk, ProvesSqrtTwo) {
  for (double guess : {1.4, 1.0, 2.0, 1.41421356}) {
    const auto r = ovm::krawczyk(x2_minus_2, guess);
    ASSERT_TRUE(r.proved) << guess << ": " << r.why;
    const Ref s(mpfr_sqrt, 2.0);
    EXPECT_TRUE(s.inside(r.root)) << rnd::show(r.root);
    EXPECT_TRUE(r.box.contains(r.root));
    EXPECT_LE(r.root.hi(), rnd::ulps(r.root.lo(), 4)) << rnd::show(r.root);
  }
  const auto r = ovm::krawczyk(x2_minus_2, -1.5);
  ASSERT_TRUE(r.proved);
  EXPECT_TRUE(r.root.contains(-1.4142135623730951) || r.root.contains(-1.4142135623730950));
  EXPECT_LT(r.root.hi(), 0.0);
}

TEST(Krawczyk, ProvesTranscendentalRoots) {
  {
    // tanh x = 1/2 at atanh(1/2).
    const auto r = ovm::krawczyk([](const auto& x) { return tanh(x) - 0.5; }, 0.5);
    ASSERT_TRUE(r.proved) << r.why;
    EXPECT_TRUE(Ref(mpfr_atanh, 0.5).inside(r.root)) << rnd::show(r.root);
  }
  {
    // exp x = 3 at log 3.
    const auto r = ovm::krawczyk([](const auto& x) { return exp(x) - 3.0; }, 1.0);
    ASSERT_TRUE(r.proved) << r.why;
    EXPECT_TRUE(Ref(mpfr_log, 3.0).inside(r.root)) << rnd::show(r.root);
  }
  {
    // log x = -c at exp(-c), for c = 20 and for c = 35, where the first box (radius 2^-50)
    // reaches below 0: DomainError there, which the prover survives by shrinking the box.
    for (double c : {20.0, 35.0}) {
      const auto r = ovm::krawczyk([&](const auto& x) { return log(x) + c; }, 0.9 * std::exp(-c));
      ASSERT_TRUE(r.proved) << r.why;
      EXPECT_TRUE(Ref(mpfr_exp, -c).inside(r.root)) << rnd::show(r.root);
    }
  }
}

TEST(Krawczyk, ParameterBoxEnclosesEveryRoot) {
  // x^2 = p for every p in [1.99, 2.01] (decimal enclosures): the root enclosure contains
  // sqrt(1.99) and sqrt(2.01).
  const Interval p = Interval::hull(Interval::from_decimal("1.99"), Interval::from_decimal("2.01"));
  const auto r = ovm::krawczyk([&](const auto& x) { return sqr(x) - p; }, 1.4);
  ASSERT_TRUE(r.proved) << r.why;
  for (const char* v : {"1.99", "2.01"}) {
    Ref s;
    mpfr_set_str(s.lo, v, 10, MPFR_RNDD);
    mpfr_set_str(s.hi, v, 10, MPFR_RNDU);
    mpfr_sqrt(s.lo, s.lo, MPFR_RNDD);
    mpfr_sqrt(s.hi, s.hi, MPFR_RNDU);
    EXPECT_TRUE(s.inside(r.root)) << v << " " << rnd::show(r.root);
  }
}

// x^2 = c for every c in [1, 4]: the roots spread over [1, 2], too far for Krawczyk's
// contraction about one point, but the bracket [0.9, 2.1] holds exactly one for each c. Without
// a sign of g' (a double root, two roots) or a sign change at both ends it is refused.
TEST(MonotoneBracket, ProvesARootForEveryParameterOfAWideBox) {
  const Interval c(1.0, 4.0);
  const auto g = [&](const auto& x) { return sqr(x) - c; };
  EXPECT_FALSE(ovm::krawczyk(g, 1.5).proved);
  const auto r = ovm::monotone_bracket(g, Interval(0.9, 2.1));
  ASSERT_TRUE(r.proved) << r.why;
  EXPECT_EQ(r.root.lo(), 0.9);
  EXPECT_EQ(r.box.hi(), 2.1);
  // Decreasing functions too.
  EXPECT_TRUE(
      ovm::monotone_bracket([&](const auto& x) { return c - sqr(x); }, Interval(0.9, 2.1)).proved);
  // The root for c = 4 is not inside [0.9, 1.9]: g(1.9) < 0 for some c.
  EXPECT_FALSE(ovm::monotone_bracket(g, Interval(0.9, 1.9)).proved);
  // Two roots of x^2 - c on [-2.1, 2.1], and a double root of (x - 1)^2: g' has no sign.
  EXPECT_FALSE(ovm::monotone_bracket(g, Interval(-2.1, 2.1)).proved);
  const auto double_root = [](const auto& x) { return sqr(x - 1.0); };
  EXPECT_FALSE(ovm::monotone_bracket(double_root, Interval(0.5, 1.5)).proved);
  // No root: x^2 + 1 on [0.5, 2].
  const auto r2 =
      ovm::monotone_bracket([](const auto& x) { return sqr(x) + 1.0; }, Interval(0.5, 2.0));
  EXPECT_FALSE(r2.proved);
  EXPECT_FALSE(r2.why.empty());
}

TEST(Krawczyk, RefusesWithoutASimpleRoot) {
  const auto no_root = [](const auto& x) { return sqr(x) + 1.0; };
  const auto almost = [](const auto& x) { return sqr(x) + 1e-20; };
  const auto double_root = [](const auto& x) { return sqr(x - 1.0); };
  const auto square = [](const auto& x) { return sqr(x); };
  for (double guess : {0.0, 0.5, 1.0, -3.0, 1e-10}) {
    EXPECT_FALSE(ovm::krawczyk(no_root, guess).proved) << guess;
    EXPECT_FALSE(ovm::krawczyk(almost, guess).proved) << guess;
    EXPECT_FALSE(ovm::krawczyk(double_root, guess + 1.0).proved) << guess;
    EXPECT_FALSE(ovm::krawczyk(square, guess).proved) << guess;
  }
  EXPECT_FALSE(ovm::krawczyk(double_root, 1.1).proved);
  EXPECT_FALSE(ovm::krawczyk(double_root, 0.9).proved);
  EXPECT_FALSE(ovm::krawczyk(no_root, 0.0).why.empty());
}

TEST(Krawczyk, UniquenessIsNeverClaimedForTwoRoots) {
  // Two roots 1 and r2 = 1 + ~1e-10 (both doubles): if a root is proved, the box holds
  // exactly one of them.
  const double r2 = 1.0000000001;
  const auto g = [&](const auto& x) { return (x - 1.0) * (x - r2); };
  for (double guess : {1.0, r2, 0.5 * (1.0 + r2), 0.9, 1.1, 1.0 + 1e-11}) {
    const auto r = ovm::krawczyk(g, guess);
    if (!r.proved) continue;
    const bool has1 = r.box.contains(1.0), has2 = r.box.contains(r2);
    EXPECT_NE(has1, has2) << guess << " " << rnd::show(r.box);
    EXPECT_TRUE(r.root.contains(has1 ? 1.0 : r2)) << guess;
  }
  // Three roots -1, 0, 1 of x^3 - x: a proved root is one of them, alone in its box.
  const auto cubic = [](const auto& x) { return x * sqr(x) - x; };
  for (double guess : {0.2, 0.5, 0.58, 0.6, 0.9, -0.4}) {
    const auto r = ovm::krawczyk(cubic, guess);
    if (!r.proved) continue;
    int roots = 0;
    for (double z : {-1.0, 0.0, 1.0}) roots += r.box.contains(z);
    EXPECT_EQ(roots, 1) << guess << " " << rnd::show(r.box);
  }
}

TEST(ExcludesZero, ProvesZeroFreeFunctions) {
  EXPECT_TRUE(
      ovm::excludes_zero([](const auto& x) { return sqr(x) + 1.0; }, Interval::whole()).proved);
  EXPECT_TRUE(
      ovm::excludes_zero([](const auto& x) { return sqr(x - 0.3) + 1e-10; }, Interval(0.0, 1.0))
          .proved);
  EXPECT_TRUE(
      ovm::excludes_zero([](const auto& x) { return exp(x) - 1e-300; }, Interval(-600.0, 0.0))
          .proved);
  EXPECT_TRUE(
      ovm::excludes_zero([](const auto& x) { return x - 2.0; }, Interval(-kInf, 1.99)).proved);
  EXPECT_TRUE(
      ovm::excludes_zero([](const auto& x) { return tanh(x) + 1.5; }, Interval::whole()).proved);
}

TEST(ExcludesZero, NeverProvesAFunctionWithAZero) {
  const Interval tenth = Interval::from_decimal("0.1");
  // Zeros: interior, irrational, double (touching), at an end of the domain, below the
  // smallest normal, at a non-double decimal, at infinity's side of a half-line.
  EXPECT_FALSE(ovm::excludes_zero(x2_minus_2, Interval(0.0, 10.0)).proved);
  EXPECT_FALSE(ovm::excludes_zero(x2_minus_2, Interval::whole()).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([](const auto& x) { return tanh(x) - 0.5; }, Interval(-5.0, 5.0)).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([](const auto& x) { return sqr(x - 1.0); }, Interval(0.0, 2.0)).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([](const auto& x) { return x - 1.0; }, Interval(1.0, 2.0)).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([](const auto& x) { return x - 1.0; }, Interval(0.0, 1.0)).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([](const auto& x) { return x - 1e-300; }, Interval(0.0, 1.0)).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([&](const auto& x) { return x - tenth; }, Interval(0.0, 1.0)).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([](const auto& x) { return x - 1e300; }, Interval(0.0, kInf)).proved);
  EXPECT_FALSE(
      ovm::excludes_zero([](const auto& x) { return log(x) + 10.0; }, Interval(1e-10, 1.0)).proved);
  // Undefined at 0 (DomainError there): not proved either.
  const auto r = ovm::excludes_zero([](const auto& x) { return 1.0 / x; }, Interval(-1.0, 1.0));
  EXPECT_FALSE(r.proved);
  ASSERT_TRUE(r.undecided.has_value());
  EXPECT_TRUE(r.undecided->contains(0.0));
}

TEST(ExcludesZero, BoxBudgetExhaustedIsNotProved) {
  // x (x - 0.6) + 0.0901 >= 1e-4 on [0, 1], but its natural enclosure there contains 0: it
  // needs bisection, so with a budget of one box it is not proved.
  const auto g = [](const auto& x) { return x * (x - 0.6) + 0.0901; };
  const auto r = ovm::excludes_zero(g, Interval(0.0, 1.0), 1);
  EXPECT_FALSE(r.proved);
  EXPECT_TRUE(r.undecided.has_value());
  EXPECT_TRUE(ovm::excludes_zero(g, Interval(0.0, 1.0)).proved);
}

TEST(Maximize, EnclosesKnownMaxima) {
  {
    const auto r = ovm::maximize([](const auto& x) { return x * (1.0 - x); }, Interval(0.0, 1.0));
    EXPECT_TRUE(r.value.contains(0.25)) << rnd::show(r.value);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.value.width(), 1e-12);
  }
  {
    // x e^{-x} on [0, 5]: 1/e at x = 1.
    const auto r = ovm::maximize([](const auto& x) { return x * exp(-x); }, Interval(0.0, 5.0));
    Ref e(mpfr_exp, -1.0);
    EXPECT_TRUE(e.inside(r.value)) << rnd::show(r.value);
    EXPECT_NEAR(r.argmax, 1.0, 1e-5);
    EXPECT_LE(r.value.width(), 1e-12);
  }
  {
    // The maximum at the right end: e on [0, 1].
    const auto r = ovm::maximize([](const auto& x) { return exp(x); }, Interval(0.0, 1.0));
    EXPECT_TRUE(Ref(mpfr_exp, 1.0).inside(r.value)) << rnd::show(r.value);
  }
  {
    // A narrow spike of height 1 at x = 3/10 (not a double): the upper bound must not miss it.
    const Interval c = Interval::from_decimal("0.3");
    const auto r = ovm::maximize([&](const auto& x) { return exp(-1e6 * sqr(x - c)); },
                                 Interval(0.0, 1.0), 1e-10);
    EXPECT_GE(r.value.hi(), 1.0) << rnd::show(r.value);
    EXPECT_LE(r.value.lo(), 1.0);
    EXPECT_GT(r.value.lo(), 0.99);
  }
  {
    // A parameter box: p x (1 - x), p in [1, 2]; the sup is p/4, so hi >= 1/2 and lo <= 1/4.
    const Interval p(1.0, 2.0);
    const auto r = ovm::maximize([&](const auto& x) { return p * (x * (1.0 - x)); },
                                 Interval(0.0, 1.0), 1e-6, 2000);
    EXPECT_GE(r.value.hi(), 0.5);
    EXPECT_LE(r.value.lo(), 0.25);
  }
}

// A function written with an accumulator, the natural shape of a model template: the
// maximum of x on [0, 1] is 1, so the proved upper bound must be >= 1.
TEST(Maximize, AccumulatedSumIsSound) {
  const auto g = [](const auto& x) {
    using S = std::decay_t<decltype(x)>;
    S sum(0.0);
    sum += x;
    sum += 0.5 * sqr(x);
    return sum;
  };
  const auto r = ovm::maximize(g, Interval(0.0, 1.0));
  EXPECT_GE(r.value.hi(), 1.5) << rnd::show(r.value);
  EXPECT_LE(r.value.lo(), 1.5);
}

TEST(Verdicts, FalseClaimsAreNeverProved) {
  const auto r = ovm::maximize([](const auto& x) { return x * (1.0 - x); }, Interval(0.0, 1.0));
  // True: max <= 0.26, max < 0.2500001.
  EXPECT_EQ(ovm::verdict_le(r.value, Interval(0.26)), Verdict::proved);
  EXPECT_EQ(ovm::verdict_lt(r.value, Interval(0.2500001)), Verdict::proved);
  // False: max <= 0.24 (refuted), max < 1/4 (the max is exactly 1/4), max <= just below 1/4.
  EXPECT_EQ(ovm::verdict_le(r.value, Interval(0.24)), Verdict::refuted);
  EXPECT_NE(ovm::verdict_lt(r.value, Interval(0.25)), Verdict::proved);
  EXPECT_NE(ovm::verdict_le(r.value, Interval(rnd::ulps(0.25, -1))), Verdict::proved);
  EXPECT_NE(ovm::verdict_lt(r.value, Interval(r.value.lo())), Verdict::proved);

  EXPECT_EQ(ovm::verdict_le(Interval(1.0, 2.0), Interval(2.0, 3.0)), Verdict::proved);
  EXPECT_EQ(ovm::verdict_lt(Interval(1.0, 2.0), Interval(2.0, 3.0)), Verdict::inconclusive);
  EXPECT_EQ(ovm::verdict_le(Interval(2.0, 3.0), Interval(1.0, 2.0)), Verdict::inconclusive);
  EXPECT_EQ(ovm::verdict_lt(Interval(2.0, 3.0), Interval(1.0, 2.0)), Verdict::refuted);
  EXPECT_EQ(ovm::verdict_le(Interval(3.0, 4.0), Interval(1.0, 2.0)), Verdict::refuted);

  // Random enclosures: proved means every pair of points satisfies the claim, refuted that
  // none does (checked at the extreme pairs, which decide it).
  rnd::Args g(0x7e5d1c7);
  long proved = 0, refuted = 0;
  for (int i = 0; i < 20000; ++i) {
    auto draw = [&] {
      const double x = g.between(-4, 4) * 0.5;
      return g.coin() ? Interval(x) : rnd::sorted(x, g.between(-4, 4) * 0.5);
    };
    const Interval a = draw(), b = draw();
    const Verdict le = ovm::verdict_le(a, b), lt = ovm::verdict_lt(a, b);
    if (le == Verdict::proved) {
      EXPECT_TRUE(a.hi() <= b.lo()) << rnd::show(a) << rnd::show(b);
    }
    if (le == Verdict::refuted) {
      EXPECT_TRUE(a.lo() > b.hi()) << rnd::show(a) << rnd::show(b);
    }
    if (lt == Verdict::proved) {
      EXPECT_TRUE(a.hi() < b.lo()) << rnd::show(a) << rnd::show(b);
    }
    if (lt == Verdict::refuted) {
      EXPECT_TRUE(a.lo() >= b.hi()) << rnd::show(a) << rnd::show(b);
    }
    EXPECT_NE(le, Verdict::consistent);
    proved += le == Verdict::proved;
    refuted += le == Verdict::refuted;
  }
  EXPECT_GT(proved, 1000);
  EXPECT_GT(refuted, 1000);
}

}  // namespace
