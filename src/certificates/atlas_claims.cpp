#include "ovm/certificates/atlas_claims.hpp"

#include <stdexcept>

#include "ovm/certificates/atlas.hpp"
#include "ovm/certificates/part_claims.hpp"

namespace ovm::atlas {

namespace {

// The declaration of claim `id` in its part (no uses for a claim the part does not declare).
ClaimDecl part_decl(const std::string& part, const std::string& id) {
  if (const PartClaims* pc = find_part_claims(part)) {
    for (const ClaimDecl& d : pc->claims) {
      if (d.id == id) return d;
    }
  }
  return {id, {}, ""};
}

}  // namespace

std::vector<BoxClaimDecl> atlas_claim_decls(const nlohmann::json& nodes) {
  std::vector<BoxClaimDecl> out;
  std::vector<ClaimDecl> decls;
  for (const auto& [part, id] : atlas_claim_keys(nodes)) {
    out.push_back({part, part_decl(part, id)});
    decls.push_back(out.back().decl);
  }
  claim_order(decls);  // throws on a cycle or a duplicate
  return out;
}

void apply_box_uses(std::vector<Claim>& claims, const std::vector<BoxClaimDecl>& decls) {
  if (claims.size() != decls.size()) throw std::logic_error("apply_box_uses: one claim per decl");
  for (std::size_t i = 0; i < claims.size(); ++i) claims[i].uses = decls[i].decl.uses;
  apply_uses_across(claims, std::vector<std::string>(claims.size(), "atlas"));
}

}  // namespace ovm::atlas
