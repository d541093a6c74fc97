// The simulation's exp and log (simd_math.hpp): accuracy against MPFR at 256 bits, special
// values, the 2^(j/64) table, and the property the simulation relies on: every lane of a pair
// or a packet gives exactly the bits of the plain double version, whatever its neighbours are
// (so a path's result depends neither on the pair variant of the build nor on its packet).
#include <gtest/gtest.h>
#include <mpfr.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "mpfr_ref.hpp"
#include "ovm/arithmetic/simd.hpp"
#include "random_args.hpp"

namespace {

using ovm::simd::kLanes;
using ovm::simd::kPairLanes;
using ovm::simd::Pair;
using ovm::simd::Vec;

constexpr double kInf = std::numeric_limits<double>::infinity();

// |y - f| in units of the last place of f (the correctly rounded value's ulp; subnormal ulps
// below 2^-1022).
double ulp_error(double y, const ref::Big& f) {
  const double fd = f.to_double();
  int e = std::ilogb(fd == 0 ? std::numeric_limits<double>::denorm_min() : fd);
  e = std::max(e, -1022);
  const ref::Big diff = ref::abs(ref::Big(y) - f);
  ref::Big scaled;
  mpfr_mul_2si(scaled.get(), diff.get(), 52 - e, MPFR_RNDN);
  return scaled.to_double();
}

// The double (scalar lane) results for xs, and the same through pairs and through packets.
template <class F>
std::vector<double> on_pairs(const std::vector<double>& xs, F f) {
  std::vector<double> out(xs.size());
  for (std::size_t i = 0; i + kPairLanes <= xs.size(); i += kPairLanes)
    ovm::simd::pstore(out.data() + i, f(ovm::simd::pload(xs.data() + i)));
  return out;
}
template <class F>
std::vector<double> on_packets(const std::vector<double>& xs, F f) {
  std::vector<double> out(xs.size());
  for (std::size_t i = 0; i + kLanes <= xs.size(); i += kLanes)
    f(Vec::load(xs.data() + i)).store(out.data() + i);
  return out;
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b) ||
         (std::isnan(a) && std::isnan(b));
}

// Arguments for exp: every range the function distinguishes, shuffled so that fast-path and
// wide-path arguments share pairs and packets.
std::vector<double> exp_args(int n) {
  rnd::Args g(20261212);
  std::vector<double> xs;
  for (int i = 0; i < n; ++i) {
    switch (g.below(6)) {
      case 0:  // the whole finite-result range
        xs.push_back(-745.0 + 1454.7 * g.unit());
        break;
      case 1:  // the model's range (tanh and log cosh arguments)
        xs.push_back(g.sign() * 40.0 * g.unit());
        break;
      case 2:  // small arguments, every binade
        xs.push_back(g.sign() * std::ldexp(1.0 + g.unit(), -g.between(1, 1074)));
        break;
      case 3:  // around the fast-path edge 708 and the overflow threshold
        xs.push_back(g.sign() * (708.0 + 2.0 * g.unit()));
        break;
      case 4:  // subnormal results
        xs.push_back(-708.4 - 37.0 * g.unit());
        break;
      default:
        xs.push_back(g.any_finite());
    }
  }
  return xs;
}

std::vector<double> log_args(int n) {
  rnd::Args g(1212);
  std::vector<double> xs;
  for (int i = 0; i < n; ++i) {
    switch (g.below(4)) {
      case 0:  // close to 1, where log x is small
        xs.push_back(1.0 + g.sign() * std::ldexp(g.unit(), -g.between(1, 60)));
        break;
      case 1:  // the model's range (log(1 + e), e in (0, 1])
        xs.push_back(1.0 + g.unit());
        break;
      case 2:  // subnormals
        xs.push_back(std::abs(g.subnormal()));
        break;
      default:  // every binade
        xs.push_back(std::abs(g.any_finite()));
    }
  }
  return xs;
}

TEST(SimdMath, Exp2TableIsCorrectlyRounded) {
  for (int j = 0; j < 64; ++j) {
    ref::Big v;
    mpfr_set_si(v.get(), j, MPFR_RNDN);
    mpfr_div_ui(v.get(), v.get(), 64, MPFR_RNDN);
    mpfr_exp2(v.get(), v.get(), MPFR_RNDN);
    EXPECT_EQ(ovm::simd::kExp2Table[j], v.to_double()) << "j = " << j;
  }
}

TEST(SimdMath, ExpIsWithinOneAndAHalfUlps) {
  const std::vector<double> xs = exp_args(100000);
  double worst = 0, worst_x = 0;
  for (double x : xs) {
    const double y = ovm::simd::exp_lanes(x);
    const ref::Big f = ref::exp(ref::Big(x));
    if (f.to_double() == kInf) {
      EXPECT_EQ(y, kInf) << "exp(" << rnd::show(x) << ")";
      continue;
    }
    const double err = ulp_error(y, f);
    if (err > worst) worst = err, worst_x = x;
  }
  std::printf("exp: largest error %.3f ulp at x = %a\n", worst, worst_x);
  EXPECT_LT(worst, 1.5) << "at x = " << rnd::show(worst_x);
}

TEST(SimdMath, LogIsWithinOneUlp) {
  const std::vector<double> xs = log_args(100000);
  double worst = 0, worst_x = 0;
  for (double x : xs) {
    const double err = ulp_error(ovm::simd::log_lanes(x), ref::log(ref::Big(x)));
    if (err > worst) worst = err, worst_x = x;
  }
  std::printf("log: largest error %.3f ulp at x = %a\n", worst, worst_x);
  EXPECT_LT(worst, 1.0) << "at x = " << rnd::show(worst_x);
}

TEST(SimdMath, SpecialValues) {
  using ovm::simd::exp_lanes;
  using ovm::simd::log_lanes;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(exp_lanes(0.0), 1.0);
  EXPECT_EQ(exp_lanes(-0.0), 1.0);
  EXPECT_EQ(exp_lanes(-kInf), 0.0);
  EXPECT_EQ(exp_lanes(-746.0), 0.0);
  EXPECT_EQ(exp_lanes(-745.0), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(exp_lanes(kInf), kInf);
  EXPECT_EQ(exp_lanes(710.0), kInf);
  EXPECT_TRUE(std::isfinite(exp_lanes(709.78)));
  EXPECT_TRUE(std::isnan(exp_lanes(nan)));
  EXPECT_EQ(log_lanes(1.0), 0.0);
  EXPECT_EQ(log_lanes(0.0), -kInf);
  EXPECT_EQ(log_lanes(-0.0), -kInf);
  EXPECT_TRUE(std::isnan(log_lanes(-1.0)));
  EXPECT_TRUE(std::isnan(log_lanes(-kInf)));
  EXPECT_EQ(log_lanes(kInf), kInf);
  EXPECT_TRUE(std::isnan(log_lanes(nan)));
  EXPECT_EQ(log_lanes(2.0), std::numbers::ln2);
}

// Every lane of a pair and of a packet equals the double version bit for bit, with fast-path
// and wide-path arguments (and NaN, infinities) mixed in the same pair and packet.
TEST(SimdMath, LanesGiveTheDoubleVersionsBits) {
  std::vector<double> xs = exp_args(20000);
  for (std::size_t i = 0; i < xs.size(); i += 97) xs[i] = (i % 3 == 0) ? kInf : -kInf;
  for (std::size_t i = 50; i < xs.size(); i += 101)
    xs[i] = std::numeric_limits<double>::quiet_NaN();
  const auto ep = on_pairs(xs, [](Pair a) { return ovm::simd::exp_lanes(a); });
  const auto ev = on_packets(xs, [](const Vec& a) { return ovm::simd::exp(a); });
  std::vector<double> ys = log_args(20000);
  for (std::size_t i = 0; i < ys.size(); i += 89) ys[i] = -ys[i];
  ys[7] = 0.0, ys[8] = kInf, ys[9] = std::numeric_limits<double>::quiet_NaN();
  const auto lp = on_pairs(ys, [](Pair a) { return ovm::simd::log_lanes(a); });
  const auto lv = on_packets(ys, [](const Vec& a) { return ovm::simd::log(a); });
  int mismatches = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double e = ovm::simd::exp_lanes(xs[i]);
    if (!same_bits(ep[i], e) || !same_bits(ev[i], e)) {
      if (++mismatches < 5) ADD_FAILURE() << "exp lane differs at x = " << rnd::show(xs[i]);
    }
  }
  for (std::size_t i = 0; i < ys.size(); ++i) {
    const double l = ovm::simd::log_lanes(ys[i]);
    if (!same_bits(lp[i], l) || !same_bits(lv[i], l)) {
      if (++mismatches < 10) ADD_FAILURE() << "log lane differs at x = " << rnd::show(ys[i]);
    }
  }
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
