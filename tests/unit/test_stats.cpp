// Clopper-Pearson intervals: closed forms at the ends, a tabulated value, and exact coverage.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ovm/simulation/stats.hpp"

namespace {

TEST(ClopperPearson, ZeroAndAllEventsHaveClosedForms) {
  // k = 0: hi = 1 - (alpha/2)^(1/n); k = n: lo = (alpha/2)^(1/n).
  for (unsigned n : {1u, 10u, 1000u}) {
    const ovm::BinomialInterval zero = ovm::clopper_pearson(0, n, 0.95);
    EXPECT_EQ(zero.lo, 0.0);
    EXPECT_NEAR(zero.hi, 1.0 - std::pow(0.025, 1.0 / n), 1e-12);
    const ovm::BinomialInterval all = ovm::clopper_pearson(n, n, 0.95);
    EXPECT_EQ(all.hi, 1.0);
    EXPECT_NEAR(all.lo, std::pow(0.025, 1.0 / n), 1e-12);
  }
}

TEST(ClopperPearson, TabulatedValue) {
  // 5 of 10 at 95%: [0.187086, 0.812914] (standard tables).
  const ovm::BinomialInterval ci = ovm::clopper_pearson(5, 10, 0.95);
  EXPECT_NEAR(ci.lo, 0.187086, 1e-6);
  EXPECT_NEAR(ci.hi, 0.812914, 1e-6);
  EXPECT_EQ(ci.level, 0.95);
}

// The exact coverage P_p(lo <= p <= hi) over Binomial(n, p) is at least the level.
TEST(ClopperPearson, CoverageIsAtLeastTheLevel) {
  const unsigned n = 60;
  for (double p : {0.01, 0.05, 0.3, 0.5, 0.93}) {
    double coverage = 0;
    for (unsigned k = 0; k <= n; ++k) {
      const ovm::BinomialInterval ci = ovm::clopper_pearson(k, n, 0.9);
      if (ci.lo <= p && p <= ci.hi) {
        coverage += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) -
                             std::lgamma(n - k + 1.0) + k * std::log(p) + (n - k) * std::log1p(-p));
      }
    }
    EXPECT_GE(coverage, 0.9) << "p = " << p;
  }
}

TEST(ClopperPearson, RejectsImpossibleCounts) {
  EXPECT_THROW(ovm::clopper_pearson(3, 2), std::invalid_argument);
  EXPECT_THROW(ovm::clopper_pearson(0, 0), std::invalid_argument);
  EXPECT_THROW(ovm::clopper_pearson(1, 2, 1.0), std::invalid_argument);
}

// Garwood's interval: k = 0 gives [0, -log(alpha/2)/T]; 10 events in T = 1 at 95% give
// [4.795389, 18.390356] (standard tables); the exact coverage over Poisson(lambda T) is at least
// the level.
TEST(PoissonRate, KnownValuesAndCoverage) {
  const ovm::RateInterval zero = ovm::poisson_rate(0, 2.0, 0.95);
  EXPECT_EQ(zero.lo, 0.0);
  EXPECT_NEAR(zero.hi, -std::log(0.025) / 2.0, 1e-12);
  const ovm::RateInterval ten = ovm::poisson_rate(10, 1.0, 0.95);
  EXPECT_NEAR(ten.lo, 4.795389, 1e-6);
  EXPECT_NEAR(ten.hi, 18.390356, 1e-6);
  for (double mean : {0.5, 3.0, 12.0, 40.0}) {
    double coverage = 0;
    for (unsigned k = 0; k < 200; ++k) {
      const ovm::RateInterval ci = ovm::poisson_rate(k, 1.0, 0.9);
      if (ci.lo <= mean && mean <= ci.hi) {
        coverage += std::exp(k * std::log(mean) - mean - std::lgamma(k + 1.0));
      }
    }
    EXPECT_GE(coverage, 0.9) << "mean = " << mean;
  }
  EXPECT_THROW(ovm::poisson_rate(1, 0.0), std::invalid_argument);
}

}  // namespace
