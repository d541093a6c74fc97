// check-stochastic: T:Hbounded, P:longcollision, T:main and P:consistency on simulated paths.
#include "ovm/certificates/stochastic.hpp"
#include "ovm/io/cli.hpp"

int main(int argc, char** argv) {
  std::string eps, L, scheme;
  long long paths = 0, threads = 2;
  double dt = 0, r = 0;
  std::string seed;
  CLI::App* app = nullptr;
  ovm::StochasticOptions options;

  ovm::ProofProgram program;
  program.name = "check-stochastic";
  program.description =
      "Check the paper's stochastic claims on simulated paths (Monte Carlo, never a proof): "
      "T:Hbounded, P:longcollision and T:main on a grid of (eps, L) with Clopper-Pearson "
      "intervals beside the explicit bounds, the default (X, U) scheme beside naive "
      "Euler-Maruyama, P:consistency, and the pathwise floor of MATH.md's structural identity. "
      "Writes OUT/stochastic.json, OUT/stochastic.md and OUT/stochastic.png (with gnuplot). The "
      "scenario may carry \"eps\", \"L\" (lists) and \"paths\".";
  program.add_options = [&](CLI::App& a) {
    app = &a;
    a.add_option("--eps", eps, "noise strengths, comma-separated (default 5,2,1,0.5)");
    a.add_option("--L", L,
                 "horizons, comma-separated multiples of --dt (default 0.0025,0.025,0.25,2.5)");
    a.add_option("--paths", paths, "paths per (eps, L) cell (default 4000)");
    a.add_option("--dt", dt, "time step (default 5e-4)");
    a.add_option("--scheme", scheme, "default (X, U), naive (Euler-Maruyama) or regularised");
    a.add_option("--seed", seed, "seed of the Philox streams");
    a.add_option("--r", r, "also estimate P(first X < r before L), an estimate without a bound");
    a.add_option("--threads", threads, "worker threads (results do not depend on it; default 2)");
  };
  program.validate = [&](const ovm::Scenario& s) {
    options = ovm::stochastic_options(s);
    if (app->count("--eps")) options.eps = ovm::parse_number_list(eps, "--eps");
    if (app->count("--L")) options.L = ovm::parse_number_list(L, "--L");
    if (app->count("--paths")) {
      if (paths < 1) throw ovm::BadInput("--paths: expected a positive integer");
      options.paths = static_cast<std::uint64_t>(paths);
    }
    if (app->count("--dt")) options.dt = dt;
    if (app->count("--scheme")) options.scheme = ovm::sde::parse_scheme(scheme);
    if (app->count("--seed")) options.seed = ovm::parse_seed(seed);
    if (app->count("--r")) options.r = r;
    if (app->count("--threads")) {
      if (threads < 1 || threads > 256) throw ovm::BadInput("--threads: expected 1 .. 256");
      options.threads = static_cast<int>(threads);
    }
    options.progress = app->count("--quiet") == 0;
    ovm::validate_stochastic_options(options);
  };
  program.run = [&](const ovm::Scenario& s) { return ovm::check_stochastic(s, options); };
  program.write = ovm::write_stochastic;
  return ovm::proof_main(argc, argv, program);
}
