// certify-atlas: every rigorous claim of the constants, barrier and region certificates (and
// the flow lemmas that are parameter statements) over a whole parameter box, by adaptive bisection;
// resumable; threads and (where built) MPI.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "ovm/arithmetic/selftest.hpp"
#include "ovm/certificates/atlas.hpp"
#include "ovm/io/cli.hpp"
#include "ovm/io/figure.hpp"
#ifdef OVM_HAVE_MPI
#include "ovm/certificates/atlas_mpi.hpp"
#include "ovm/io/mpi.hpp"
#endif

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) {
  g_stop.store(true);
}

bool has_flag(int argc, char** argv, const char* flag) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], flag) == 0) return true;
  }
  return false;
}

// --box FILE is the name for --scenario FILE.
std::vector<char*> box_is_scenario(int argc, char** argv) {
  static std::string scenario_flag = "--scenario";
  std::vector<char*> args(argv, argv + argc);
  for (char*& a : args) {
    if (std::strcmp(a, "--box") == 0) a = scenario_flag.data();
  }
  return args;
}

// Without --mpi: refuses to run as one of several MPI ranks (each would write its own atlas).
bool lone_process() {
  const char* ranks = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (ranks != nullptr && std::atoi(ranks) > 1) {
    std::cerr << "certify-atlas: started as one of " << ranks
              << " MPI ranks without --mpi: pass --mpi so that they share one atlas\n";
    return false;
  }
  return true;
}

const char* const kDescription =
    "Prove every rigorous claim of the constants, barrier and region certificates, and the "
    "flow lemmas that are parameter statements (L:upperinvariant, L:yinc, the xi' "
    "inequality of L:collision_avoid), for every parameter of a box (--box FILE, a scenario "
    "whose parameters are boxes): the box is split "
    "in halves, breadth first, until each piece proves every claim, refutes one, or reaches "
    "--max-depth; a claim holds on the box when every piece proved it. The pieces and "
    "verdicts do not depend on --threads or on the number of MPI ranks (--mpi, under "
    "mpirun). Resumable: finished pieces are kept in --checkpoint (default OUT.checkpoint), "
    "so a stopped run (Ctrl-C, kill) continues where it stopped. Writes OUT/atlas.json "
    "(every piece with its exact bounds and verdicts), OUT/atlas.md and the maps "
    "OUT/atlas-P-Q.png. Check a saved atlas with check-atlas. Exit 0: every claim proved on "
    "the whole box; 1: some claim refuted or not proved everywhere; 2: bad input; 130: "
    "interrupted (the checkpoint is kept).";

// The command line of certify-atlas: the options of the atlas and where to keep the
// checkpoint.
struct AtlasCli {
  ovm::atlas::Options o;
  std::string checkpoint;
  bool mpi_flag = false;

  void add_options(CLI::App& app) {
    app.add_option("--max-depth", o.max_depth, "pieces at this depth are not split (default 16)");
    app.add_option("--min-depth", o.min_depth,
                   "pieces above this depth are split even where every claim is proved, and "
                   "run every part: maps and constant ranges at that resolution (default 0)");
    app.add_option("--max-pieces", o.max_pieces,
                   "evaluate at most this many pieces, the first in breadth-first order "
                   "(default 1000000)");
    app.add_option("--time-limit", o.time_limit,
                   "stop after this many seconds, leaving pending pieces (0: none)");
    app.add_option("--region-boxes", o.region_boxes,
                   "branch-and-bound boxes of E:digammaclaim per piece (default 1000)");
    app.add_option("--threads", o.threads, "threads in this process (default 1)");
    app.add_option("--samples", o.samples,
                   "parameter points sampled for the overestimation table (default 5)");
    app.add_flag("--reduce-d", o.reduce_d,
                 "prove the box's image under the scaling (alpha, beta, d, x0) -> (alpha d, "
                 "beta/d, 1, x0/d), which implies every claim on the box (README)");
    app.add_option("--checkpoint", checkpoint, "the checkpoint file (default OUT.checkpoint)");
    app.add_flag("--mpi", mpi_flag, "share the pieces with the other MPI ranks (run by mpirun)");
  }

  void validate() const {
    if (o.max_depth < 0 || o.max_depth > 60) {
      throw ovm::BadInput("--max-depth must be in [0, 60], got " + std::to_string(o.max_depth));
    }
    if (o.min_depth < 0 || o.min_depth > o.max_depth) {
      throw ovm::BadInput("--min-depth must be in [0, --max-depth], got " +
                          std::to_string(o.min_depth));
    }
    if (o.max_pieces < 1) throw ovm::BadInput("--max-pieces must be at least 1");
    if (!(o.time_limit >= 0)) throw ovm::BadInput("--time-limit must be >= 0");
    if (o.region_boxes < 1 || o.region_boxes > 100000000) {
      throw ovm::BadInput("--region-boxes must be in [1, 1e8], got " +
                          std::to_string(o.region_boxes));
    }
    if (o.threads < 1 || o.threads > 1024) {
      throw ovm::BadInput("--threads must be in [1, 1024], got " + std::to_string(o.threads));
    }
    if (o.samples < 0 || o.samples > 10000) {
      throw ovm::BadInput("--samples must be in [0, 10000], got " + std::to_string(o.samples));
    }
  }

  // The atlas of `s` (dir: the --out folder, whose name the default checkpoint takes);
  // the checkpoint is removed once every piece is decided.
  ovm::Certificate run(const ovm::Scenario& s, std::string dir, ovm::atlas::Remote* remote) const {
    ovm::atlas::RunControl control;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    control.checkpoint = checkpoint.empty() ? dir + ".checkpoint" : checkpoint;
    control.stop = &g_stop;
    control.remote = remote;
    const ovm::atlas::Atlas a = ovm::atlas::run_atlas(s, o, control);
    if (g_stop.load()) {
      throw ovm::Interrupted("interrupted; the finished pieces are kept in " +
                             control.checkpoint.string() + ": run the same command to continue");
    }
    bool pending = false;
    for (const auto& [p, n] : a.nodes) pending = pending || !n.result;
    if (!pending && !a.stopped) std::filesystem::remove(control.checkpoint);
    return ovm::atlas::atlas_certificate(a);
  }
};

int run_certify_atlas(int argc, char** argv, ovm::atlas::Remote* remote) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  AtlasCli cli;
  cli.o.threads = 1;
  ovm::ProofProgram program;
  program.name = "certify-atlas";
  program.description = kDescription;
  program.add_options = [&](CLI::App& app) { cli.add_options(app); };
  program.validate = [&](const ovm::Scenario&) { cli.validate(); };
  std::string out_dir;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0) out_dir = argv[i + 1];
  }
  program.run = [&](const ovm::Scenario& s) { return cli.run(s, out_dir, remote); };
  program.write = ovm::atlas::write_atlas;
  return ovm::proof_main(argc, argv, program);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args = box_is_scenario(argc, argv);
  argc = static_cast<int>(args.size());
  argv = args.data();
  const bool use_mpi = has_flag(argc, argv, "--mpi");
#ifdef OVM_HAVE_MPI
  std::unique_ptr<ovm::atlas::Remote> remote;
  if (use_mpi) {
    ovm::mpi::init(&argc, &argv);
    if (ovm::mpi::rank() > 0) {
      ovm::check_rounding();
      ovm::atlas::mpi::worker_loop();
      ovm::atlas::mpi::finish();
      return 0;
    }
    remote = ovm::atlas::mpi::remote();
  }
  if (!use_mpi && !lone_process()) return ovm::kExitBadInput;
  const int rc = run_certify_atlas(argc, argv, remote.get());
  if (use_mpi) ovm::atlas::mpi::finish();
  return rc;
#else
  if (use_mpi) {
    std::cerr << "certify-atlas: --mpi: this build has no MPI (install libopenmpi-dev and "
                 "openmpi-bin, then configure again)\n";
    return ovm::kExitBadInput;
  }
  if (!lone_process()) return ovm::kExitBadInput;
  return run_certify_atlas(argc, argv, nullptr);
#endif
}
