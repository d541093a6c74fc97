#include "ovm/simulation/stats.hpp"

#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <cmath>
#include <stdexcept>

namespace ovm {

BinomialInterval clopper_pearson(std::uint64_t events, std::uint64_t trials, double level) {
  if (trials == 0 || events > trials || !(level > 0.0 && level < 1.0)) {
    throw std::invalid_argument(
        "clopper_pearson: need 0 <= events <= trials, trials > 0, level in (0, 1)");
  }
  const double tail = (1.0 - level) / 2.0;
  const double k = static_cast<double>(events);
  const double n = static_cast<double>(trials);
  BinomialInterval ci{0.0, 1.0, level};
  if (events > 0) ci.lo = boost::math::ibeta_inv(k, n - k + 1.0, tail);
  if (events < trials) ci.hi = boost::math::ibeta_inv(k + 1.0, n - k, 1.0 - tail);
  return ci;
}

// chi^2_q(2k)/2 is the q quantile of Gamma(k, 1): gamma_p_inv(k, q).
RateInterval poisson_rate(std::uint64_t events, double exposure, double level) {
  if (!(exposure > 0) || !std::isfinite(exposure) || !(level > 0.0 && level < 1.0)) {
    throw std::invalid_argument("poisson_rate: need exposure > 0 finite, level in (0, 1)");
  }
  const double tail = (1.0 - level) / 2.0;
  const double k = static_cast<double>(events);
  RateInterval ci{0.0, 0.0, level};
  if (events > 0) ci.lo = boost::math::gamma_p_inv(k, tail) / exposure;
  ci.hi = boost::math::gamma_p_inv(k + 1.0, 1.0 - tail) / exposure;
  return ci;
}

}  // namespace ovm
