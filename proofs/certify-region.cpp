// certify-region: the sign of the drift functional digamma on the danger region.
#include "ovm/io/cli.hpp"
#include "ovm/provers/region.hpp"

int main(int argc, char** argv) {
  ovm::ProofProgram program;
  program.name = "certify-region";
  program.description =
      "Prove E:digammaclaim: digamma(x, y) <= 0 on the danger region {phi_lower/2 <= x <= "
      "phi(y), |y| <= ybar}, and enclose digamma_max = sup digamma there, by branch and bound "
      "on interval enclosures. Writes OUT/region.json and OUT/region.md.";
  int max_parameter_boxes = 64;
  int threads = 0;
  program.add_options = [&](CLI::App& app) {
    app.add_option("--threads", threads,
                   "worker threads of the branch and bound (the result does not depend on it; "
                   "default: every hardware thread)");
    app.add_option("--max-parameter-boxes", max_parameter_boxes,
                   "for a parameter box: bisect it into at most this many pieces where the "
                   "sign is undecided (default 64)");
  };
  program.validate = [&](const ovm::Scenario&) {
    if (max_parameter_boxes < 1 || max_parameter_boxes > 100000) {
      throw ovm::BadInput("--max-parameter-boxes must be in [1, 100000], got " +
                          std::to_string(max_parameter_boxes));
    }
    if (threads < 0 || threads > 1024) {
      throw ovm::BadInput("--threads must be in [0, 1024] (0: every hardware thread), got " +
                          std::to_string(threads));
    }
  };
  program.run = [&](const ovm::Scenario& s) {
    return ovm::certify_region(s, max_parameter_boxes, threads);
  };
  return ovm::proof_main(argc, argv, program);
}
