// The rates tables of check-rare never print a failed or impossible number as a rate: a
// minimum-action path that misses the event says so, and one below the rigorous bracket is
// marked wrong; values of the cost to go near its cap count as capped.
#include <gtest/gtest.h>

#include "ovm/certificates/rare_barrier.hpp"

namespace {

TEST(RareTables, MinimumActionFailuresAreMarked) {
  ovm::ldp::ActionResult a;
  a.action = 4.2;
  EXPECT_EQ(ovm::md_minimum_action(a, 3.9), "4.2");
  EXPECT_NE(ovm::md_minimum_action(a, 5.0).find("below the rigorous bracket"), std::string::npos);
  a.action = 3.8e-36;
  a.violation = 1.6;
  EXPECT_NE(ovm::md_minimum_action(a, 3.1).find("did not reach the event"), std::string::npos);
}

TEST(RareTables, NearTheCapCountsAsCapped) {
  const double cap = ovm::ams::CostToGo::cap();
  EXPECT_TRUE(ovm::ams::CostToGo::at_cap(cap));
  EXPECT_TRUE(ovm::ams::CostToGo::at_cap(cap * (1 - 1e-6)));  // 39.99996, seen in close-call
  EXPECT_FALSE(ovm::ams::CostToGo::at_cap(0.99 * cap));
}

}  // namespace
