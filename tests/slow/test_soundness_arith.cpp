// Soundness of ovm::Interval arithmetic (+, -, *, /, unary -, sqr, abs, min, max) on 100,000
// random interval pairs from a fixed seed: mixed signs, signed zeros, subnormal, tiny and huge
// magnitudes (sums and products that overflow), points, thin and wide intervals, and operands
// close to each other (cancellation). The exact extremes of the image (attained at corners)
// are computed at 256 bits, rounded toward the side that makes the comparison exact
// (r.lo <= RD(m) iff r.lo <= m for a double r.lo), and must lie in the result; the result must
// also be tight: no endpoint more than 1 ulp outside the correctly rounded extreme (the count
// of results that are exactly the correctly rounded extremes is printed). Random interior
// pairs are checked too. Division by an interval containing 0 must throw ovm::DomainError.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "mpfr_ref.hpp"
#include "ovm/arithmetic/interval.hpp"
#include "random_args.hpp"

namespace {

using ovm::Interval;

constexpr int kPairs = 100000;
constexpr mpfr_prec_t kPrec = 256;

static_assert(kPrec == ref::kPrec);
using Mp = ref::Big;  // a 256-bit MPFR number

enum class Op { add, sub, mul, div, min, max, neg, sqr, abs };
const char* name(Op op) {
  switch (op) {
    case Op::add:
      return "+";
    case Op::sub:
      return "-";
    case Op::mul:
      return "*";
    case Op::div:
      return "/";
    case Op::min:
      return "min";
    case Op::max:
      return "max";
    case Op::neg:
      return "neg";
    case Op::sqr:
      return "sqr";
    case Op::abs:
      return "abs";
  }
  return "?";
}

// op(x, y) (or op(x) for the unary ones) at 256 bits, rounded in direction rnd.
void exact(mpfr_ptr out, Op op, double x, double y, mpfr_rnd_t rnd) {
  thread_local Mp a, b;
  mpfr_set_d(a.get(), x, MPFR_RNDN);  // exact
  mpfr_set_d(b.get(), y, MPFR_RNDN);
  switch (op) {
    case Op::add:
      mpfr_add(out, a.get(), b.get(), rnd);
      break;
    case Op::sub:
      mpfr_sub(out, a.get(), b.get(), rnd);
      break;
    case Op::mul:
      mpfr_mul(out, a.get(), b.get(), rnd);
      break;
    case Op::div:
      mpfr_div(out, a.get(), b.get(), rnd);
      break;
    case Op::min:
      mpfr_min(out, a.get(), b.get(), rnd);
      break;
    case Op::max:
      mpfr_max(out, a.get(), b.get(), rnd);
      break;
    case Op::neg:
      mpfr_neg(out, a.get(), rnd);
      break;
    case Op::sqr:
      mpfr_sqr(out, a.get(), rnd);
      break;
    case Op::abs:
      mpfr_abs(out, a.get(), rnd);
      break;
  }
}

Interval apply(Op op, const Interval& a, const Interval& b) {
  switch (op) {
    case Op::add:
      return a + b;
    case Op::sub:
      return a - b;
    case Op::mul:
      return a * b;
    case Op::div:
      return a / b;
    case Op::min:
      return ovm::min(a, b);
    case Op::max:
      return ovm::max(a, b);
    case Op::neg:
      return -a;
    case Op::sqr:
      return ovm::sqr(a);
    case Op::abs:
      return ovm::abs(a);
  }
  return a;
}

bool unary(Op op) {
  return op == Op::neg || op == Op::sqr || op == Op::abs;
}

// An interval endpoint from a mixture of magnitudes and special values.
double endpoint(rnd::Args& g) {
  switch (g.below(11)) {
    case 0:
      return g.any_finite();
    case 1:
      return g.subnormal();
    case 2:
      return g.coin() ? 0.0 : -0.0;
    case 3:
      return g.between(-8, 8);
    case 4:
    case 5:
      return g.signed_magnitude(-1074, 1023);
    case 6:
      return g.signed_magnitude(-30, 30);
    case 7:
      return g.sign() * DBL_MAX * (1 - g.unit() * 0x1p-8);  // sums overflow
    case 8:
      return g.signed_magnitude(-1080, -1000);  // around DBL_MIN
    case 9:
      return g.sign() * rnd::ulps(DBL_MAX, -g.between(0, 64));  // TwoSum near overflow
    default:
      return g.sign() * g.unit();
  }
}

Interval operand(rnd::Args& g) {
  const double x = endpoint(g);
  switch (g.below(5)) {
    case 0:
      return Interval(x);
    case 1: {
      const double y = rnd::ulps(x, g.between(1, 8));
      return std::isfinite(y) ? Interval(x, y) : Interval(x);
    }
    case 2:
      return Interval(-std::fabs(x), std::fabs(endpoint(g)));  // straddles 0
    default:
      return rnd::sorted(x, endpoint(g));
  }
}

// b close to a: the same interval, or a shifted or scaled by a few ulps (cancellation in -).
Interval neighbour(rnd::Args& g, const Interval& a) {
  if (g.coin()) return a;
  const int k = g.between(-4, 4);
  const double lo = rnd::ulps(a.lo(), k), hi = rnd::ulps(a.hi(), k + g.between(0, 4));
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) return a;
  return Interval(lo, hi);
}

struct Tally {
  long checked = 0, optimal = 0, threw = 0, failures = 0;
  std::vector<std::string> first;
  void fail(const std::string& s) {
    if (++failures <= 10) first.push_back(s);
  }
};

class Checker {
 public:
  // The exact image of a op b lies in r, within 1 ulp of the correctly rounded extremes.
  void corners(Op op, const Interval& a, const Interval& b, const Interval& r, Tally& t) {
    const double xs[2] = {a.lo(), a.hi()};
    const double ys[2] = {b.lo(), b.hi()};
    bool first = true;
    for (double x : xs) {
      for (double y : ys) {
        exact(d_.get(), op, x, y, MPFR_RNDD);
        exact(u_.get(), op, x, y, MPFR_RNDU);
        if (first || mpfr_less_p(d_.get(), lo_.get())) mpfr_set(lo_.get(), d_.get(), MPFR_RNDN);
        if (first || mpfr_greater_p(u_.get(), hi_.get())) mpfr_set(hi_.get(), u_.get(), MPFR_RNDN);
        first = false;
      }
    }
    // sqr and abs of an interval containing 0 attain 0 in its interior.
    if ((op == Op::sqr || op == Op::abs) && a.lo() <= 0 && 0 <= a.hi()) {
      mpfr_set_zero(lo_.get(), 1);
    }
    ++t.checked;
    const double lo = mpfr_get_d(lo_.get(), MPFR_RNDD), hi = mpfr_get_d(hi_.get(), MPFR_RNDU);
    const bool inside = mpfr_cmp_d(lo_.get(), r.lo()) >= 0 && mpfr_cmp_d(hi_.get(), r.hi()) <= 0;
    const bool tight = r.lo() >= rnd::ulps(lo, -1) && r.hi() <= rnd::ulps(hi, 1);
    t.optimal += r.lo() == lo && r.hi() == hi;
    if (!inside || !tight) {
      t.fail(std::string(name(op)) + " of " + rnd::show(a) +
             (unary(op) ? "" : ", " + rnd::show(b)) + " = " + rnd::show(r) +
             (inside ? " is more than 1 ulp wider than " : " misses the exact image ") +
             rnd::show(Interval(lo, hi)));
    }
  }
  // op(x, y) for one random point of each operand lies in r.
  void interior(rnd::Args& g, Op op, const Interval& a, const Interval& b, const Interval& r,
                Tally& t) {
    const double x = g.inside(a.lo(), a.hi()), y = g.inside(b.lo(), b.hi());
    exact(d_.get(), op, x, y, MPFR_RNDD);
    exact(u_.get(), op, x, y, MPFR_RNDU);
    if (mpfr_cmp_d(d_.get(), r.lo()) < 0 || mpfr_cmp_d(u_.get(), r.hi()) > 0) {
      t.fail(std::string(name(op)) + " of " + rnd::show(a) + ", " + rnd::show(b) + " = " +
             rnd::show(r) + " misses the value at " + ovm::hex(x) + ", " + ovm::hex(y));
    }
  }

 private:
  Mp d_, u_, lo_, hi_;
};

// An operand that excludes 0 (a valid divisor).
Interval zero_free(rnd::Args& g) {
  for (;;) {
    const Interval b = operand(g);
    if (!b.contains(0.0)) return b;
  }
}

// a op b: contains the exact image (or, for a divisor containing 0, throws DomainError).
void check(rnd::Args& g, Checker& c, Op op, const Interval& a, const Interval& b, Tally& t) {
  const bool zero_divisor = op == Op::div && b.contains(0.0);
  Interval r;
  try {
    r = apply(op, a, b);
  } catch (const ovm::DomainError&) {
    if (zero_divisor) {
      ++t.threw;
    } else {
      t.fail(std::string(name(op)) + " of " + rnd::show(a) + ", " + rnd::show(b) + " threw");
    }
    return;
  }
  if (zero_divisor) {
    t.fail("division by " + rnd::show(b) + " (contains 0) returned " + rnd::show(r));
    return;
  }
  c.corners(op, a, b, r, t);
  c.interior(g, op, a, b, r, t);
}

TEST(ArithmeticSoundness, ContainsExactImageAndIsTight) {
  const std::vector<Op> ops = {Op::add, Op::sub, Op::mul, Op::div, Op::min,
                               Op::max, Op::neg, Op::sqr, Op::abs};
  std::vector<Tally> tallies(ops.size());
  rnd::Args g(0xa417);
  Checker c;
  long mixed = 0, with_zero = 0;
  for (int i = 0; i < kPairs; ++i) {
    const Interval a = operand(g);
    const Interval b = g.below(4) == 0 ? neighbour(g, a) : operand(g);
    mixed += (a.lo() < 0 && a.hi() > 0) || (b.lo() < 0 && b.hi() > 0);
    with_zero += a.contains(0.0) || b.contains(0.0);
    for (std::size_t k = 0; k < ops.size(); ++k) {
      check(g, c, ops[k], a, b, tallies[k]);
      // Every pair also gets a division by a divisor that excludes 0.
      if (ops[k] == Op::div && b.contains(0.0)) check(g, c, Op::div, a, zero_free(g), tallies[k]);
    }
  }
  std::cout << "[soundness] arithmetic: " << kPairs << " interval pairs (" << mixed
            << " with a mixed-sign operand, " << with_zero << " with an operand containing 0)\n";
  for (std::size_t k = 0; k < ops.size(); ++k) {
    const Tally& t = tallies[k];
    std::cout << "[soundness]   " << name(ops[k]) << ": " << t.checked
              << " checked for exact containment and tightness (" << t.optimal
              << " with both endpoints the correctly rounded extremes)";
    if (ops[k] == Op::div) std::cout << ", " << t.threw << " zero divisors threw DomainError";
    std::cout << ", " << t.failures << " failures\n";
    ::testing::Test::RecordProperty(std::string("checked_") + name(ops[k]),
                                    static_cast<int>(t.checked));
    for (const auto& f : t.first) ADD_FAILURE() << f;
    EXPECT_EQ(t.failures, 0) << name(ops[k]);
  }
  EXPECT_GE(tallies[3].checked, kPairs);
  EXPECT_GT(tallies[3].threw, 1000);  // zero divisors were exercised
}

// Every pair from a set of extreme doubles: near overflow (DBL_MAX and its neighbours, the
// ulp of DBL_MAX), around DBL_MIN, subnormals, and powers of two at the edges of the ranges
// where error-free transformations are exact; as points and as thin intervals.
TEST(ArithmeticSoundness, ExtremeOperandSweep) {
  std::vector<double> v = {0.0,       -0.0,     1.0,     0x1p-1074, 3 * 0x1p-1074,
                           0x1p-1022, 0x1p1023, 0x1p971, 0x1p970,   3 * 0x1p969};
  for (int e : {-1060, -1021, -1000, -970, -969, -961, -960, -959, -900, -537, -511, 511, 512, 537,
                969, 999, 1000, 1001}) {
    v.push_back(std::ldexp(1.0, e));
    v.push_back(rnd::ulps(std::ldexp(1.0, e), 1));
    v.push_back(rnd::ulps(std::ldexp(1.0, e), -1));
    v.push_back(std::ldexp(1.0 + 0x1p-30, e));
  }
  for (int k = 0; k < 6; ++k) v.push_back(rnd::ulps(DBL_MAX, -k));
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) v.push_back(-v[i]);
  std::vector<Interval> xs;
  for (double x : v) {
    xs.emplace_back(x);
    const double y = rnd::ulps(x, 1);
    if (std::isfinite(y)) xs.emplace_back(x, y);
  }
  rnd::Args g(0xe7);
  Checker c;
  Tally t;
  for (const auto& a : xs) {
    for (const auto& b : xs) {
      for (Op op : {Op::add, Op::sub, Op::mul, Op::div, Op::sqr}) check(g, c, op, a, b, t);
    }
  }
  std::cout << "[soundness] extreme operands: " << xs.size() << " intervals, " << t.checked
            << " results checked, " << t.failures << " failures\n";
  for (const auto& f : t.first) ADD_FAILURE() << f;
  EXPECT_EQ(t.failures, 0);
}

}  // namespace
