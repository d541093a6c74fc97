// check-stochastic: the paper's stochastic claims (T:Hbounded, P:longcollision, T:main,
// P:consistency) checked empirically on simulated paths, with Clopper-Pearson intervals beside
// the explicit bounds. Sampling never proves: verdicts are "consistent" or "refuted" (the
// interval lies wholly above the bound).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/params.hpp"
#include "ovm/simulation/sde.hpp"

namespace ovm {

struct StochasticOptions {
  std::vector<double> eps;  // noise strengths
  std::vector<double> L;    // horizons (multiples of dt)
  std::uint64_t paths = 4000;
  double dt = 5e-4;
  sde::Scheme scheme = sde::Scheme::xu;
  std::uint64_t seed = 20240601;
  int threads = 2;
  double level = 0.95;    // confidence level of the intervals
  double r = 0;           // > 0: also estimate P(first X < r before L) (no bound)
  bool progress = false;  // a progress line on stderr
};

// The defaults, then the scenario's optional keys "eps", "L" (lists) and "paths".
// Throws BadInput on malformed keys.
StochasticOptions stochastic_options(const Scenario& s);
// Checks ranges (eps, L, dt > 0 and finite, L a multiple of dt, paths >= 1, threads >= 1,
// r >= 0).
void validate_stochastic_options(const StochasticOptions& o);

// The flattened barrier phi (E:barrierdef) in floating point, from MATH.md's definitions
// (closed-form phi_dagger, smooth step rho): value and first two derivatives.
struct BarrierPoint {
  double phi, dphi, d2phi;
};
BarrierPoint barrier_phi(const Params<double>& p, double y);
// Grid estimates of sup |phi|, |phi'|, |phi''| on [-ybar, ybar] (floating point, not proved).
struct BarrierK {
  double K0, K1, K2;
};
BarrierK barrier_K_estimates(const Params<double>& p);

// Each claim is one function (claim_graph.hpp); stochastic_claim_decls() are their
// declarations (with "X<r", which a run has only with r > 0).
std::vector<ClaimDecl> stochastic_claim_decls();
Certificate check_stochastic(const Scenario& s, const StochasticOptions& o);
// The same, with the barrier certificate the part runs for its K (beside its simulations), so
// that certify-all need not run that one again.
struct StochasticParts {
  Certificate stochastic, barrier;
};
StochasticParts check_stochastic_with_barrier(const Scenario& s, const StochasticOptions& o);
// The default grid with the scenario's keys (the driver's entry).
Certificate check_stochastic_default(const Scenario& s);

// stochastic.json, stochastic.md and (when gnuplot is installed) stochastic.png.
void write_stochastic(const Certificate& c, const std::filesystem::path& dir);

}  // namespace ovm
