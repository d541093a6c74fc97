// Confidence intervals for the empirical (stochastic) checks.
#pragma once

#include <cstdint>

namespace ovm {

struct BinomialInterval {
  double lo, hi;  // a confidence interval for the success probability
  double level;   // its confidence level, e.g. 0.95
};

// The exact (Clopper-Pearson) interval for `events` successes in `trials` trials: the
// alpha/2 and 1 - alpha/2 quantiles of Beta(k, n - k + 1) and Beta(k + 1, n - k), with
// lo = 0 when k = 0 and hi = 1 when k = n. Coverage is at least `level` for every p.
BinomialInterval clopper_pearson(std::uint64_t events, std::uint64_t trials, double level = 0.95);

// The exact (Garwood) interval for the rate of a Poisson process with `events` events in the
// time `exposure`: chi^2 quantiles alpha/2 of 2k and 1 - alpha/2 of 2k + 2 degrees of
// freedom, over 2 exposure (lo = 0 when k = 0). Coverage is at least `level` for every rate.
struct RateInterval {
  double lo, hi, level;
};
RateInterval poisson_rate(std::uint64_t events, double exposure, double level = 0.95);

}  // namespace ovm
