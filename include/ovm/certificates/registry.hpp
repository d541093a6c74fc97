// The proofs that the driver (certify-all) runs, in order. Each proof executable has an entry.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/io/scenario.hpp"

namespace ovm {

struct RegisteredProof {
  std::string name;        // the certificate's proof name: "constants", "barrier", ...
  std::string executable;  // the stand-alone executable: "certify-constants", ...
  std::function<Certificate(const Scenario&)> run;
  // Checks the part's options that the scenario carries (throws BadInput); the driver calls
  // every part's before it runs any, so that bad input never leaves half a report.
  std::function<void(const Scenario&)> validate;
  // Writes the certificate and whatever goes with it (figures, data).
  std::function<void(const Certificate&, const std::filesystem::path&)> write;
  // A part that computes the certificates of other parts on its way (the stochastic part runs
  // the barrier certificate for its K) names them in `held`; `run_held` returns its own
  // certificate, then those in that order, and the driver does not run them again.
  std::vector<std::string> held = {};
  std::function<std::vector<Certificate>(const Scenario&)> run_held = {};
};

const std::vector<RegisteredProof>& registered_proofs();

// Merges the certificates into the report (proof "report"): all constants, all claims.
Certificate assemble_report(const Scenario& s, const std::vector<Certificate>& parts);

// constants.tex: per constant, macros PREFIX<Name> (the certain digits), ...Lo and ...Hi
// (6 digits, rounded outward), ...PM (mid \pm rad containing the enclosure) and ...Verdict
// (the verdict of the part's certificate). `prefix` is letters only (see valid_tex_prefix).
std::string constants_tex(const std::vector<Certificate>& parts, const std::string& prefix);
// Throws BadInput unless `prefix` is a nonempty string of ASCII letters (a LaTeX macro name).
void validate_tex_prefix(const std::string& prefix);

}  // namespace ovm
