// The lemmas of the paper's Section 3 that are statements about the parameters alone, not
// about one trajectory: L:upperinvariant, L:yinc and the inequality xi' < 0 of the proof of
// L:collision_avoid. Interval inequalities over a parameter box (no integration), used by the
// flow certificate and, piece by piece, by the atlas.
#pragma once

#include "ovm/arithmetic/interval.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/model/params.hpp"

namespace ovm {

struct FlowLemmas {
  Claim upperinvariant;  // L:upperinvariant
  Claim yinc;            // L:yinc (uses L:upperinvariant)
  Claim xi_prime;        // L:collision_avoid/xi_prime
  Interval m_upper;      // inf of dy/dt on (0, x_-/2) x {0}, the margin of the first two
};

// Every claim holds for every parameter of the box p when proved.
FlowLemmas flow_parameter_lemmas(const Params<Interval>& p);

}  // namespace ovm
