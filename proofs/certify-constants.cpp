// certify-constants: encloses the paper's constants and proves the claims about them.
#include "ovm/certificates/constants.hpp"
#include "ovm/io/cli.hpp"

int main(int argc, char** argv) {
  ovm::ProofProgram program;
  program.name = "certify-constants";
  program.description =
      "Certify the constants of the paper (x_inf, h0, ybar, xbar, x_dagger, phi_lower, "
      "varpi_dagger, delta_bar, f_sup, fprime_bound_paper, fprime_sup) for a scenario or a "
      "parameter box, with the claims E:equil, R:Pstructure, E:xbar, P:explicitformula, "
      "E:levelsetscompact, E:fbound, E:fprimebound, and any --claim. Writes OUT/constants.json and "
      "OUT/constants.md.";
  std::vector<std::string> claims;
  std::vector<ovm::BoundClaim> parsed;
  program.add_options = [&](CLI::App& app) {
    app.add_option("--claim", claims,
                   "also decide a claim about a constant, e.g. \"ybar < 1.99\" (repeatable)");
  };
  program.validate = [&](const ovm::Scenario&) {
    for (const std::string& c : claims) parsed.push_back(ovm::parse_bound_claim(c));
  };
  program.run = [&](const ovm::Scenario& s) {
    ovm::Certificate cert = ovm::certify_constants(s);
    for (const ovm::BoundClaim& c : parsed) cert.claims.push_back(ovm::check_bound_claim(cert, c));
    return cert;
  };
  return ovm::proof_main(argc, argv, program);
}
