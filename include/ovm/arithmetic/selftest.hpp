// Start-up self-test of the floating-point environment the soundness argument relies on.
#pragma once

namespace ovm {

// Throws std::runtime_error unless directed rounding works (1/3 and sqrt 2 are enclosed
// strictly), the elementary functions bracket known values, and the rounding mode is
// round-to-nearest again afterwards.
void check_rounding();

}  // namespace ovm
