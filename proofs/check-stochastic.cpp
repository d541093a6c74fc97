// check-stochastic: T:Hbounded, P:longcollision, T:main and P:consistency on simulated paths.
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "ovm/certificates/stochastic.hpp"
#include "ovm/io/cli.hpp"
#ifdef OVM_HAVE_MPI
#include "ovm/io/mpi.hpp"
#include "ovm/simulation/path_share_mpi.hpp"
#endif

namespace {

bool mpi_requested(int argc, char** argv) {
  bool use_mpi = false;
  for (int i = 1; i < argc; ++i) use_mpi = use_mpi || std::strcmp(argv[i], "--mpi") == 0;
  return use_mpi;
}

// Ranks of mpirun without --mpi would not share their paths: refused, with a message.
bool ranks_without_mpi(bool use_mpi) {
  const char* ranks = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (use_mpi || ranks == nullptr || std::atoi(ranks) <= 1) return false;
  std::cerr << "check-stochastic: started as one of " << ranks
            << " MPI ranks without --mpi: pass --mpi so that they share the paths\n";
  return true;
}

#ifdef OVM_HAVE_MPI
// With --mpi: MPI started and this rank's share of the paths installed.
std::unique_ptr<ovm::sde::PathShare> start_mpi(bool use_mpi, int* argc, char*** argv) {
  if (!use_mpi) return nullptr;
  ovm::mpi::init(argc, argv);
  std::unique_ptr<ovm::sde::PathShare> share = ovm::sde::mpi::share();
  ovm::sde::set_path_share(share.get());
  return share;
}

// After the run of rank 0 or of a follower: the path share closed and MPI finished.
void finish_mpi(std::unique_ptr<ovm::sde::PathShare>& share, int rc, bool validated, bool ran) {
  if (!share) return;
  // Rank 0 stopped between the validation and the run (its output folder was refused): the
  // other ranks, which validated the same input, wait for its paths; stop them too.
  if (share->rank() == 0 && validated && !ran) ovm::mpi::abort(rc);
  ovm::sde::set_path_share(nullptr);
  share.reset();
  ovm::mpi::finalize();
}
#endif

const char* const kDescription =
    "Check the paper's stochastic claims on simulated paths (Monte Carlo, never a proof): "
    "T:Hbounded, P:longcollision and T:main on a grid of (eps, L) with Clopper-Pearson "
    "intervals beside the explicit bounds, the default (X, U) scheme beside naive "
    "Euler-Maruyama, P:consistency, and the pathwise floor of MATH.md's structural identity. "
    "Writes OUT/stochastic.json, OUT/stochastic.md and OUT/stochastic.png (with gnuplot). The "
    "scenario may carry \"eps\", \"L\" (lists) and \"paths\".";

// The options as given on the command line.
struct StochasticArgs {
  std::string eps, L, scheme;
  long long paths = 0, threads = 2;
  double dt = 0, r = 0;
  std::string seed;
  bool mpi_flag = false;
};

void add_stochastic_options(CLI::App& a, StochasticArgs& g) {
  a.add_option("--eps", g.eps, "noise strengths, comma-separated (default 5,2,1,0.5)");
  a.add_option("--L", g.L,
               "horizons, comma-separated multiples of --dt (default 0.0025,0.025,0.25,2.5)");
  a.add_option("--paths", g.paths, "paths per (eps, L) cell (default 4000)");
  a.add_option("--dt", g.dt, "time step (default 5e-4)");
  a.add_option("--scheme", g.scheme, "default (X, U), naive (Euler-Maruyama) or regularised");
  a.add_option("--seed", g.seed, "seed of the Philox streams");
  a.add_option("--r", g.r, "also estimate P(first X < r before L), an estimate without a bound");
  a.add_option("--threads", g.threads, "worker threads (results do not depend on it; default 2)");
  a.add_flag("--mpi", g.mpi_flag,
             "share the paths of each cell with the other MPI ranks (run by mpirun; the "
             "counts are those of one process; rank 0 writes the outputs)");
}

// The scenario's options, with those given on the command line in their place.
ovm::StochasticOptions options_from(const CLI::App& app, const StochasticArgs& g,
                                    const ovm::Scenario& s) {
  ovm::StochasticOptions o = ovm::stochastic_options(s);
  if (app.count("--eps")) o.eps = ovm::parse_number_list(g.eps, "--eps");
  if (app.count("--L")) o.L = ovm::parse_number_list(g.L, "--L");
  if (app.count("--paths")) {
    if (g.paths < 1) throw ovm::BadInput("--paths: expected a positive integer");
    o.paths = static_cast<std::uint64_t>(g.paths);
  }
  if (app.count("--dt")) o.dt = g.dt;
  if (app.count("--scheme")) o.scheme = ovm::sde::parse_scheme(g.scheme);
  if (app.count("--seed")) o.seed = ovm::parse_seed(g.seed);
  if (app.count("--r")) o.r = g.r;
  if (app.count("--threads")) {
    if (g.threads < 1 || g.threads > 256) throw ovm::BadInput("--threads: expected 1 .. 256");
    o.threads = static_cast<int>(g.threads);
  }
  o.progress = app.count("--quiet") == 0;
  ovm::validate_stochastic_options(o);
  return o;
}

// What a run keeps between its steps: the options as given and as validated, and how far it
// got (for the MPI ranks' shutdown).
struct StochasticRun {
  StochasticArgs args;
  CLI::App* app = nullptr;
  ovm::StochasticOptions options;
  bool validated = false, ran = false;
};

ovm::ProofProgram stochastic_program(StochasticRun& r) {
  ovm::ProofProgram program;
  program.name = "check-stochastic";
  program.description = kDescription;
  program.add_options = [&r](CLI::App& a) {
    r.app = &a;
    add_stochastic_options(a, r.args);
  };
  program.validate = [&r](const ovm::Scenario& s) {
    r.options = options_from(*r.app, r.args, s);
    r.validated = true;
  };
  program.run = [&r](const ovm::Scenario& s) {
    r.ran = true;
    return ovm::check_stochastic(s, r.options);
  };
  program.write = ovm::write_stochastic;
  return program;
}

}  // namespace

int main(int argc, char** argv) {
  const bool use_mpi = mpi_requested(argc, argv);
  if (ranks_without_mpi(use_mpi)) return ovm::kExitBadInput;
  StochasticRun r;
  ovm::ProofProgram program = stochastic_program(r);
#ifdef OVM_HAVE_MPI
  std::unique_ptr<ovm::sde::PathShare> share = start_mpi(use_mpi, &argc, &argv);
  program.follower = share && share->rank() > 0;
  const int rc = ovm::proof_main(argc, argv, program);
  finish_mpi(share, rc, r.validated, r.ran);
  return rc;
#else
  if (use_mpi) {
    std::cerr << "check-stochastic: --mpi: this build has no MPI (install libopenmpi-dev and "
                 "openmpi-bin, then configure again)\n";
    return ovm::kExitBadInput;
  }
  return ovm::proof_main(argc, argv, program);
#endif
}
