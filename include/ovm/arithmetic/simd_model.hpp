// The elementary functions the model templates call (tanh, log cosh), written once from exp
// and log for every lane type of the path simulation (the packet Vec of simd.hpp, the single
// lane Scalar of simd_scalar.hpp), so that a path computed one lane at a time has the bits of
// the same path in a packet, and neither depends on the C library's tanh or log1p.
#pragma once

#include <numbers>

namespace ovm::simd {

// tanh z = 1 - 2/(1 + exp(2z)): absolute error a few 1e-16 (all the model needs: V adds
// tanh 2), exact limits +-1, and faster than a vector tanh. T provides exp (by lookup).
template <class T>
T tanh_by_exp(const T& z) {
  return 1.0 - 2.0 / (1.0 + exp(2.0 * z));
}
// log cosh x = |x| + log(1 + exp(-2|x|)) - log 2: the formula of the double version, with
// log(1 + e) for log1p(e) (e in (0, 1]: absolute error a few 1e-16, and log is faster).
template <class T>
T log_cosh_by_exp(const T& x) {
  const T a = abs(x);
  return a + log(1.0 + exp(-2.0 * a)) - std::numbers::ln2;
}

}  // namespace ovm::simd
