// certify-sharpness: the sharpness atlas of E:digammaclaim (how far the transition width and
// the cut of the danger region can move) and the sharp values beside phi_lower, varpi_dagger
// and fprime_bound_paper.
#include "ovm/certificates/sharpness.hpp"
#include "ovm/io/cli.hpp"

int main(int argc, char** argv) {
  ovm::ProofProgram program;
  program.name = "certify-sharpness";
  program.description =
      "Bracket the largest transition width varpi = m varpi_dagger and the smallest cut x >= c "
      "phi_lower for which E:digammaclaim holds (proved by the region prover on one side, "
      "refuted at a re-checked witness on the other), and enclose the sharp values beside "
      "phi_lower, varpi_dagger and fprime_bound_paper. A parameter box is split into "
      "2^--splits pieces. Writes OUT/sharpness.json, OUT/sharpness.md and OUT/sharpness.png.";
  ovm::SharpnessOptions o;
  program.add_options = [&](CLI::App& app) {
    app.add_option("--rel-tol", o.bracket.rel_tol,
                   "bisect each end of a bracket until it is this close, relative (default 1e-4)");
    app.add_option("--piece-rel-tol", o.bracket.piece_rel_tol,
                   "over a parameter box: bisect the proved end (a proof for every parameter of "
                   "a piece) only to this, relative (default 1e-2)");
    app.add_option("--m-cap", o.bracket.m_cap, "search the width factor m up to this (default 64)");
    app.add_option("--c-floor", o.bracket.c_floor,
                   "search the cut factor c down to this (default 2^-20)");
    app.add_option("--splits", o.splits,
                   "a parameter box is bisected this often, 2^splits pieces (default 2)");
    app.add_option("--figure-points", o.figure_points,
                   "prover runs per sweep of the figure, 0: no figure (default 24)");
    app.add_option("--threads", o.bracket.threads,
                   "worker threads of the region prover (the result does not depend on it; "
                   "default: every hardware thread)");
  };
  program.validate = [&](const ovm::Scenario&) { ovm::validate_sharpness_options(o); };
  program.run = [&](const ovm::Scenario& s) { return ovm::certify_sharpness(s, o); };
  program.write = ovm::write_sharpness;
  return ovm::proof_main(argc, argv, program);
}
