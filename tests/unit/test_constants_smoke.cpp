#include <gtest/gtest.h>

#include "mpfr_ref.hpp"
#include "ovm/constants.hpp"

TEST(ConstantsSmoke, DefaultScenarioAllProved) {
  const ovm::Certificate c = ovm::certify_constants(ovm::default_scenario());
  for (const auto& cl : c.claims) EXPECT_EQ(ovm::to_string(cl.verdict), "proved") << cl.id;
}
