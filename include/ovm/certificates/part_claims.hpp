// The declared claims of every registered part (claim_graph.hpp), and the resolution of the
// uses that cross parts. Barrier, stochastic, constants, flow, rare and sharpness compute one
// function per claim from their declarations; region still computes its claim inline and applies
// its declaration afterwards (apply_declared_uses), with the same rule.
#pragma once

#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/claim_graph.hpp"

namespace ovm {

// One entry per registered part (registry.hpp), and for the parts run on their own (rare,
// sharpness), named by the certificate's proof name.
const std::vector<PartClaims>& part_claims();
const PartClaims* find_part_claims(const std::string& part);  // nullptr when none

// For a part whose claims are computed inline: sets each claim's declared uses and applies
// the rule of claim_graph.hpp within the part (uses of other parts stay in
// details.uses_elsewhere).
void apply_declared_uses(Certificate& c);

// certify-all: resolves every claim's uses over the claims of all parts (a use is looked up in
// the claim's own part first), until no verdict changes.
void resolve_uses_across_parts(std::vector<Certificate>& parts);

}  // namespace ovm
