// The cost to go of the rare events (cost_to_go.hpp), the AMS reaction coordinate: zero on the
// event's set and nowhere negative, nondecreasing in t (less time left never costs less), the
// same for any thread count, and its V(0, x0, y0) between the rigorous lower brackets of the rate
// and the action of the minimum-action path (action.hpp), an independent method.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "event_config.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/action.hpp"
#include "ovm/simulation/cost_to_go.hpp"
#include "ovm/simulation/sde.hpp"

namespace {

ovm::ams::Config config(ovm::ams::Event e, double r) {
  return ovm::test::default_event_config(e, r);
}

bool in_event(const ovm::ams::Config& c, double x, double y) {
  return c.event == ovm::ams::Event::exceedance ? ovm::H(c.p, x, y) > c.h_exceed : x < c.r;
}

TEST(CostToGo, ZeroOnTheEventNonnegativeAndNondecreasingInTime) {
  const ovm::ams::CostToGoGrid g{41, 41, 30};
  for (const auto& c :
       {config(ovm::ams::Event::exceedance, 0), config(ovm::ams::Event::near_collision, 0.3)}) {
    const ovm::ams::CostToGo v(c, 2, g);
    const double D = 2.5 / g.levels;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> ux(0.5 * v.x_lo(), 1.1 * v.x_hi()),
        uy(-1.1 * v.y_hi(), 1.1 * v.y_hi());
    int inside = 0;
    for (int n = 0; n < 4000; ++n) {
      const double x = ux(rng), y = uy(rng);
      if (in_event(c, x, y)) {
        // Nodes in the event's set hold 0, and beyond the grid's y range every node of the
        // edge is in the set away from x_inf (H = y_hi^2/2 + P > h0 + 1 there).
        EXPECT_GE(v.value(1.0, x, y), 0.0);
        if (c.event == ovm::ams::Event::exceedance && std::fabs(y) > v.y_hi() &&
            std::fabs(x - ovm::x_inf(c.p)) > 0.5) {
          EXPECT_EQ(v.value(1.0, x, y), 0.0) << x << ", " << y;
        }
        continue;
      }
      ++inside;
      double last = 0;
      for (int k = 0; k < g.levels; ++k) {
        const double now = v.value(k * D, x, y);
        EXPECT_GE(now, 0.0);
        if (k > 0) {
          EXPECT_LE(last, now + 1e-12) << "level " << k << " at " << x << ", " << y;
        }
        last = now;
      }
    }
    EXPECT_GT(inside, 1000);
  }
}

TEST(CostToGo, SameBitsForOneAndTwoThreads) {
  const ovm::ams::CostToGoGrid g{31, 29, 20};
  const auto c = config(ovm::ams::Event::exceedance, 0);
  const ovm::ams::CostToGo one(c, 1, g), two(c, 2, g);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> ux(one.x_lo(), one.x_hi()), uy(-1, 1), ut(0, 2.5);
  for (int n = 0; n < 1000; ++n) {
    const double t = ut(rng), x = ux(rng), y = uy(rng);
    EXPECT_EQ(one.value(t, x, y), two.value(t, x, y));
  }
}

// The rate I_L lies above the rigorous brackets (derivations (a) and (b) of check-rare: 2 alpha
// for exceedance, (m - A_+ L)^2/(2L) for X < r) and at or below the action of any path that
// reaches the event, the minimum-action path's included; where that path is near optimal (the
// first two cases) V(0) is within 20% of its action (the grid makes V(0) low, by 2-5% between
// grids; the minimum-action method scans only four hitting times, which makes its action high:
// 1.315 against about 1.15 for r = 0.5).
TEST(CostToGo, RateLiesBetweenTheBracketsAndTheMinimumAction) {
  struct Case {
    ovm::ams::Event e;
    double r, lower;
    bool near_optimal;
  };
  const double A = std::tanh(2.0), m = -1.0 - (0.1 - 10.0);
  for (const Case& k :
       {Case{ovm::ams::Event::exceedance, 0, 2.0, true},
        Case{ovm::ams::Event::near_collision, 0.5, 0.0, true},
        Case{ovm::ams::Event::near_collision, 0.1, (m - A * 2.5) * (m - A * 2.5) / 5.0, false}}) {
    const auto c = config(k.e, k.r);
    const double V0 = ovm::ams::CostToGo(c, 2).at_start();
    const double I = ovm::ldp::minimum_action(c).action;
    SCOPED_TRACE(ovm::ams::event_name(k.e) + " r = " + std::to_string(k.r));
    EXPECT_GE(V0, k.lower);
    EXPECT_LE(V0, 1.02 * I);
    if (k.near_optimal) {
      EXPECT_GE(V0, 0.8 * I);
    }
  }
}

// The barrier from the equilibrium: above the rigorous bracket 2 alpha (h0 + 1) for exceedance
// (derivation (a) from energy 0), and for X < 0.5 within 5% below the action of the
// minimum-action path from the equilibrium (an independent upper estimate); converged to 1%
// over the last quarter of its horizon.
TEST(QuasiPotential, AboveTheBracketAndBesideTheMinimumAction) {
  const ovm::ams::CostToGoGrid g{81, 81, 100};
  const auto ce = config(ovm::ams::Event::exceedance, 0);
  const ovm::ams::QuasiPotential we = ovm::ams::quasi_potential(ce, 2, 20, 0.1, g);
  EXPECT_GE(we.W, 2.0 * (ovm::h0(ce.p) + 1.0));
  EXPECT_LT(we.W, 5.0);
  EXPECT_GE(we.tail_change, 0.0);
  EXPECT_LT(we.tail_change, 0.01 * we.W);
  auto cn = config(ovm::ams::Event::near_collision, 0.5);
  const ovm::ams::QuasiPotential wn = ovm::ams::quasi_potential(cn, 2, 20, 0.1, g);
  cn.p.x0 = ovm::x_inf(cn.p);
  cn.p.y0 = 0;
  cn.dt = 1e-3;
  cn.steps = ovm::sde::steps_for(20, cn.dt);
  const double I = ovm::ldp::minimum_action(cn, 300).action;
  EXPECT_LE(wn.W, 1.02 * I);
  EXPECT_GE(wn.W, 0.95 * I);
  EXPECT_LT(wn.tail_change, 0.01 * wn.W);
}

// The most likely path from the equilibrium with the horizon 20 of check-rare's runs from there:
// it starts at (x_inf, 0), stays off the event until its last point, and reaches X < 0.5
// within the horizon.
TEST(CostToGo, OptimalPathFromTheEquilibriumReachesTheEvent) {
  auto c = config(ovm::ams::Event::near_collision, 0.5);
  c.p.x0 = ovm::x_inf(c.p);
  c.p.y0 = 0;
  c.dt = 2e-3;
  c.steps = ovm::sde::steps_for(20, c.dt);
  const ovm::ams::CostToGo v(c, 2, {81, 81, 100});
  const ovm::ams::CostToGo::Path path = v.optimal_path(c.p.x0, c.p.y0);
  ASSERT_TRUE(path.reached);
  EXPECT_EQ(path.x.front(), c.p.x0);
  EXPECT_LT(path.x.back(), 0.5);
  EXPECT_LE(path.t.back(), 20.0 + 1e-9);
  for (std::size_t k = 0; k + 1 < path.x.size(); ++k) EXPECT_GE(path.x[k], 0.5);
}

}  // namespace
