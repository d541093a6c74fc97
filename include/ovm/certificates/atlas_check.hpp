// The independent checker of a saved atlas (check-atlas): it trusts neither the search nor the
// bookkeeping of certify-atlas. From the scenario's box (given by the reader) and the split
// records it rebuilds the tree and checks that the pieces tile the box exactly (every split
// point strictly inside its side, every node reached once, every recorded box equal to the
// rebuilt one, in exact double comparisons); it re-runs each piece's provers on the rebuilt
// box and requires the recorded verdicts, margins and constants bit for bit; and it derives
// the whole-box verdicts and ranges itself and compares them with the recorded ones.
#pragma once

#include <nlohmann/json.hpp>

#include "ovm/certificates/certificate.hpp"
#include "ovm/io/scenario.hpp"

namespace ovm::atlas {

// `atlas` is a whole atlas.json; `s` the box it must cover. The certificate's claims
// atlas:cover, atlas:pieces and atlas:summary are refuted (with the first discrepancy as
// witness) for a tampered or inconsistent file; then one claim per claim of the atlas, proved
// only when every piece proved it.
Certificate check_atlas(const nlohmann::json& atlas, const Scenario& s, int threads = 1);

}  // namespace ovm::atlas
