#include "ovm/selftest.hpp"

#include <cfenv>
#include <stdexcept>

#include "ovm/interval.hpp"

namespace ovm {

void check_rounding() {
  if (std::fegetround() != FE_TONEAREST) {
    throw std::runtime_error("self-test: rounding mode is not round-to-nearest at start-up");
  }
  volatile double one = 1.0;
  volatile double three = 3.0;
  const Interval third = Interval(one) / Interval(three);
  const Interval two_ = sqrt(Interval(2.0));
  const Interval tenth = Interval::from_decimal("0.1");
  const Interval e = exp(Interval(one));
  bool ok = third.lo() < third.hi() && third.lo() * 3 <= 1.0 && two_.lo() < two_.hi() &&
            tenth.lo() < tenth.hi() && tenth.contains(0.1) && e.lo() < 2.718281828459045 + 1e-15 &&
            e.hi() > 2.718281828459045 - 1e-15 && e.lo() < e.hi();
  // The lower bound of 1/3 times 3 must be below 1 when computed upward as well.
  std::fesetround(FE_UPWARD);
  const double up = third.lo() * three;
  std::fesetround(FE_TONEAREST);
  ok = ok && up <= 1.0;
  if (!ok) throw std::runtime_error("self-test: directed rounding does not work on this build");
  if (std::fegetround() != FE_TONEAREST) {
    throw std::runtime_error("self-test: an interval operation did not restore the rounding mode");
  }
}

}  // namespace ovm
