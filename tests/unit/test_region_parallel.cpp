// The region prover: its result does not depend on the number of threads, and at the edges of
// the range its enclosure of sup digamma holds against floating-point samples of the region
// and is attained at its lower end.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "ovm/model/barrier_model.hpp"
#include "ovm/provers/prover.hpp"
#include "ovm/provers/region.hpp"

namespace {

ovm::Params<ovm::Interval> enclosure(const std::string& name) {
  const std::filesystem::path path =
      std::filesystem::path(OVM_SOURCE_DIR) / "scenarios" / (name + ".json");
  return ovm::load_scenario(path).enclosure();
}

class RegionScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(RegionScenario, ThreadCountDoesNotChangeTheResult) {
  const auto p = enclosure(GetParam());
  const ovm::Region2dMaximum one = ovm::certify_digamma_max(p, 30000, 1);
  for (int threads : {2, 3, 8}) {
    const ovm::Region2dMaximum m = ovm::certify_digamma_max(p, 30000, threads);
    EXPECT_EQ(m.value.lo(), one.value.lo()) << threads;
    EXPECT_EQ(m.value.hi(), one.value.hi()) << threads;
    EXPECT_EQ(m.boxes, one.boxes) << threads;
    EXPECT_EQ(m.argmax_x, one.argmax_x) << threads;
    EXPECT_EQ(m.argmax_y, one.argmax_y) << threads;
    EXPECT_EQ(m.worst_x_lo, one.worst_x_lo) << threads;
    EXPECT_EQ(m.worst_y_hi, one.worst_y_hi) << threads;
    EXPECT_EQ(m.converged, one.converged) << threads;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, RegionScenario,
                         ::testing::Values("default", "edge-v0-low", "box-near-default"));

class RegionEdge : public ::testing::TestWithParam<std::string> {};

// Points where double evaluation is accurate (no cancellation in x_dagger): samples of
// digamma over the region never exceed the proved bound; the lower end is attained; a bound
// below it is refuted, and a false bound just below the value at the argmax is not proved.
TEST_P(RegionEdge, SupIsEnclosedAndAttained) {
  const auto pi = enclosure(GetParam());
  const ovm::Region2dMaximum m = ovm::certify_digamma_max(pi, 30000, 2);
  ASSERT_TRUE(m.converged);
  ASSERT_LT(m.value.hi(), 0.0);
  const auto p = ovm::midpoint(pi);
  const auto b = ovm::barrier_constants(p);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double slack = 1e-9 * std::fabs(m.value.hi());
  for (int i = 0; i < 100000; ++i) {
    // Half the samples in the transition, where the sup lies.
    const double y = i % 2 == 0 ? b.varpi * u(rng) : -b.ybar + 2 * b.ybar * u(rng);
    const double x_hi = ovm::phi(p, b, y);
    const double x = b.phi_lower / 2 + (x_hi - b.phi_lower / 2) * u(rng);
    ASSERT_LE(ovm::digamma(p, b, x, y), m.value.hi() + slack) << "x = " << x << ", y = " << y;
  }
  const double at = ovm::digamma(p, b, m.argmax_x, m.argmax_y);
  EXPECT_NEAR(at, m.value.lo(), 1e-9 * std::fabs(at));
  EXPECT_GE(m.argmax_x, b.phi_lower / 2);
  const double below = m.value.lo() - 1e-6 * std::fabs(m.value.lo());
  EXPECT_EQ(ovm::verdict_le(m.value, ovm::Interval(below)), ovm::Verdict::refuted);
  // The sup is at least digamma at the argmax: a bound a little below that is false.
  EXPECT_NE(ovm::verdict_le(m.value, ovm::Interval(at - 1e-7 * std::fabs(at))),
            ovm::Verdict::proved);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, RegionEdge,
                         ::testing::Values("default", "edge-v0-high", "edge-alpha-low",
                                           "edge-beta-high", "edge-y0-low"));

}  // namespace
