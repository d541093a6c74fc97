// certify-barrier: the barrier phi_dagger (validated ODE enclosure and closed form) and the
// flattened barrier phi, with the claims of L:stochasticbarrier and L:phiprops.
#include "ovm/certificates/barrier.hpp"
#include "ovm/io/cli.hpp"

int main(int argc, char** argv) {
  ovm::ProofProgram program;
  program.name = "certify-barrier";
  program.description =
      "Certify the barrier of the paper for a scenario or a parameter box: phi_dagger "
      "(E:stochasticbarrier) enclosed on [-ybar, ybar] by a validated Taylor integrator and by "
      "its closed form, the claims L:stochasticbarrier, E:philowerbound, E:lowerbarrier, "
      "E:barrierbounds, L:phiprops, E:phibarder, E:phibds, and the constants phi_dagger_min, "
      "K_phi_dagger_0/1/2, K_phi_0/1/2. Writes OUT/barrier.json, OUT/barrier.md and the figure "
      "(OUT/barrier.png when gnuplot is installed).";
  ovm::ode::Options options;
  program.add_options = [&](CLI::App& app) {
    app.add_option("--order", options.order,
                   "Taylor order of the validated integrator (0: chosen from --tol; at most 40)");
    app.add_option("--tol", options.tol, "local error target per step (default 1e-17)");
    app.add_option("--min-step", options.h_min,
                   "give up with a diagnostic below this step (default 1e-10)");
  };
  program.validate = [&](const ovm::Scenario&) {
    if (options.order < 0 || options.order > 40) {
      throw ovm::BadInput("--order must be in [0, 40], got " + std::to_string(options.order));
    }
    if (!(options.tol > 0 && options.tol <= 1e-3)) {
      throw ovm::BadInput("--tol must be in (0, 1e-3]");
    }
    if (!(options.h_min > 0 && options.h_min < 1)) {
      throw ovm::BadInput("--min-step must be in (0, 1)");
    }
  };
  program.run = [&](const ovm::Scenario& s) { return ovm::certify_barrier(s, options); };
  program.write = ovm::write_barrier;
  return ovm::proof_main(argc, argv, program);
}
