// The independent checker of a saved atlas (check-atlas): it trusts neither the search nor the
// bookkeeping of certify-atlas. From the scenario's box (given by the reader) and the split
// records it rebuilds the tree and checks that the pieces tile the box exactly (every split
// point strictly inside its side, every node reached once, every recorded box equal to the
// rebuilt one, in exact double comparisons); E:digammaclaim, the one search of the atlas
// (certify-atlas --region-boxes), it re-verifies without searching, from the cover each piece
// stores: every leaf of the stored bisection trees by one evaluation of the prover's bound
// (region.hpp, check_digamma_cover); the other parts (closed forms, interval Newton and small
// one-dimensional searches) it re-runs on the rebuilt box and requires the recorded verdicts,
// margins and constants bit for bit; and it derives the whole-box verdicts and ranges itself
// and compares them with the recorded ones.
#pragma once

#include <nlohmann/json.hpp>

#include "ovm/certificates/certificate.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/provers/region.hpp"

namespace ovm::atlas {

// `atlas` is a whole atlas.json; `s` the box it must cover. The certificate's claims
// atlas:cover, atlas:pieces and atlas:summary are refuted (with the first discrepancy as
// witness) for a tampered or inconsistent file; then one claim per claim of the atlas, proved
// only when every piece proved it.
// A piece's E:digammaclaim cover in atlas.json: {"left_slopes", "left_values", "transition"},
// each tree's preorder packed three letters to a character (pack_tree). The reader throws
// std::invalid_argument on a malformed record.
nlohmann::json cover_json(const DigammaCover& c);
DigammaCover cover_from_json(const nlohmann::json& j);
// "lsxt" letters, three to a character of [0-9A-Za-z+/] (2 bits each), after "<letters>:".
std::string pack_tree(const std::string& letters);
std::string unpack_tree(const std::string& packed);  // throws std::invalid_argument

Certificate check_atlas(const nlohmann::json& atlas, const Scenario& s, int threads = 1);

}  // namespace ovm::atlas
