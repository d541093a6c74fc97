#include <gtest/gtest.h>

#include <cfenv>
#include <stdexcept>

#include "ovm/arithmetic/selftest.hpp"

TEST(SelfTest, PassesInRoundToNearestAndLeavesItSo) {
  EXPECT_NO_THROW(ovm::check_rounding());
  EXPECT_EQ(std::fegetround(), FE_TONEAREST);
}

TEST(SelfTest, RefusesAnotherRoundingMode) {
  std::fesetround(FE_UPWARD);
  EXPECT_THROW(ovm::check_rounding(), std::runtime_error);
  std::fesetround(FE_TONEAREST);
}
