// check-rare: the rare events of the small-noise regime estimated by adaptive multilevel
// splitting (ams.hpp), validated against brute-force Monte Carlo where both work, beside the
// rigorous small-noise bounds (small_noise.hpp), with eps^2 log P against the rate bound, a
// time-step study and the quasi-potential section (rare_barrier.hpp). Sampling never proves:
// verdicts are "consistent", "refuted" or "inconclusive".
#pragma once

#include <cstdint>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/simulation/ams.hpp"

namespace ovm {

struct RareOptions {
  std::vector<double> eps = {0.8, 0.6, 0.5, 0.4, 0.3};
  double L = 2.5;
  double dt = 5e-4;
  std::vector<ams::Event> events = {ams::Event::exceedance, ams::Event::near_collision};
  std::vector<double> r;     // near-collision thresholds; empty: {0.5 x0, phi_lower/2}
  double time_weight = 0.3;  // exceedance: AMS coordinate H + time_weight * t (simple only)
  bool cost_to_go = true;    // AMS coordinate -V (cost_to_go.hpp); false: the simple ones
  int particles = 100;
  int replicas = 32;
  std::uint64_t seed = 20240601;
  int threads = 2;
  std::uint64_t mc_paths = 100000;  // brute force for every cell with eps >= mc_eps_min
  double mc_eps_min = 0.6;
  std::vector<double> dt_study;  // extra step sizes for the time-step study (none: skipped)
  std::vector<double> dt_study_eps = {0.8, 0.4};
  bool rates = true;  // the minimum-action rate of each event (a few seconds each)
  double level = 0.95;
  bool progress = false;
};

// Ranges (throws BadInput naming the option); each event at most once.
void validate_rare_options(const RareOptions& o, const Scenario& s);

// The claims of the part, each with the claims it uses (claim_graph.hpp).
std::vector<ClaimDecl> rare_claim_decls();

Certificate check_rare(const Scenario& s, const RareOptions& o);

}  // namespace ovm
