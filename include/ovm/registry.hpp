// The proofs that the driver (certify-all) runs, in order. Each proof executable has an entry.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ovm/certificate.hpp"
#include "ovm/scenario.hpp"

namespace ovm {

struct RegisteredProof {
  std::string name;        // the certificate's proof name: "constants", "barrier", ...
  std::string executable;  // the stand-alone executable: "certify-constants", ...
  std::function<Certificate(const Scenario&)> run;
  // Writes the certificate and whatever goes with it (figures, data).
  std::function<void(const Certificate&, const std::filesystem::path&)> write = write_certificate;
};

const std::vector<RegisteredProof>& registered_proofs();

// Merges the certificates into the report (proof "report"): all constants, all claims.
Certificate assemble_report(const Scenario& s, const std::vector<Certificate>& parts);

// constants.tex: one \newcommand per constant with the digits that are certain.
std::string constants_tex(const Certificate& report);

}  // namespace ovm
