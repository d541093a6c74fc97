// Adaptive multilevel splitting (AMS) for the rare events of the small-noise regime (issue 10):
// P(tau^H < L) and P(min_{t<=L} X_t < r), with -V of cost_to_go.hpp as reaction coordinate
// (Config::cost_to_go) or the simple ones (H plus a time weight; a time-aware function of U),
// on the default (X, U) scheme of sde.hpp (the same step, in scalar form).
//
// The algorithm is the generalized AMS of Brehier, Gazeau, Goudenege, Lelievre and Rousset
// (Ann. Appl. Probab. 26, 2016) on the Markov chain (n, X_n, U_n): N particles; a particle's
// score is the maximum of the coordinate xi over its grid points up to the step count of L
// (+inf once the event is seen); at each iteration every particle whose score is <= the
// current minimum level is killed (K of them, ties included) and replaced by a copy of a
// survivor drawn uniformly, cut at the survivor's first grid point with xi above the level and
// continued with fresh noise. The estimate prod_j (1 - K_j/N) at the iteration where every
// particle has seen the event is unbiased (their Theorem 4.1). Confidence intervals come from
// independent replicas (Student t on the replica estimates), not from an asymptotic
// within-run variance formula.
//
// Reproducible bit for bit: the noise of a particle's segment is the Philox stream keyed by
// (seed, replica, branch), its purpose by the stream tag, and the survivor draws by a stream of
// their own keyed by (seed, replica); a replica runs on one thread, so the results are the
// same for any thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ovm/model/params.hpp"

namespace ovm::ams {

enum class Event { exceedance, near_collision };
class CostToGo;                         // cost_to_go.hpp
std::string event_name(Event e);        // "exceedance", "near-collision"
Event parse_event(const std::string&);  // throws BadInput

struct Config {
  Params<double> p;
  Event event = Event::exceedance;
  double eps = 0.5;
  double dt = 5e-4;
  std::int64_t steps = 5000;  // the horizon L = steps dt
  double h_exceed = 0;        // exceedance: H > h_exceed (h0 + 1)
  double r = 0;               // near collision: X < r
  bool bridge = true;         // exceedance: Brownian-bridge crossings between grid points
  double time_weight = 0.3;   // exceedance: the reaction coordinate is H + time_weight * t
  // When set, the reaction coordinate of either event is -V, V this cost to go of the same
  // event and horizon, plus 1e-9 times the simple coordinate, which orders the states where V
  // is flat (at its cap); the simple coordinates above otherwise.
  std::shared_ptr<const CostToGo> cost_to_go;
  int particles = 100;
  int replicas = 32;
  std::uint64_t seed = 20240601;
  std::uint64_t max_iterations = 100000000;  // per replica; beyond it the replica fails
};
// Ranges: eps, dt > 0 finite, steps >= 1, particles >= 2, 2 <= replicas <= 1e6, r in (0, x0)
// for near collision; throws BadInput naming the option.
void validate(const Config& c);

struct Replica {
  double estimate = 0;           // prod (1 - K_j/N), 0 on extinction
  std::uint64_t iterations = 0;  // kill-and-branch steps
  std::uint64_t path_steps = 0;  // time steps simulated (the cost)
  bool extinct = false;          // all particles killed at once (estimate 0)
  bool capped = false;           // max_iterations reached (not an estimate)
};

// A capped replica has no estimate: counting it as 0 would bias the mean down without saying
// so. With capped replicas the mean and lo (capped ones as 0) are only lower estimates, hi is
// +inf and lower_only is set: the interval [lo, inf) is the honest statement.
struct Estimate {
  std::vector<Replica> replicas;
  double mean = 0, sd = 0;  // of the replica estimates
  double lo = 0, hi = 0;    // Student t interval for the mean, at `level`
  double level = 0.95;
  double rel_halfwidth = 0;  // (hi - lo)/(2 mean), inf when mean = 0 or lower_only
  std::uint64_t capped = 0;  // replicas that reached max_iterations
  bool lower_only = false;   // capped > 0
  // Every replica extinct: the mean is 0 and unbiased, but the replicas say nothing of its
  // spread, so there is no interval (lo = 0, hi = +inf), never [0, 0].
  bool all_extinct = false;
  // The largest replica estimate over their sum: near 1, one replica carries the mean (a
  // heavy-tailed replica law), and the Student t interval is not to be trusted.
  double largest_share = 0;
  std::uint64_t path_steps = 0;
  double seconds = 0;      // wall time
  double cpu_seconds = 0;  // processor time of the process meanwhile (all threads)
};

// Runs replicas [0, c.replicas) on `threads` threads.
Estimate estimate(const Config& c, int threads, double level = 0.95);

// One replica, alone (the estimate is a pure function of (c, replica)).
Replica run_replica(const Config& c, std::uint64_t replica);

// The Philox stream of segment `branch` of a replica (the initial particles are branches
// 0 .. N-1): path ids with the top bit set never meet check-stochastic's (below 2^63).
std::uint64_t segment_id(std::uint64_t replica, std::uint64_t branch);

// The grid points of a particle from the start on the stream `id`, up to the horizon or the
// event, by the step the replicas use (one lane at a time, simd_scalar.hpp): the packet kernel
// of sde.hpp on the same stream gives the same bits (tested).
struct GridPoint {
  std::int64_t n;
  double x, y;
};
std::vector<GridPoint> segment_path(const Config& c, std::uint64_t id);

}  // namespace ovm::ams
