// The error-free-transformation rounding policy against MPFR: every directed bound must
// contain the exact result (checked at 512 bits, where sums, products of doubles are exact),
// and equal MPFR's correctly rounded RNDD/RNDU result at 53 bits unless the operands are in
// the fallback range (underflow, overflow), where one extra ulp is allowed.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <limits>
#include <random>

#include "ovm/arithmetic/rounding.hpp"

namespace {

using ovm::ErrorFreeRounding;

double random_double(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-1074, 1023);
  switch (kind(rng)) {
    case 0:
      return std::ldexp(unit(rng), expo(rng));  // anything, subnormals included
    case 1:
      return std::ldexp(unit(rng), -1060);  // subnormal
    case 2:
      return std::ldexp(unit(rng), 1023);  // huge
    case 3:
      return static_cast<double>(static_cast<int>(unit(rng) * 100));  // small integers
    default:
      return std::ldexp(unit(rng), expo(rng) / 16);  // moderate
  }
}

using Mpfr2 = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t);

void check_binary(const char* name, Mpfr2 op, double (*down)(double, double),
                  double (*up)(double, double), bool division) {
  std::mt19937_64 rng(12345);
  mpfr_t a, b, exact, r53;
  mpfr_inits2(2400, a, b, exact, static_cast<mpfr_ptr>(nullptr));
  mpfr_init2(r53, 53);
  long failures = 0, loose = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = random_double(rng), y = random_double(rng);
    if (division && y == 0) continue;
    mpfr_set_d(a, x, MPFR_RNDN);
    mpfr_set_d(b, y, MPFR_RNDN);
    op(exact, a, b, MPFR_RNDN);  // exact for + - *; for / within 2^-2400 relative
    const double lo = down(x, y), hi = up(x, y);
    const bool ok = mpfr_cmp_d(exact, lo) >= 0 && mpfr_cmp_d(exact, hi) <= 0;
    if (!ok && ++failures < 5) {
      ADD_FAILURE() << name << "(" << std::hexfloat << x << ", " << y << ") = [" << lo << ", " << hi
                    << "] misses the exact result";
    }
    op(r53, a, b, MPFR_RNDD);
    const double dd = mpfr_get_d(r53, MPFR_RNDD);
    op(r53, a, b, MPFR_RNDU);
    const double du = mpfr_get_d(r53, MPFR_RNDU);
    const double mag = std::fabs(dd);
    const bool normal_range =
        mag >= 0x1p-900 && mag <= 0x1p900 && std::fabs(x) >= 0x1p-900 && std::fabs(x) <= 0x1p900;
    if (normal_range) {
      EXPECT_TRUE(lo == dd && hi == du)
          << name << " not correctly rounded at " << std::hexfloat << x << ", " << y;
    } else if (lo != dd || hi != du) {
      ++loose;
      EXPECT_TRUE(lo == ovm::next_down(dd) || lo == dd || std::isinf(dd))
          << name << std::hexfloat << " " << x << " " << y;
      EXPECT_TRUE(hi == ovm::next_up(du) || hi == du || std::isinf(du))
          << name << std::hexfloat << " " << x << " " << y;
    }
  }
  EXPECT_EQ(failures, 0) << name;
  std::cout << name << ": " << n << " pairs, " << loose
            << " bounds one ulp wider than optimal (extreme operands)\n";
  mpfr_clears(a, b, exact, r53, static_cast<mpfr_ptr>(nullptr));
}

TEST(ErrorFreeRounding, Add) {
  check_binary("add", mpfr_add, ErrorFreeRounding::add_down, ErrorFreeRounding::add_up, false);
}
TEST(ErrorFreeRounding, Sub) {
  check_binary("sub", mpfr_sub, ErrorFreeRounding::sub_down, ErrorFreeRounding::sub_up, false);
}
TEST(ErrorFreeRounding, Mul) {
  check_binary("mul", mpfr_mul, ErrorFreeRounding::mul_down, ErrorFreeRounding::mul_up, false);
}
TEST(ErrorFreeRounding, Div) {
  check_binary("div", mpfr_div, ErrorFreeRounding::div_down, ErrorFreeRounding::div_up, true);
}

TEST(ErrorFreeRounding, SqrtAndSpecialValues) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double max = std::numeric_limits<double>::max();
  EXPECT_EQ(ErrorFreeRounding::add_down(max, max), max);
  EXPECT_EQ(ErrorFreeRounding::add_up(max, max), inf);
  EXPECT_EQ(ErrorFreeRounding::add_down(1.0, inf), inf);
  EXPECT_EQ(ErrorFreeRounding::add_down(-inf, inf), -inf);  // undefined: widest bound
  EXPECT_EQ(ErrorFreeRounding::add_up(-inf, inf), inf);
  EXPECT_EQ(ErrorFreeRounding::mul_down(0.0, inf), -inf);
  EXPECT_EQ(ErrorFreeRounding::mul_up(-max, 2.0), -max);
  EXPECT_LT(ErrorFreeRounding::add_down(1.0, 0x1p-60), ErrorFreeRounding::add_up(1.0, 0x1p-60));
  EXPECT_EQ(ErrorFreeRounding::add_down(1.0, 0x1p-60), 1.0);
  EXPECT_EQ(ErrorFreeRounding::mul_down(3.0, 5.0), 15.0);
  EXPECT_EQ(ErrorFreeRounding::mul_up(3.0, 5.0), 15.0);
  EXPECT_GT(ErrorFreeRounding::mul_up(0x1p-600, 0x1p-600), 0.0);  // underflow to 0 widened
  EXPECT_EQ(ErrorFreeRounding::mul_down(0x1p-600, 0x1p-600), 0.0);
  std::mt19937_64 rng(7);
  mpfr_t a, r;
  mpfr_init2(a, 53);
  mpfr_init2(r, 53);
  for (int i = 0; i < 100000; ++i) {
    const double x = std::fabs(random_double(rng));
    mpfr_set_d(a, x, MPFR_RNDN);
    mpfr_sqrt(r, a, MPFR_RNDD);
    const double dd = mpfr_get_d(r, MPFR_RNDD);
    mpfr_sqrt(r, a, MPFR_RNDU);
    const double du = mpfr_get_d(r, MPFR_RNDU);
    const double lo = ErrorFreeRounding::sqrt_down(x), hi = ErrorFreeRounding::sqrt_up(x);
    ASSERT_TRUE(lo <= dd && du <= hi) << std::hexfloat << x;
    ASSERT_TRUE(lo >= ovm::next_down(dd) && hi <= ovm::next_up(du)) << std::hexfloat << x;
  }
  mpfr_clear(a);
  mpfr_clear(r);
}

}  // namespace
