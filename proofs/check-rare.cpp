// check-rare: rare-event probabilities of the small-noise regime by adaptive multilevel
// splitting, validated against brute force, beside the rigorous small-noise bounds.
#include <sstream>

#include "ovm/certificates/rare.hpp"
#include "ovm/io/cli.hpp"

int main(int argc, char** argv) {
  std::string eps, r, events, dt_study, dt_study_eps;
  double L = 0, dt = 0, mc_eps_min = 0, time_weight = 0;
  long long particles = 0, replicas = 0, threads = 0, mc_paths = -1;
  std::string seed;
  bool skip_rate = false;
  CLI::App* app = nullptr;
  ovm::RareOptions options;

  ovm::ProofProgram program;
  program.name = "check-rare";
  program.description =
      "Rare events of the small-noise regime by adaptive multilevel splitting (AMS, never a "
      "proof): P(tau^H < L) (energy exceedance) and P(min X < r before L) (near collision) on "
      "the default (X, U) scheme, with Student t intervals over independent replicas, brute-force "
      "Monte Carlo beside them where it sees the event, the rigorous small-noise bounds of "
      "check-stochastic, the cost, and an optional time-step study. Writes OUT/rare.json and "
      "OUT/rare.md; a refuted bound or an AMS interval that misses brute force's is a "
      "refutation.";
  program.add_options = [&](CLI::App& a) {
    app = &a;
    a.add_option("--eps", eps, "noise strengths, comma-separated (default 0.8,0.6,0.5,0.4,0.3)");
    a.add_option("--L", L, "horizon, a multiple of --dt (default 2.5)");
    a.add_option("--dt", dt, "time step (default 5e-4)");
    a.add_option("--event", events,
                 "exceedance, near-collision or both, comma-separated (default both)");
    a.add_option("--r", r,
                 "near-collision thresholds, comma-separated (default x0/2 and "
                 "phi_lower/2)");
    a.add_option("--particles", particles, "AMS particles per replica (default 100)");
    a.add_option("--time-weight", time_weight,
                 "exceedance: the AMS coordinate is H + this * t (default 0.3)");
    a.add_option("--replicas", replicas, "independent AMS replicas per cell (default 32)");
    a.add_option("--mc-paths", mc_paths,
                 "brute-force paths for the cells with eps >= --mc-eps-min (default 100000; 0: "
                 "none)");
    a.add_option("--mc-eps-min", mc_eps_min, "smallest eps with brute force (default 0.6)");
    a.add_option("--dt-study", dt_study,
                 "extra step sizes for the time-step study, comma-separated (default none)");
    a.add_option("--dt-study-eps", dt_study_eps, "eps of the time-step study (default 0.8,0.4)");
    a.add_flag("--skip-rate", skip_rate, "skip the minimum-action rate of each event");
    a.add_option("--seed", seed, "seed of the Philox streams");
    a.add_option("--threads", threads, "worker threads (results do not depend on it; default 2)");
  };
  program.validate = [&](const ovm::Scenario& s) {
    if (app->count("--eps")) options.eps = ovm::parse_number_list(eps, "--eps");
    if (app->count("--L")) options.L = L;
    if (app->count("--dt")) options.dt = dt;
    if (app->count("--event")) {
      options.events.clear();
      std::stringstream in(events);
      std::string item;
      while (std::getline(in, item, ',')) {
        if (item == "both") {
          options.events = {ovm::ams::Event::exceedance, ovm::ams::Event::near_collision};
        } else {
          options.events.push_back(ovm::ams::parse_event(item));
        }
      }
    }
    if (app->count("--r")) options.r = ovm::parse_number_list(r, "--r");
    auto count = [&](const char* name, long long v, long long lo, long long hi) {
      if (v < lo || v > hi) {
        throw ovm::BadInput(std::string(name) + ": expected " + std::to_string(lo) + " .. " +
                            std::to_string(hi));
      }
      return v;
    };
    if (app->count("--particles")) {
      options.particles = static_cast<int>(count("--particles", particles, 2, 1000000));
    }
    if (app->count("--replicas")) {
      options.replicas = static_cast<int>(count("--replicas", replicas, 2, 1000000));
    }
    if (app->count("--threads")) {
      options.threads = static_cast<int>(count("--threads", threads, 1, 256));
    }
    if (app->count("--mc-paths")) {
      options.mc_paths = static_cast<std::uint64_t>(count("--mc-paths", mc_paths, 0, 100000000));
    }
    if (app->count("--mc-eps-min")) options.mc_eps_min = mc_eps_min;
    if (app->count("--time-weight")) options.time_weight = time_weight;
    if (app->count("--dt-study")) options.dt_study = ovm::parse_number_list(dt_study, "--dt-study");
    if (app->count("--dt-study-eps")) {
      options.dt_study_eps = ovm::parse_number_list(dt_study_eps, "--dt-study-eps");
    }
    if (app->count("--seed")) options.seed = ovm::parse_seed(seed);
    options.rates = !skip_rate;
    options.progress = app->count("--quiet") == 0;
    ovm::validate_rare_options(options, s);
  };
  program.run = [&](const ovm::Scenario& s) { return ovm::check_rare(s, options); };
  return ovm::proof_main(argc, argv, program);
}
