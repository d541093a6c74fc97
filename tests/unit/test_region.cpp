// E:digammaclaim: the branch and bound encloses sup digamma over the danger region.
#include <gtest/gtest.h>

#include <random>

#include "ovm/model/barrier_model.hpp"
#include "ovm/provers/prover.hpp"
#include "ovm/provers/region.hpp"

namespace {

// One branch and bound for the tests below (it takes about a second).
const ovm::Region2dMaximum& default_max() {
  static const ovm::Region2dMaximum m =
      ovm::certify_digamma_max(ovm::default_scenario().enclosure(), 20000);
  return m;
}

TEST(Region, DefaultScenarioDigammaIsNegativeAndTheSupIsEnclosed) {
  const auto pi = ovm::default_scenario().enclosure();
  const ovm::Region2dMaximum& m = default_max();
  EXPECT_LT(m.value.hi(), 0.0) << ovm::fmt_interval(m.value);
  // Floating-point samples of digamma over the region never exceed the proved bound.
  const auto p = ovm::midpoint(pi);
  const auto b = ovm::barrier_constants(p);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double best = -1e300;
  for (int i = 0; i < 200000; ++i) {
    const double y = -b.ybar + 2 * b.ybar * u(rng);
    const double x_hi = ovm::phi(p, b, y);
    const double x = b.phi_lower / 2 + (x_hi - b.phi_lower / 2) * u(rng);
    const double g = ovm::digamma(p, b, x, y);
    EXPECT_LE(g, m.value.hi() + 1e-12) << "x = " << x << ", y = " << y;
    best = std::max(best, g);
  }
  EXPECT_LE(best, m.value.hi());
  // The lower end is the value at a point of the region.
  const double at = ovm::digamma(p, b, m.argmax_x, m.argmax_y);
  EXPECT_NEAR(at, m.value.lo(), 1e-12);
  EXPECT_LE(m.argmax_x, ovm::phi(p, b, m.argmax_y));
  EXPECT_GE(m.argmax_x, b.phi_lower / 2);
}

TEST(Region, FalseBoundsAreNotProved) {
  const ovm::Region2dMaximum& m = default_max();
  // digamma at a point of the region is a lower bound of the sup: a bound below it is false.
  const auto p = ovm::midpoint(ovm::default_scenario().enclosure());
  const auto b = ovm::barrier_constants(p);
  const double at = ovm::digamma(p, b, m.argmax_x, m.argmax_y);
  EXPECT_EQ(ovm::verdict_le(m.value, ovm::Interval(-0.0047)), ovm::Verdict::refuted);
  EXPECT_NE(ovm::verdict_le(m.value, ovm::Interval(at - 1e-9)), ovm::Verdict::proved);
}

TEST(Region, CertificateHasTheClaimAndTheConstant) {
  const ovm::Certificate c = ovm::certify_region(ovm::default_scenario());
  ASSERT_EQ(c.claims.size(), 1u);
  EXPECT_EQ(c.claims[0].id, "E:digammaclaim");
  EXPECT_EQ(c.claims[0].verdict, ovm::Verdict::proved);
  ASSERT_NE(c.constant("digamma_max"), nullptr);
}

}  // namespace
