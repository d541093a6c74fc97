// Test main: the floating-point environment is checked before any test runs.
#include <gtest/gtest.h>

#include "ovm/arithmetic/selftest.hpp"

int main(int argc, char** argv) {
  ovm::check_rounding();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
