// Soundness of the elementary functions of ovm::Interval against MPFR at 256 bits.
//
// For each function, 100,000 random interval arguments (points, thin and wide intervals,
// half-lines, arguments a few ulps from a domain edge or an overflow/underflow threshold,
// subnormal and huge magnitudes) from a fixed seed. The true image's extremes (the endpoints
// for the increasing functions; both endpoints and 0 for the even log_cosh) and random
// interior points must lie in the result. The comparison is exact: the reference value is
// rounded at 256 bits in the direction that makes "reference inside" imply "true value inside"
// (lo <= RD(f(x)) <= f(x), f(x) <= RU(f(x)) <= hi), and is compared with mpfr_cmp_d.
// Each extreme must also be tight: no bound more than 1 ulp outside the correctly rounded
// one, so a function that returned [-inf, inf] would fail.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <iostream>
#include <string>
#include <vector>

#include "mpfr_ref.hpp"
#include "ovm/arithmetic/interval.hpp"
#include "random_args.hpp"

namespace {

using ovm::Interval;
using rnd::kInf;

constexpr int kSamples = 100000;
constexpr mpfr_prec_t kPrec = 256;

static_assert(kPrec == ref::kPrec);
using Mp = ref::Big;  // a 256-bit MPFR number

using MpfrUnary = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t);

// log cosh x at 256 bits, rounded in direction rnd, by a formula the library does not use:
// log cosh a = log1p(2 sinh(a/2)^2) for a = |x| (every step increasing in its input for a >= 0,
// so rounding each step in direction rnd bounds the result in that direction). Beyond 2^28,
// where sinh would leave MPFR's exponent range, the identity a - log 2 + log1p(exp(-2a)).
void ref_log_cosh(mpfr_ptr out, double x, mpfr_rnd_t rnd) {
  thread_local Mp a, t, l2;
  const mpfr_rnd_t opp = rnd == MPFR_RNDD ? MPFR_RNDU : MPFR_RNDD;
  mpfr_set_d(a.get(), std::fabs(x), MPFR_RNDN);
  if (std::fabs(x) <= 0x1p28) {
    mpfr_div_2ui(t.get(), a.get(), 1, MPFR_RNDN);  // exact
    mpfr_sinh(t.get(), t.get(), rnd);
    mpfr_sqr(t.get(), t.get(), rnd);
    mpfr_mul_2ui(t.get(), t.get(), 1, MPFR_RNDN);  // exact
    mpfr_log1p(out, t.get(), rnd);
  } else {
    mpfr_mul_si(t.get(), a.get(), -2, MPFR_RNDN);
    mpfr_exp(t.get(), t.get(), rnd);
    mpfr_log1p(t.get(), t.get(), rnd);
    mpfr_const_log2(l2.get(), opp);
    mpfr_sub(out, a.get(), l2.get(), rnd);
    mpfr_add(out, out, t.get(), rnd);
  }
}

struct Function {
  const char* name;
  Interval (*f)(const Interval&);
  MpfrUnary mpfr;   // nullptr: log_cosh, evaluated by ref_log_cosh
  bool increasing;  // otherwise even, decreasing on (-inf, 0] and increasing on [0, inf)
  bool (*in_domain)(double);
  bool minus_inf_ok, plus_inf_ok;  // accepts -inf / +inf as an endpoint
  int emax;                        // largest binary exponent of the "relevant" magnitudes
  std::vector<double> edges;       // domain edges, overflow/underflow thresholds, switch points
};

void reference(const Function& fn, double x, mpfr_rnd_t rnd, mpfr_ptr out) {
  if (fn.mpfr == nullptr) return ref_log_cosh(out, x, rnd);
  thread_local Mp arg;
  mpfr_set_d(arg.get(), x, MPFR_RNDN);  // exact
  fn.mpfr(out, arg.get(), rnd);
}

bool everywhere(double) {
  return true;
}

std::vector<Function> functions() {
  return {
      {"exp",
       ovm::exp,
       mpfr_exp,
       true,
       everywhere,
       true,
       true,
       10,
       {0.0, 709.782712893384, -708.3964185322641, -745.1332191019411, -744.44007192138121}},
      {"expm1",
       ovm::expm1,
       mpfr_expm1,
       true,
       everywhere,
       true,
       true,
       10,
       {0.0, 709.782712893384, -37.42994775023705, -745.1332191019411, 0x1p-54}},
      {"log",
       ovm::log,
       mpfr_log,
       true,
       [](double x) { return x > 0; },
       false,
       true,
       1023,
       {0.0, 1.0, 0x1p-1022, 1.7976931348623157e308}},
      {"log1p",
       ovm::log1p,
       mpfr_log1p,
       true,
       [](double x) { return x > -1; },
       false,
       true,
       1023,
       {-1.0, 0.0, 0x1p-53, 1.7976931348623157e308}},
      {"sqrt",
       ovm::sqrt,
       mpfr_sqrt,
       true,
       [](double x) { return x >= 0; },
       false,
       true,
       1023,
       {0.0, 1.0, 0x1p-1022, 1.7976931348623157e308}},
      {"tanh",
       ovm::tanh,
       mpfr_tanh,
       true,
       everywhere,
       true,
       true,
       8,
       {0.0, 19.061547465398498, -19.061547465398498, 0x1p-26, -0x1p-26}},
      {"atanh",
       ovm::atanh,
       mpfr_atanh,
       true,
       [](double x) { return -1 < x && x < 1; },
       false,
       false,
       -1,
       {-1.0, 1.0, 0.0, 0.5, -0.5, 0x1p-26}},
      {"log_cosh",
       ovm::log_cosh,
       nullptr,
       false,
       everywhere,
       true,
       true,
       40,
       {0.0, 0x1p-10, -0x1p-10, 0x1p-26, 0x1p-511, 20.0, -20.0, 0x1p28, -0x1p28}},
  };
}

// One argument in the function's domain, from a mixture of strategies.
double draw(rnd::Args& g, const Function& fn) {
  for (;;) {
    double x;
    switch (g.below(8)) {
      case 0:
        x = g.any_finite();
        break;
      case 1:
        x = g.subnormal();
        break;
      case 2:
        x = g.sign() * g.unit() * std::ldexp(1.0, std::max(fn.emax, 1));
        break;
      case 3:
      case 4:
        x = g.signed_magnitude(-1074, fn.emax);
        break;
      default:
        x = g.near(fn.edges[g.below(fn.edges.size())]);
        break;
    }
    if (std::isfinite(x) && fn.in_domain(x)) return x;
  }
}

struct Tally {
  long points = 0, thin = 0, wide = 0, half_lines = 0, evaluations = 0, failures = 0;
  std::vector<std::string> first_failures;
  void fail(const std::string& what) {
    if (++failures <= 10) first_failures.push_back(what);
  }
};

class Checker {
 public:
  Checker(const Function& fn, Tally& t) : fn_(fn), t_(t) {}

  // The value at x lies in r.
  void contains_value(const Interval& arg, const Interval& r, double x) {
    ++t_.evaluations;
    reference(fn_, x, MPFR_RNDD, down_.get());
    reference(fn_, x, MPFR_RNDU, up_.get());
    if (mpfr_cmp_d(down_.get(), r.lo()) < 0 || mpfr_cmp_d(up_.get(), r.hi()) > 0) {
      t_.fail(std::string(fn_.name) + rnd::show(arg) + " = " + rnd::show(r) + " misses f(" +
              ovm::hex(x) + ")");
    }
  }
  // r.lo is at most 1 ulp below the correctly rounded-down value of f at x_min, and r.hi at
  // most 1 ulp above the correctly rounded-up value at x_max.
  void tight(const Interval& arg, const Interval& r, double x_min, double x_max) {
    reference(fn_, x_min, MPFR_RNDD, down_.get());
    reference(fn_, x_max, MPFR_RNDU, up_.get());
    const double lo = mpfr_get_d(down_.get(), MPFR_RNDD);
    const double hi = mpfr_get_d(up_.get(), MPFR_RNDU);
    if (r.lo() < rnd::ulps(lo, -1) || r.hi() > rnd::ulps(hi, 1)) {
      t_.fail(std::string(fn_.name) + rnd::show(arg) + " = " + rnd::show(r) +
              " is not tight: correctly rounded [" + ovm::hex(lo) + ", " + ovm::hex(hi) + "]");
    }
  }

 private:
  const Function& fn_;
  Tally& t_;
  Mp down_, up_;
};

void check(rnd::Args& g, const Function& fn, const Interval& x, Checker& c, Tally& t) {
  Interval r;
  try {
    r = fn.f(x);
  } catch (const std::exception& e) {
    t.fail(std::string(fn.name) + rnd::show(x) + " threw in its domain: " + e.what());
    return;
  }
  const double a = x.lo(), b = x.hi();
  c.contains_value(x, r, a);
  if (b != a) c.contains_value(x, r, b);
  if (fn.increasing) {
    c.tight(x, r, a, b);
  } else {
    const bool has_zero = a <= 0 && 0 <= b;
    if (has_zero) c.contains_value(x, r, 0.0);
    const double near = std::fabs(a) <= std::fabs(b) ? a : b;
    const double far = std::fabs(a) <= std::fabs(b) ? b : a;
    c.tight(x, r, has_zero ? 0.0 : near, far);
  }
  if (a != b && std::isfinite(a) && std::isfinite(b)) {
    const int interior = fn.increasing ? 1 : 4;
    for (int i = 0; i < interior; ++i) c.contains_value(x, r, g.inside(a, b));
  }
  // A point argument with a finite normal result: width at most 2 ulps.
  if (a == b && std::fabs(r.lo()) >= 0x1p-1022 && std::isfinite(r.hi()) &&
      r.hi() > rnd::ulps(r.lo(), 2)) {
    t.fail(std::string(fn.name) + rnd::show(x) + " = " + rnd::show(r) + " is wider than 2 ulps");
  }
}

void run_function(const Function& fn, std::uint64_t seed) {
  rnd::Args g(seed);
  Tally t;
  Checker c(fn, t);
  for (int i = 0; i < kSamples; ++i) {
    const double x = draw(g, fn);
    const std::uint64_t kind = g.below(10);
    Interval arg(x);
    if (kind < 3) {
      ++t.points;
    } else if (kind < 5) {
      const double y = rnd::ulps(x, g.between(1, 8));
      if (std::isfinite(y) && fn.in_domain(y)) {
        arg = Interval(x, y);
        ++t.thin;
      } else {
        ++t.points;
      }
    } else if (kind < 9 || (!fn.minus_inf_ok && !fn.plus_inf_ok)) {
      arg = rnd::sorted(x, draw(g, fn));
      ++t.wide;
    } else {
      ++t.half_lines;
      const bool up = fn.plus_inf_ok && (!fn.minus_inf_ok || g.coin());
      if (fn.minus_inf_ok && fn.plus_inf_ok && g.below(16) == 0) {
        arg = Interval::whole();
      } else {
        arg = up ? Interval(x, kInf) : Interval(-kInf, x);
      }
    }
    check(g, fn, arg, c, t);
  }
  std::cout << "[soundness] " << fn.name << ": " << kSamples << " arguments (" << t.points
            << " points, " << t.thin << " thin, " << t.wide << " wide, " << t.half_lines
            << " half-lines), " << t.evaluations << " MPFR-256 reference values, " << t.failures
            << " failures\n";
  ::testing::Test::RecordProperty(std::string(fn.name) + "_arguments", kSamples);
  ::testing::Test::RecordProperty(std::string(fn.name) + "_failures", static_cast<int>(t.failures));
  for (const auto& f : t.first_failures) ADD_FAILURE() << f;
  EXPECT_EQ(t.failures, 0) << fn.name;
}

class Elementary : public ::testing::TestWithParam<int> {};

TEST_P(Elementary, ContainsTrueImageAndIsTight) {
  const Function fn = functions()[static_cast<std::size_t>(GetParam())];
  run_function(fn, 0x5eed0000u + static_cast<std::uint64_t>(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(AllFunctions, Elementary, ::testing::Range(0, 8),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(
                               functions()[static_cast<std::size_t>(info.param)].name);
                         });

// Out-of-domain arguments throw ovm::DomainError, never a clipped result.
struct OutOfDomain {
  const char* name;
  Interval (*f)(const Interval&);
  Interval (*draw)(rnd::Args&);
};

double some_double(rnd::Args& g) {
  return g.coin() ? g.any_finite() : g.signed_magnitude(-1074, 10);
}
// [a, b] with a drawn by `lo` and b >= a (a itself, a random double above it, or +inf).
Interval from_lo(rnd::Args& g, double a) {
  switch (g.below(4)) {
    case 0:
      return Interval(a);
    case 1:
      return Interval(a, kInf);
    default: {
      double b = some_double(g);
      while (b < a) b = some_double(g);
      return Interval(a, b);
    }
  }
}
Interval from_hi(rnd::Args& g, double b) {
  const Interval r = from_lo(g, -b);
  return Interval(-r.hi(), -r.lo());
}
// A double <= edge: the edge itself, a few ulps below, far below, or -inf.
double at_or_below(rnd::Args& g, double edge) {
  switch (g.below(5)) {
    case 0:
      return edge;
    case 1:
      return rnd::ulps(edge, -g.between(1, 16));
    case 2:
      return edge - g.magnitude(-1074, 1023);
    case 3:
      return -kInf;
    default:
      return edge == 0 ? (g.coin() ? -0.0 : -std::fabs(g.subnormal())) : edge;
  }
}
std::vector<OutOfDomain> out_of_domain() {
  return {
      {"log", ovm::log, [](rnd::Args& g) { return from_lo(g, at_or_below(g, 0.0)); }},
      {"log1p", ovm::log1p, [](rnd::Args& g) { return from_lo(g, at_or_below(g, -1.0)); }},
      {"sqrt", ovm::sqrt,
       [](rnd::Args& g) {
         double a = at_or_below(g, 0.0);
         while (a == 0) a = at_or_below(g, 0.0);  // -0 and +0 are in sqrt's domain
         return from_lo(g, a);
       }},
      {"atanh", ovm::atanh,
       [](rnd::Args& g) {
         return g.coin() ? from_lo(g, at_or_below(g, -1.0)) : from_hi(g, -at_or_below(g, -1.0));
       }},
  };
}

TEST(ElementaryDomain, OutOfDomainThrowsDomainError) {
  rnd::Args g(0xd0a1a);
  constexpr int kPerFunction = 20000;
  for (const auto& fn : out_of_domain()) {
    long thrown = 0;
    for (int i = 0; i < kPerFunction; ++i) {
      const Interval x = fn.draw(g);
      try {
        const Interval r = fn.f(x);
        ADD_FAILURE() << fn.name << rnd::show(x) << " returned " << rnd::show(r)
                      << " instead of throwing DomainError";
      } catch (const ovm::DomainError&) {
        ++thrown;
      }
    }
    std::cout << "[soundness] " << fn.name << ": " << thrown << " of " << kPerFunction
              << " out-of-domain arguments threw DomainError\n";
    EXPECT_EQ(thrown, kPerFunction) << fn.name;
  }
}

}  // namespace
