// certify-constants: encloses the paper's constants and proves the claims about them.
#include "ovm/cli.hpp"
#include "ovm/constants.hpp"

int main(int argc, char** argv) {
  ovm::ProofProgram program;
  program.name = "certify-constants";
  program.description =
      "Certify the constants of the paper (x_inf, h0, ybar, xbar, x_dagger, phi_lower, "
      "varpi_dagger, delta_bar, f_sup, fprime_bound_paper, fprime_sup) for a scenario or a "
      "parameter box, with the claims E:equil, R:Pstructure, E:xbar, P:explicitformula, "
      "E:levelsetscompact, E:fbound, E:fprimebound. Writes OUT/constants.json and "
      "OUT/constants.md. Exit 0: all proved; 1: some claim refuted or inconclusive; 2: bad input.";
  program.run = ovm::certify_constants;
  return ovm::proof_main(argc, argv, program);
}
