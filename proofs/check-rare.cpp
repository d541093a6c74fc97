// check-rare: rare-event probabilities of the small-noise regime by adaptive multilevel
// splitting, validated against brute force, beside the rigorous small-noise bounds.
#include <sstream>

#include "ovm/certificates/rare.hpp"
#include "ovm/certificates/rare_barrier.hpp"
#include "ovm/io/cli.hpp"

namespace {

// The options as given on the command line.
struct RareArgs {
  std::string eps, r, events, dt_study, dt_study_eps, coordinate;
  double L = 0, dt = 0, mc_eps_min = 0, time_weight = 0;
  long long particles = 0, replicas = 0, threads = 0, mc_paths = -1;
  std::string seed;
  bool skip_rate = false;
};

void add_rare_options(CLI::App& a, RareArgs& g) {
  a.add_option("--eps", g.eps, "noise strengths, comma-separated (default 0.8,0.6,0.5,0.4,0.3)");
  a.add_option("--L", g.L, "horizon, a multiple of --dt (default 2.5)");
  a.add_option("--dt", g.dt, "time step (default 5e-4)");
  a.add_option("--event", g.events,
               "exceedance, near-collision or both, comma-separated (default both)");
  a.add_option("--r", g.r,
               "near-collision thresholds, comma-separated (default x0/2 and "
               "phi_lower/2)");
  a.add_option("--particles", g.particles, "AMS particles per replica (default 100)");
  a.add_option("--coordinate", g.coordinate,
               "AMS reaction coordinate: cost-to-go (-V, V the cost to go of the event by "
               "dynamic programming) or simple (H + time weight * t; a Brownian estimate in U for "
               "near collision) (default cost-to-go)");
  a.add_option("--time-weight", g.time_weight,
               "exceedance with --coordinate simple: the AMS coordinate is H + this * t (default "
               "0.3)");
  a.add_option("--replicas", g.replicas, "independent AMS replicas per cell (default 32)");
  a.add_option("--mc-paths", g.mc_paths,
               "brute-force paths for the cells with eps >= --mc-eps-min (default 100000; 0: "
               "none)");
  a.add_option("--mc-eps-min", g.mc_eps_min, "smallest eps with brute force (default 0.6)");
  a.add_option("--dt-study", g.dt_study,
               "extra step sizes for the time-step study, comma-separated (default none)");
  a.add_option("--dt-study-eps", g.dt_study_eps, "eps of the time-step study (default 0.8,0.4)");
  a.add_flag("--skip-rate", g.skip_rate,
             "skip the rates: the minimum-action rate of each event and the quasi-potential "
             "section (barrier from the equilibrium, exit times; about a minute)");
  a.add_option("--seed", g.seed, "seed of the Philox streams");
  a.add_option("--threads", g.threads, "worker threads (results do not depend on it; default 2)");
}

// --event: a comma-separated list of exceedance, near-collision and both.
std::vector<ovm::ams::Event> parse_events(const std::string& text) {
  std::vector<ovm::ams::Event> events;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "both") {
      events = {ovm::ams::Event::exceedance, ovm::ams::Event::near_collision};
    } else {
      events.push_back(ovm::ams::parse_event(item));
    }
  }
  return events;
}

long long count_in(const char* name, long long v, long long lo, long long hi) {
  if (v < lo || v > hi) {
    throw ovm::BadInput(std::string(name) + ": expected " + std::to_string(lo) + " .. " +
                        std::to_string(hi));
  }
  return v;
}

// The options given on the command line in place of the defaults.
void apply_rare_options(const CLI::App& app, const RareArgs& g, ovm::RareOptions& o) {
  if (app.count("--eps")) o.eps = ovm::parse_number_list(g.eps, "--eps");
  if (app.count("--L")) o.L = g.L;
  if (app.count("--dt")) o.dt = g.dt;
  if (app.count("--event")) o.events = parse_events(g.events);
  if (app.count("--r")) o.r = ovm::parse_number_list(g.r, "--r");
  if (app.count("--particles")) {
    o.particles = static_cast<int>(count_in("--particles", g.particles, 2, 1000000));
  }
  if (app.count("--replicas")) {
    o.replicas = static_cast<int>(count_in("--replicas", g.replicas, 2, 1000000));
  }
  if (app.count("--threads"))
    o.threads = static_cast<int>(count_in("--threads", g.threads, 1, 256));
  if (app.count("--mc-paths")) {
    o.mc_paths = static_cast<std::uint64_t>(count_in("--mc-paths", g.mc_paths, 0, 100000000));
  }
  if (app.count("--mc-eps-min")) o.mc_eps_min = g.mc_eps_min;
  if (app.count("--time-weight")) o.time_weight = g.time_weight;
  if (app.count("--coordinate")) {
    if (g.coordinate != "cost-to-go" && g.coordinate != "simple") {
      throw ovm::BadInput("--coordinate " + g.coordinate + ": expected cost-to-go or simple");
    }
    o.cost_to_go = g.coordinate == "cost-to-go";
  }
  if (app.count("--dt-study")) o.dt_study = ovm::parse_number_list(g.dt_study, "--dt-study");
  if (app.count("--dt-study-eps")) {
    o.dt_study_eps = ovm::parse_number_list(g.dt_study_eps, "--dt-study-eps");
  }
  if (app.count("--seed")) o.seed = ovm::parse_seed(g.seed);
  o.rates = !g.skip_rate;
  o.progress = app.count("--quiet") == 0;
}

}  // namespace

int main(int argc, char** argv) {
  RareArgs args;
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
    add_rare_options(a, args);
  };
  program.validate = [&](const ovm::Scenario& s) {
    apply_rare_options(*app, args, options);
    ovm::validate_rare_options(options, s);
  };
  program.run = [&](const ovm::Scenario& s) { return ovm::check_rare(s, options); };
  program.write = ovm::write_rare;
  return ovm::proof_main(argc, argv, program);
}
