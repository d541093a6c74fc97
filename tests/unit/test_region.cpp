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

// The bound without search (structural_digamma_max) against the search and against digamma
// sampled in double over the region, at random parameters of issue 9's box: never below either
// (a wrong sign or factor in one of its three margins would put it below the sup), within 15%
// of the search's sup, and below 0 for the whole box at once.
TEST(Region, StructuralBoundHoldsAtEveryPointAndForTheWholeBox) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo[6] = {0.5, 0.5, 0.5, 0.5, 0.5, -2}, hi[6] = {2, 2, 2, 1.5, 2, 0};
  for (int k = 0; k < 12; ++k) {
    double v[6];
    for (int i = 0; i < 6; ++i) v[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
    const auto pi = ovm::make_params(ovm::Interval(v[0]), ovm::Interval(v[1]), ovm::Interval(v[2]),
                                     ovm::Interval(v[3]), ovm::Interval(v[4]), ovm::Interval(v[5]));
    const ovm::Region2dMaximum s = ovm::structural_digamma_max(pi);
    const ovm::Region2dMaximum m = ovm::certify_digamma_max(pi, 3000, 1);
    EXPECT_LT(s.value.hi(), 0.0);
    EXPECT_GE(s.value.hi(), m.value.lo()) << k;
    EXPECT_LE(s.value.hi(), 0.85 * m.value.hi()) << k;
    const auto p = ovm::midpoint(pi);
    const auto b = ovm::barrier_constants(p);
    for (int i = 0; i < 20000; ++i) {
      const double y = -b.ybar + 2 * b.ybar * u(rng);
      const double x = b.phi_lower / 2 + (ovm::phi(p, b, y) - b.phi_lower / 2) * u(rng);
      EXPECT_LE(ovm::digamma(p, b, x, y), s.value.hi()) << "x = " << x << ", y = " << y;
    }
  }
  const auto box =
      ovm::make_params(ovm::Interval(0.5, 2), ovm::Interval(0.5, 2), ovm::Interval(0.5, 2),
                       ovm::Interval(0.5, 1.5), ovm::Interval(0.5, 2), ovm::Interval(-2, 0));
  EXPECT_LT(ovm::structural_digamma_max(box).value.hi(), 0.0);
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
