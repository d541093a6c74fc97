#include "ovm/arithmetic/selftest.hpp"

#include <cfenv>
#include <stdexcept>

#include "ovm/arithmetic/interval.hpp"

namespace ovm {

namespace {
// The hardware's directed quotient a/b, computed in the given mode (then nearest again).
double hardware_quotient(double a, double b, int mode) {
  std::fesetround(mode);
  volatile double q = a / b;
  std::fesetround(FE_TONEAREST);
  return q;
}
}  // namespace

void check_rounding() {
  if (std::fegetround() != FE_TONEAREST) {
    throw std::runtime_error(
        "self-test: the rounding mode is not round-to-nearest, which the outward rounding of "
        "ovmcert's intervals assumes");
  }
  volatile double one = 1.0;
  volatile double three = 3.0;
  const Interval third = Interval(one) / Interval(three);
  const Interval two_ = sqrt(Interval(2.0));
  const Interval tenth = Interval::from_decimal("0.1");
  const Interval e = exp(Interval(one));
  bool ok = third.lo() < third.hi() && two_.lo() < two_.hi() && tenth.lo() < tenth.hi() &&
            tenth.contains(0.1) && e.lo() < e.hi() && e.contains(2.718281828459045);
  // The error-free bounds must agree with the hardware's own directed rounding.
  ok = ok && third.lo() == hardware_quotient(one, three, FE_DOWNWARD) &&
       third.hi() == hardware_quotient(one, three, FE_UPWARD);
  if (!ok) throw std::runtime_error("self-test: directed rounding does not work on this build");
  if (std::fegetround() != FE_TONEAREST) {
    throw std::runtime_error("self-test: the rounding mode was not restored");
  }
}

}  // namespace ovm
