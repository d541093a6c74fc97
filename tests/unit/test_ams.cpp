// Adaptive multilevel splitting (ams.hpp): its intervals overlap brute-force Monte Carlo on the
// same scheme where both work, its results do not depend on the thread count, and bad
// configurations are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "ovm/io/scenario.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/ams.hpp"
#include "ovm/simulation/cost_to_go.hpp"
#include "ovm/simulation/sde.hpp"
#include "ovm/simulation/stats.hpp"

namespace {

ovm::Params<double> default_point() {
  return ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
}

ovm::ams::Config config(ovm::ams::Event e, double eps, double dt, double L) {
  ovm::ams::Config c;
  c.p = default_point();
  c.event = e;
  c.eps = eps;
  c.dt = dt;
  c.steps = ovm::sde::steps_for(L, dt);
  c.h_exceed = ovm::h0(c.p) + 1.0;
  c.r = 0.5;
  c.particles = 50;
  c.replicas = 24;
  c.seed = 7;
  return c;
}

// Brute force on the packet kernel of sde.hpp with the same step, threshold and bridge.
ovm::BinomialInterval brute_force(const ovm::ams::Config& a, std::uint64_t paths,
                                  std::uint64_t* events) {
  ovm::sde::Config c;
  c.p = a.p;
  c.eps = a.eps;
  c.dt = a.dt;
  c.steps = a.steps;
  c.seed = 11;
  c.levels = ovm::sde::default_levels(a.p);
  c.levels.x_near = a.r;
  const std::vector<ovm::sde::PathResult> res = ovm::sde::simulate(c, paths, 2);
  *events = 0;
  for (const ovm::sde::PathResult& r : res) {
    *events += a.event == ovm::ams::Event::exceedance ? r.n_H >= 1 : r.n_r >= 1;
  }
  return ovm::clopper_pearson(*events, paths);
}

// The configuration with the cost to go of its event as the reaction coordinate.
ovm::ams::Config with_cost_to_go(ovm::ams::Config c) {
  c.cost_to_go = std::make_shared<const ovm::ams::CostToGo>(c, 2);
  return c;
}

void expect_overlap(ovm::ams::Event e, double eps, bool cost_to_go = false) {
  const ovm::ams::Config c =
      cost_to_go ? with_cost_to_go(config(e, eps, 2e-3, 2.5)) : config(e, eps, 2e-3, 2.5);
  const ovm::ams::Estimate a = ovm::ams::estimate(c, 2);
  std::uint64_t events = 0;
  const ovm::BinomialInterval b = brute_force(c, 60000, &events);
  SCOPED_TRACE(ovm::ams::event_name(e) + " eps " + std::to_string(eps));
  ASSERT_GT(events, 30u);  // brute force sees the event: the comparison means something
  EXPECT_GT(a.mean, 0.0);
  EXPECT_LE(a.lo, b.hi) << "AMS [" << a.lo << ", " << a.hi << "], MC [" << b.lo << ", " << b.hi
                        << "]";
  EXPECT_LE(b.lo, a.hi) << "AMS [" << a.lo << ", " << a.hi << "], MC [" << b.lo << ", " << b.hi
                        << "]";
  // And the AMS interval is informative, not [0, huge].
  EXPECT_LT(a.rel_halfwidth, 0.75);
}

TEST(Ams, OverlapsBruteForceForExceedance) {
  expect_overlap(ovm::ams::Event::exceedance, 0.8);
  expect_overlap(ovm::ams::Event::exceedance, 0.7);
}

TEST(Ams, OverlapsBruteForceForNearCollision) {
  expect_overlap(ovm::ams::Event::near_collision, 0.7);
  expect_overlap(ovm::ams::Event::near_collision, 0.6);
}

// The cost-to-go coordinate changes where particles split, never the mean: brute force agrees.
TEST(Ams, OverlapsBruteForceWithTheCostToGoCoordinate) {
  expect_overlap(ovm::ams::Event::exceedance, 0.7, true);
  expect_overlap(ovm::ams::Event::near_collision, 0.6, true);
}

// At eps = 0.4 (P near 3e-11) the energy coordinate H + kappa t gave replica estimates with
// one replica carrying a large share of the sum; the cost to go gives an interval of 20-40%
// from 24 replicas of 50 particles, no replica above a quarter of the sum.
TEST(Ams, CostToGoCoordinateHasNoHeavyTailAtSmallNoise) {
  ovm::ams::Config c = with_cost_to_go(config(ovm::ams::Event::exceedance, 0.4, 2e-3, 2.5));
  const ovm::ams::Estimate a = ovm::ams::estimate(c, 2);
  EXPECT_GT(a.mean, 1e-12);
  EXPECT_LT(a.mean, 1e-9);
  EXPECT_LT(a.largest_share, 0.25);
  EXPECT_LT(a.rel_halfwidth, 0.5);
}

void expect_same_for_one_and_two_threads(bool cost_to_go) {
  ovm::ams::Config c = config(ovm::ams::Event::exceedance, 0.5, 2e-3, 1.0);
  if (cost_to_go) c = with_cost_to_go(c);
  c.replicas = 6;
  c.particles = 20;
  const ovm::ams::Estimate one = ovm::ams::estimate(c, 1), two = ovm::ams::estimate(c, 2);
  ASSERT_EQ(one.replicas.size(), two.replicas.size());
  for (std::size_t i = 0; i < one.replicas.size(); ++i) {
    EXPECT_EQ(one.replicas[i].estimate, two.replicas[i].estimate);
    EXPECT_EQ(one.replicas[i].iterations, two.replicas[i].iterations);
    EXPECT_EQ(one.replicas[i].path_steps, two.replicas[i].path_steps);
  }
  EXPECT_EQ(one.mean, two.mean);
  EXPECT_EQ(one.lo, two.lo);
  EXPECT_EQ(one.hi, two.hi);
  // A replica is a pure function of (config, index); another seed gives other numbers.
  EXPECT_EQ(ovm::ams::run_replica(c, 3).estimate, one.replicas[3].estimate);
  c.seed = 8;
  EXPECT_NE(ovm::ams::run_replica(c, 3).estimate, one.replicas[3].estimate);
}

TEST(Ams, BitIdenticalForOneAndTwoThreads) {
  for (bool cost_to_go : {false, true}) {
    SCOPED_TRACE(cost_to_go ? "cost to go" : "simple coordinate");
    expect_same_for_one_and_two_threads(cost_to_go);
  }
}

// The AMS step (one lane at a time, simd_scalar.hpp) gives a path the bits the packet kernel
// gives it on the same stream: no C library tanh or exp in either, and the same operations.
TEST(Ams, StepHasTheBitsOfThePacketKernel) {
  for (double eps : {0.5, 1.5}) {
    ovm::ams::Config a = config(ovm::ams::Event::near_collision, eps, 1e-3, 2.0);
    a.r = 1e-3;  // not reached: the whole horizon is compared
    ovm::sde::Config c;
    c.p = a.p;
    c.eps = a.eps;
    c.dt = a.dt;
    c.steps = a.steps;
    c.seed = a.seed;
    c.levels = ovm::sde::default_levels(a.p);
    for (std::uint64_t branch : {0, 5}) {
      const std::uint64_t id = ovm::ams::segment_id(3, branch);
      const std::vector<ovm::ams::GridPoint> s = ovm::ams::segment_path(a, id);
      const std::vector<ovm::sde::Trajectory> t = ovm::sde::trajectories(c, id, 1);
      ASSERT_EQ(s.size(), t[0].x.size());
      for (std::size_t n = 0; n < s.size(); ++n) {
        ASSERT_EQ(s[n].x, t[0].x[n]) << "step " << n;
        ASSERT_EQ(s[n].y, t[0].y[n]) << "step " << n;
      }
    }
  }
}

// A replica stopped at the iteration cap has no estimate: the result says so (a lower estimate,
// hi = inf), instead of counting it as 0 inside an interval that looks informative.
TEST(Ams, CappedReplicasGiveOnlyALowerEstimate) {
  ovm::ams::Config c = config(ovm::ams::Event::near_collision, 0.5, 2e-3, 1.0);
  c.replicas = 4;
  c.particles = 10;
  const ovm::ams::Estimate full = ovm::ams::estimate(c, 2);
  EXPECT_EQ(full.capped, 0u);
  EXPECT_FALSE(full.lower_only);
  EXPECT_TRUE(std::isfinite(full.hi));
  EXPECT_GT(full.largest_share, 0.0);
  EXPECT_LE(full.largest_share, 1.0);
  std::uint64_t most = 0;
  for (const ovm::ams::Replica& r : full.replicas) most = std::max(most, r.iterations);
  ASSERT_GT(most, 2u);
  c.max_iterations = most - 1;  // at least the longest replica is cut
  const ovm::ams::Estimate cut = ovm::ams::estimate(c, 2);
  EXPECT_GE(cut.capped, 1u);
  EXPECT_TRUE(cut.lower_only);
  EXPECT_EQ(cut.hi, INFINITY);
  EXPECT_EQ(cut.rel_halfwidth, INFINITY);
  EXPECT_LE(cut.mean, full.mean);
}

// A cost to go built for another event, threshold or horizon is refused, not used.
TEST(Ams, RefusesACostToGoOfAnotherEvent) {
  const ovm::ams::Config c =
      with_cost_to_go(config(ovm::ams::Event::near_collision, 0.5, 2e-3, 1.0));
  EXPECT_NO_THROW(ovm::ams::validate(c));
  for (int k = 0; k < 4; ++k) {
    ovm::ams::Config d = c;
    if (k == 0) d.r = 0.4;
    if (k == 1) d.steps *= 2;
    if (k == 2) d.event = ovm::ams::Event::exceedance;
    if (k == 3) d.p.beta = 2.0;
    EXPECT_THROW(ovm::ams::validate(d), ovm::BadInput) << k;
  }
}

// With no noise to speak of every particle follows the same path: all tie, all are killed at
// once, every replica is extinct. The mean 0 is the unbiased estimate, but there is no
// interval: hi is +inf, never the [0, 0] the replicas' spread would give.
TEST(Ams, EveryReplicaExtinctGivesNoInterval) {
  ovm::ams::Config c = config(ovm::ams::Event::exceedance, 1e-300, 2e-3, 1.0);
  c.replicas = 3;
  const ovm::ams::Estimate a = ovm::ams::estimate(c, 2);
  ASSERT_TRUE(a.all_extinct);
  EXPECT_EQ(a.mean, 0.0);
  EXPECT_EQ(a.hi, INFINITY);
  EXPECT_EQ(a.rel_halfwidth, INFINITY);
  const ovm::ams::Estimate b =
      ovm::ams::estimate(config(ovm::ams::Event::exceedance, 0.8, 2e-3, 1.0), 2);
  EXPECT_FALSE(b.all_extinct);
  EXPECT_TRUE(std::isfinite(b.hi));
}

TEST(Ams, RefusesBadConfigurations) {
  const ovm::ams::Config good = config(ovm::ams::Event::near_collision, 0.5, 1e-3, 1.0);
  EXPECT_NO_THROW(ovm::ams::validate(good));
  auto bad = [&](auto change) {
    ovm::ams::Config c = good;
    change(c);
    EXPECT_THROW(ovm::ams::validate(c), ovm::BadInput);
  };
  bad([](ovm::ams::Config& c) { c.eps = 0; });
  bad([](ovm::ams::Config& c) { c.eps = NAN; });
  bad([](ovm::ams::Config& c) { c.dt = -1; });
  bad([](ovm::ams::Config& c) { c.particles = 1; });
  bad([](ovm::ams::Config& c) { c.replicas = 1; });
  bad([](ovm::ams::Config& c) { c.r = 0; });
  bad([](ovm::ams::Config& c) { c.r = 1.0; });  // x0 = 1
  EXPECT_THROW(ovm::ams::parse_event("collision"), ovm::BadInput);
}

}  // namespace
