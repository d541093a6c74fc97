// check-rare's quasi-potential section (rare_barrier.hpp) on the default scenario, for X < x0/2:
// the exit-time study runs at decreasing eps, its mean times grow with 1/eps^2, each Garwood
// interval holds its estimate, eps^2 log E tau is within a factor 2 of W, AMS from the
// equilibrium agrees with brute force and approaches -W, and the section's Markdown and JSON
// carry the rows.
#include <gtest/gtest.h>

#include <cmath>

#include "ovm/certificates/rare_barrier.hpp"
#include "ovm/model/model.hpp"

namespace {

TEST(RareBarrier, ExitTimesGrowLikeExpOfWOverEpsSquared) {
  const ovm::Params<double> p = ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  const std::vector<ovm::BarrierRow> rows =
      ovm::rare_barriers(p, {{ovm::ams::Event::near_collision, 0.5, "x0/2"}}, {0.0}, 17, 2, false);
  ASSERT_EQ(rows.size(), 1u);
  const ovm::BarrierRow& b = rows[0];
  EXPECT_GT(b.dp.W, 3.0);
  EXPECT_LT(b.dp.W, 1.02 * b.mam.action);
  ASSERT_EQ(b.exit_times.size(), 4u);
  double last_eps = INFINITY, last_mean = 0;
  for (const ovm::ExitTimeRow& e : b.exit_times) {
    SCOPED_TRACE("eps " + std::to_string(e.eps));
    EXPECT_LT(e.eps, last_eps);
    ASSERT_GT(e.events, 20u);
    EXPECT_GT(e.mean, last_mean);
    EXPECT_LE(e.lo, e.mean);
    EXPECT_GE(e.hi, e.mean);
    const double rate = e.eps * e.eps * std::log(e.mean);
    EXPECT_GT(rate, 0.5 * b.dp.W);
    EXPECT_LT(rate, 2.0 * b.dp.W);
    last_eps = e.eps;
    last_mean = e.mean;
  }
  // AMS from the equilibrium: P(tau < 20) falls as eps does, its eps^2 log P rises toward -W
  // (never below it by more than the grid's few percent), and at the brute-force level its
  // interval meets the exit-time paths' fraction.
  ASSERT_EQ(b.ams_rows.size(), 3u);
  ASSERT_TRUE(b.ams_rows[0].mc);
  EXPECT_LE(b.ams_rows[0].a.lo, b.ams_rows[0].mc_hi);
  EXPECT_LE(b.ams_rows[0].mc_lo, b.ams_rows[0].a.hi);
  double last_p = 1;
  for (const ovm::EquilibriumAmsRow& a : b.ams_rows) {
    EXPECT_LT(a.a.mean, last_p);
    EXPECT_GT(a.a.mean, 0.0);
    EXPECT_GT(a.eps * a.eps * std::log(a.a.mean), -1.05 * b.dp.W);
    EXPECT_LT(a.a.rel_halfwidth, 0.5);
    last_p = a.a.mean;
  }
  // An equilibrium inside the event's set has no barrier: a row that says so, and nothing run.
  const std::vector<ovm::BarrierRow> inside =
      ovm::rare_barriers(p, {{ovm::ams::Event::near_collision, 3.0, "3"}}, {0.0}, 17, 2, false);
  ASSERT_EQ(inside.size(), 1u);
  EXPECT_TRUE(inside[0].skipped);
  EXPECT_TRUE(inside[0].exit_times.empty());
  EXPECT_NE(ovm::barriers_markdown(inside).find("the equilibrium is in the event's set"),
            std::string::npos);
  const std::string md = ovm::barriers_markdown(rows);
  EXPECT_NE(md.find("Quasi-potential barrier"), std::string::npos);
  EXPECT_EQ(ovm::barriers_json(rows).size(), 1u);
}

}  // namespace
