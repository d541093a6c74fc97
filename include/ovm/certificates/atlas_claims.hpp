// The atlas's claims as a claim graph (claim_graph.hpp): "C holds on the box" for each claim C
// the atlas decides, declared with the uses that C's part declares (part_claims.hpp), so that
// C is proved on the box only when every piece proved it (atlas_report.cpp, one function per
// claim) and every claim it uses is proved on the box. A use that the atlas does not decide
// (L:yinc's L:bottombox, a claim about one trajectory) is listed in details.uses_elsewhere.
// certify-atlas and check-atlas derive the whole-box verdicts with the same declarations.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ovm/certificates/claim_graph.hpp"

namespace ovm::atlas {

struct BoxClaimDecl {
  std::string part;  // the part whose prover decides the claim on each piece
  ClaimDecl decl;
};

// Every claim the atlas decides (atlas_claim_keys, in that order), each with its part's
// declared uses; throws std::logic_error on a cycle (an internal error).
std::vector<BoxClaimDecl> atlas_claim_decls(const nlohmann::json& nodes);

// Sets each claim's declared uses (claims[i] is the claim of decls[i]) and applies the rule of
// claim_graph.hpp among the atlas's claims.
void apply_box_uses(std::vector<Claim>& claims, const std::vector<BoxClaimDecl>& decls);

}  // namespace ovm::atlas
