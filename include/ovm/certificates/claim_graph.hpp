// The claims of a part as a graph (issue 11, item 12): each claim is one function, declared
// with its id (the paper's label) and the ids of the claims it uses. A part evaluates its
// claims in dependency order, and a claim is proved only when the claims it uses are:
//
//  - a `proved` claim (rigorous) keeps its verdict only when every claim it uses is `proved`;
//    an empirical `consistent` never counts, so a proof never rests on sampling;
//  - a `consistent` claim (empirical) keeps its verdict when every claim it uses is `proved` or
//    `consistent`;
//  - otherwise the claim becomes `inconclusive`: details.why names the use and its verdict,
//    details.verdict_before_uses keeps its own verdict (margin, witness and the rest stay);
//  - `refuted` and `inconclusive` stay as they are (a refutation is a witness of the claim's
//    own computation and needs no premise).
//
// A use is resolved among the claims of the part itself, then among the claims of other
// certificates the part computes itself (`held`: the stochastic part runs the barrier
// certificate for its constants), and otherwise it is a claim of another part: a run of one
// part lists it in details.uses_elsewhere, unchecked, and certify-all (assemble_report)
// resolves it over the whole report (apply_uses_across).
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/guard.hpp"

namespace ovm {

struct ClaimDecl {
  std::string id;                 // the claim's id (the paper's label where it has one)
  std::vector<std::string> uses;  // the claims its verdict rests on
  // Why a use beyond the paper's (blueprint/labels.json "uses" of the label) is declared.
  std::string note;
};

// The declared claims of a part, for the report's graph and the checks of the declarations.
struct PartClaims {
  std::string part;  // the certificate's proof name
  std::vector<ClaimDecl> claims;
};

// The evaluation order of `decls` (indices, each after the claims of `decls` it uses); uses
// that are not in `decls` are ignored here. Throws std::logic_error on a duplicate id or a
// cycle (an internal error: the unit tests check every registered part).
std::vector<std::size_t> claim_order(const std::vector<ClaimDecl>& decls);
// A cycle of `decls` as ids (first == last), or empty when there is none.
std::vector<std::string> claim_cycle(const std::vector<ClaimDecl>& decls);

// The rule above: downgrades `c` (whose uses are `c.uses`) given the claims found for each use
// (`found[i]` the claims of id c.uses[i]; empty when not found, which lists it in
// details.uses_elsewhere). Returns whether the verdict changed.
bool apply_uses(Claim& c, const std::vector<std::vector<const Claim*>>& found);

// The verdicts a claim function may read: only of the claims it declared it uses.
class ClaimUses {
 public:
  ClaimUses(const ClaimDecl& decl, const std::map<std::string, const Claim*>& known)
      : decl_(decl), known_(known) {}
  const Claim& claim(const std::string& id) const;  // throws std::logic_error unless declared
  bool proved(const std::string& id) const { return claim(id).verdict == Verdict::proved; }

 private:
  const ClaimDecl& decl_;
  const std::map<std::string, const Claim*>& known_;
};

// One claim of a part: its declaration and the function that computes its own verdict from
// the part's shared state `Ctx` (which it may extend for the claims after it).
template <class Ctx>
struct ClaimRule {
  ClaimDecl decl;
  Claim (*compute)(Ctx&, const ClaimUses&);
};

template <class Ctx>
std::vector<ClaimDecl> declarations(const std::vector<ClaimRule<Ctx>>& rules) {
  std::vector<ClaimDecl> out;
  for (const ClaimRule<Ctx>& r : rules) out.push_back(r.decl);
  return out;
}

// Evaluates the rules in dependency order (each guarded: a DomainError makes its claim
// inconclusive), applies the rule above and records each claim's uses; returns the claims in
// the order of `rules`. `held`: claims of other certificates the part computed itself.
template <class Ctx>
std::vector<Claim> run_claims(const std::vector<ClaimRule<Ctx>>& rules, Ctx& ctx,
                              const std::vector<Claim>& held = {}) {
  std::vector<Claim> out(rules.size());
  std::map<std::string, const Claim*> known;
  for (const Claim& h : held) known.emplace(h.id, &h);
  for (const std::size_t i : claim_order(declarations(rules))) {
    const ClaimDecl& d = rules[i].decl;
    const ClaimUses uses(d, known);
    out[i] = guarded_claim(d.id, [&] { return rules[i].compute(ctx, uses); });
    if (out[i].id != d.id) throw std::logic_error("claim " + d.id + " returned " + out[i].id);
    out[i].uses = d.uses;
    std::vector<std::vector<const Claim*>> found;
    for (const std::string& u : d.uses) {
      const auto it = known.find(u);
      found.push_back(it == known.end() ? std::vector<const Claim*>{}
                                        : std::vector<const Claim*>{it->second});
    }
    apply_uses(out[i], found);
    known[d.id] = &out[i];
  }
  return out;
}

// certify-all: resolves every claim's uses over the claims of all parts (`part[i]` the part of
// claims[i]: a use is looked up in the claim's own part first, then in the others), until no
// verdict changes, so that a downgrade reaches everything that rests on it.
void apply_uses_across(std::vector<Claim>& claims, const std::vector<std::string>& part);

}  // namespace ovm
