// certify-barrier: the barrier phi_dagger (validated ODE enclosure and closed form) and the
// flattened barrier phi, with the claims of L:stochasticbarrier and L:phiprops.
#include "ovm/barrier.hpp"
#include "ovm/cli.hpp"

int main(int argc, char** argv) {
  ovm::ProofProgram program;
  program.name = "certify-barrier";
  program.description =
      "Certify the barrier of the paper for a scenario or a parameter box: phi_dagger "
      "(E:stochasticbarrier) enclosed on [-ybar, ybar] by a validated Taylor integrator and by "
      "its closed form, the claims L:stochasticbarrier, E:philowerbound, E:lowerbarrier, "
      "E:barrierbounds, L:phiprops, E:phibarder, E:phibds, and the constants phi_dagger_min, "
      "K_phi_dagger_0/1/2, K_phi_0/1/2. Writes OUT/barrier.json, OUT/barrier.md and the figure "
      "(OUT/barrier.png when gnuplot is installed). Exit 0: all proved; 1: some claim refuted or "
      "inconclusive; 2: bad input.";
  program.run = ovm::certify_barrier;
  program.write = ovm::write_barrier;
  return ovm::proof_main(argc, argv, program);
}
