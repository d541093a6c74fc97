// check-rare's quasi-potential section (issue 10): the barrier W of each event from the
// equilibrium (x_inf, 0) by dynamic programming (cost_to_go.hpp) and by the minimum-action
// method (action.hpp) started there, the rigorous lower bracket where one is proved
// (exceedance: 2 alpha (h0 + 1), derivation (a) of stochastic.md read from the equilibrium),
// and the mean time to the event from the equilibrium by brute force at the noise levels where
// it is observable, against exp(W/eps^2). Numerical and sampled: nothing here is a proof.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/simulation/action.hpp"
#include "ovm/simulation/cost_to_go.hpp"

namespace ovm {

// The mean time to the event from (x_inf, 0) at one eps: `paths` paths of T_max, censored at
// T_max; under the exponential law of a small-noise exit time, the rate's MLE is events over
// the total time observed and the Garwood interval is exact.
struct ExitTimeRow {
  double eps = 0, dt = 0, T_max = 0;
  std::uint64_t paths = 0, events = 0;
  double exposure = 0;                // sum over paths of min(tau, T_max)
  double mean = 0, lo = 0, hi = 0;    // E tau and its 95% interval (hi = inf without events)
  std::uint64_t events_before_L = 0;  // paths with tau < L_eq (the AMS rows' horizon)
  // The exponential law's 1 - exp(-L_eq / mean) inside the 99% Clopper-Pearson interval of
  // that fraction (where it is not, the start-up or the relaxation is not negligible, and the
  // interval is not to be trusted).
  bool exponential_fits = true;
};

// P(tau < L_eq) from the equilibrium by AMS with the cost to go of that horizon; where brute
// force runs at the same eps (the exit-time paths), its fraction of paths with tau < L_eq.
// For small eps, P(tau < L_eq) is about L_eq / E tau, so eps^2 log P -> -W.
struct EquilibriumAmsRow {
  double eps = 0, L = 0;
  ams::Estimate a;
  bool mc = false;
  std::uint64_t mc_events = 0, mc_paths = 0;
  double mc_lo = 0, mc_hi = 0;  // Clopper-Pearson 95%
};

struct BarrierRow {
  ams::Event event;
  bool skipped = false;  // the equilibrium lies in the event's set (r >= x_inf): no barrier
  double r = 0;
  std::string r_name;
  ams::QuasiPotential dp;  // W by dynamic programming, and its path
  ldp::ActionResult mam;   // the minimum-action path from the equilibrium, horizon dp.T
  double lower = 0;        // the rigorous lower bracket of W (0: none)
  std::vector<ExitTimeRow> exit_times;
  std::vector<EquilibriumAmsRow> ams_rows;
  ams::CostToGo::Path path;    // the most likely path from the equilibrium, horizon L_eq
  std::string ams_coordinate;  // of the AMS rows: "cost-to-go", or "simple" at the grid's cap
  std::vector<double> curve_x, curve_y;  // exceedance: the level curve H = h0 + 1, closed
};

struct BarrierTarget {
  ams::Event event;
  double r;  // near collision
  std::string r_name;
};

// p: the scenario's point (its start sets h0); lower: the brackets of the targets, in order.
std::vector<BarrierRow> rare_barriers(const Params<double>& p,
                                      const std::vector<BarrierTarget>& targets,
                                      const std::vector<double>& lower, std::uint64_t seed,
                                      int threads, bool progress);

std::string barriers_markdown(const std::vector<BarrierRow>& rows);

// A minimum action for a table beside the rigorous bracket `lower`: "did not reach the event"
// when the path's end misses it (exceedance: H below h0 + 1 by more than 1e-2), and marked when
// it lies below the bracket (then it is wrong).
std::string md_minimum_action(const ldp::ActionResult& a, double lower);
nlohmann::json barriers_json(const std::vector<BarrierRow>& rows);

// rare.json and rare.md, with the figures of the exit paths over the phase plane and of log E tau
// against 1/eps^2 when there are barrier rows (gnuplot; a missing gnuplot is said in rare.md).
void write_rare(const Certificate& c, const std::filesystem::path& dir);

}  // namespace ovm
