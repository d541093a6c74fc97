#include "ovm/certificates/part_claims.hpp"

#include <map>

#include "ovm/certificates/barrier.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/certificates/flow.hpp"
#include "ovm/certificates/rare.hpp"
#include "ovm/certificates/sharpness.hpp"
#include "ovm/certificates/stochastic.hpp"

namespace ovm {

namespace {

// The region part's claim (region.cpp): its uses are claims of the barrier part.
std::vector<ClaimDecl> region_claim_decls() {
  return {{"E:digammaclaim", {"E:phibarder", "L:phiprops"}, ""}};
}

}  // namespace

const std::vector<PartClaims>& part_claims() {
  static const std::vector<PartClaims> parts = {
      {"constants", constants_claim_decls()},
      {"barrier", barrier_claim_decls()},
      {"region", region_claim_decls()},
      {"flow", flow_claim_decls()},
      {"stochastic", stochastic_claim_decls()},
      // Run on their own (check-rare, certify-sharpness), not by certify-all.
      {"rare", rare_claim_decls()},
      {"sharpness", sharpness_claim_decls()},
  };
  return parts;
}

const PartClaims* find_part_claims(const std::string& part) {
  for (const PartClaims& p : part_claims()) {
    if (p.part == part) return &p;
  }
  return nullptr;
}

void apply_declared_uses(Certificate& c) {
  const PartClaims* pc = find_part_claims(c.proof);
  if (pc == nullptr) return;
  claim_order(pc->claims);  // throws on a cycle or a duplicate
  std::map<std::string, const ClaimDecl*> decl;
  for (const ClaimDecl& d : pc->claims) decl[d.id] = &d;
  for (Claim& cl : c.claims) {
    if (const auto it = decl.find(cl.id); it != decl.end()) cl.uses = it->second->uses;
  }
  apply_uses_across(c.claims, std::vector<std::string>(c.claims.size(), c.proof));
}

void resolve_uses_across_parts(std::vector<Certificate>& parts) {
  std::vector<Claim> all;
  std::vector<std::string> part;
  for (const Certificate& c : parts) {
    for (const Claim& cl : c.claims) {
      all.push_back(cl);
      part.push_back(c.proof);
    }
  }
  apply_uses_across(all, part);
  std::size_t k = 0;
  for (Certificate& c : parts) {
    for (Claim& cl : c.claims) cl = all[k++];
  }
}

}  // namespace ovm
