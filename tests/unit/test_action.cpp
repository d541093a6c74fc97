// The minimum-action method (action.hpp): its rate lies above the rigorous lower brackets of
// the small-noise bounds, below the action of its noise-free starting path bent to the target,
// and its path starts at (x0, y0) and reaches the event.
#include <gtest/gtest.h>

#include <cmath>

#include "event_config.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/action.hpp"
#include "ovm/simulation/sde.hpp"

namespace {

ovm::ams::Config config(ovm::ams::Event e, double r) {
  return ovm::test::default_event_config(e, r);
}

TEST(MinimumAction, AboveTheRigorousBracketsAndReachesTheEvent) {
  const ovm::ams::Config ce = config(ovm::ams::Event::exceedance, 0);
  const ovm::ldp::ActionResult e = ovm::ldp::minimum_action(ce, 100);
  // Derivation (a): the rate is at least 2 alpha (energy gap 1).
  EXPECT_GE(e.action, 2.0);
  EXPECT_LT(e.action, 20.0);
  EXPECT_NEAR(e.x.front(), 1.0, 1e-15);
  EXPECT_NEAR(e.y.front(), -1.0, 1e-15);
  EXPECT_LT(std::fabs(e.violation), 1e-2);  // the penalty holds H at h0 + 1 at the end
  // Derivation (b) at r = 0.1: (m - A_+ L)^2/(2L), m = U0 - (alpha r - beta/r) = 8.9.
  const ovm::ams::Config cn = config(ovm::ams::Event::near_collision, 0.1);
  const ovm::ldp::ActionResult n = ovm::ldp::minimum_action(cn, 100);
  const double A = std::tanh(2.0), m = -1.0 - (0.1 - 10.0);
  EXPECT_GE(n.action, (m - A * 2.5) * (m - A * 2.5) / 5.0);
  EXPECT_DOUBLE_EQ(n.x.back(), 0.1);
  // A nearer target is cheaper.
  const ovm::ldp::ActionResult n3 =
      ovm::ldp::minimum_action(config(ovm::ams::Event::near_collision, 0.3), 100);
  EXPECT_LT(n3.action, n.action);
  EXPECT_GT(n3.action, 0.0);
}

}  // namespace
