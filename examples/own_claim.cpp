// Example: run one of the library's provers on a claim of one's own. The claim here is that
// the optimal-velocity function V(u) = tanh(u - 2) + tanh 2 (E:function_V) has slope at most
// 1.001 on [0, 10] (its sup is 1, at u = 2), with V'(u) = 1 - tanh^2(u - 2); branch and bound
// encloses the sup, and the claim is proved only when the whole enclosure is <= 1. A false variant
// (sup V' <= 0.99) must be refused.
#include <iostream>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"
#include "ovm/arithmetic/selftest.hpp"
#include "ovm/provers/prover.hpp"

int main() {
  ovm::check_rounding();
  // V'(u), written once for intervals and for jets (the prover needs both).
  auto v_prime = [](const auto& u) {
    using ovm::tanh;
    const auto t = tanh(u - 2.0);
    return 1.0 - t * t;
  };
  const ovm::MaximumResult sup = ovm::maximize(v_prime, ovm::Interval(0.0, 10.0));
  int status = 0;
  for (const char* bound : {"1.001", "0.99"}) {
    const ovm::Verdict v = ovm::verdict_le(sup.value, ovm::Interval::from_decimal(bound));
    std::cout << "sup V' on [0, 10] in " << ovm::fmt_interval(sup.value)
              << ": claim sup V' <= " << bound << " is " << ovm::to_string(v) << "\n";
    // The true claim must be proved and the false one refuted, or this example fails.
    const bool expected =
        std::string(bound) == "1.001" ? v == ovm::Verdict::proved : v == ovm::Verdict::refuted;
    if (!expected) status = 1;
  }
  return status;
}
