// The pathwise SDE module (DESIGN.md, "A pathwise SDE module"): simulates E:initial_stochastic
//   dX = Y dt,  dY = B_2(X, Y) dt - eps dW
// and records the stopping times the stochastic claims are about. Separate from the provers:
// nothing here proves anything; check-stochastic turns counts into confidence intervals.
//
// Schemes (each drift is the model template of model.hpp, evaluated on double packets):
//  - xu (default): MATH.md's structural identity U = Y + alpha X - beta/X, with
//    dU = -P'(X) dt - eps dW and dX/dt = U - alpha X + beta/X. Explicit in U, implicit in X:
//    (1 + alpha dt) X_{n+1}^2 - (X_n + dt U_{n+1}) X_{n+1} - beta dt = 0 has exactly one
//    positive root, so X > 0 by construction, and Y_{n+1} = (X_{n+1} - X_n)/dt.
//  - naive: explicit Euler-Maruyama on (X, Y) with B (E:B_dynamic); the baseline whose false
//    collisions (X <= 0, impossible for the SDE) the report shows.
//  - regularised: explicit Euler-Maruyama on (X, Y) with B^(delta) (section 3), for
//    P:consistency and tau^{eps,delta}.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "ovm/arithmetic/simd_dispatch.hpp"
#include "ovm/model/params.hpp"

namespace ovm::sde {

enum class Scheme { xu, naive, regularised };
std::string scheme_name(Scheme s);             // "default", "naive", "regularised"
Scheme parse_scheme(const std::string& name);  // throws BadInput

// MATH.md, structural identity: U = Y + alpha X - beta/X.
template <class P, class S>
S U_of(const Params<P>& p, const S& x, const S& y) {
  return y + p.alpha * x - p.beta / x;
}

// r(m) = (-m + sqrt(m^2 + 4 alpha beta)) / (2 alpha), the root of alpha r - beta/r = -m
// (computed without cancellation). Pathwise floor: min_{s<=t} X_s >= min{x0, r(max -U)}.
double floor_r(const Params<double>& p, double m);

// The thresholds of the stopping times.
struct Levels {
  double h_exceed = 0;     // tau^H: first time H > h_exceed (= h0 + 1)
  double x_danger = 0;     // tau^D: first time X < x_danger (= phi_lower / 2)
  double x_near = 0;       // first time X < r, for a user-given r (0: not tracked)
  double agree_delta = 0;  // exit of agree_delta = [2 delta, inf) x [-1/(2 delta), 1/(2 delta)]
};
// h0 + 1, phi_lower/2, no r, agree_{delta_bar}; all from the model templates on double.
Levels default_levels(const Params<double>& p);

struct Config {
  Params<double> p;  // a point (for a box: its centre)
  Scheme scheme = Scheme::xu;
  double eps = 0.1;
  double dt = 1e-3;
  std::int64_t steps = 1000;  // horizon steps * dt
  double delta = 0;           // the delta of B^(delta) (scheme regularised)
  std::uint64_t seed = 1;
  // Brownian increments per step: dW over a step is the sum of `refine` increments on the grid
  // dt/refine, so runs with (dt, refine) and (dt/refine, 1) are driven by the same path.
  int refine = 1;
  bool bridge = true;  // Brownian-bridge correction of tau^H between grid points
  // Skip the exact H where a convex bound of P proves that no crossing can be recorded; the
  // results are bitwise the same as without (a speed switch, tested).
  bool screen_H = true;
  Levels levels;
  // The kernel's instruction set (simd_dispatch.hpp): every variant gives the same bits on every
  // path; automatic takes OVM_KERNEL from the environment if set, else the widest the CPU has.
  simd::Isa isa = simd::Isa::automatic;
};

// The variant simulate runs for `isa` (generic where the CPU lacks the one asked for); throws
// BadInput for an OVM_KERNEL other than automatic, generic, avx2 or avx512.
simd::Isa resolve_kernel(simd::Isa isa);
simd::Isa parse_isa(const std::string& name);  // automatic, generic, avx2, avx512; or BadInput

// Step indices n >= 1: the event was first seen in the step (t_{n-1}, t_n], t_n = n dt;
// -1: not within the horizon. X is differentiable in time, so its thresholds are checked at
// grid points; H carries noise, so tau^H also counts a crossing between grid points with the
// Brownian-bridge probability exp(-2 (c - H_{n-1})(c - H_n) / (eps^2 Y_{n-1}^2 dt)), H's local
// diffusion coefficient being -eps Y.
struct PathResult {
  std::int64_t n_H = -1;          // tau^H
  std::int64_t n_D = -1;          // tau^D
  std::int64_t n_r = -1;          // first X < r
  std::int64_t n_agree = -1;      // tau^{eps,delta}: exit of agree_delta
  std::int64_t n_collision = -1;  // X <= 0 or not a number: only a wrong scheme reports one
  double x_min = 0;               // min over the grid of X (up to a collision)
  double m_max = 0;               // max over the grid of -U
  double x_end = 0, y_end = 0, u_end = 0;
  // min over the steps n where X_n is a new running minimum of alpha X_n - beta/X_n +
  // max_{k<=n}(-U_k): >= 0 is the pathwise floor X_n >= r(max -U) (U units).
  double floor_slack = 0;
  bool floor_ok = true;  // the floor held at every new minimum and at the end
};

// Simulates paths [0, paths) on `threads` threads. Path i uses the random stream keyed by
// (seed, i) alone, so the result is identical for every thread count. `done` (optional)
// counts finished paths, for progress lines.
std::vector<PathResult> simulate(const Config& c, std::uint64_t paths, int threads,
                                 std::atomic<std::uint64_t>* done = nullptr);

// The grid values X_n, Y_n (n = 0..steps) of paths first .. first + count - 1, computed by the
// same kernel as simulate (so with the same results).
struct Trajectory {
  std::vector<double> x, y;
  PathResult result;
};
std::vector<Trajectory> trajectories(const Config& c, std::uint64_t first, std::uint64_t count);

// Whether path steps count an event before L: n in [1, steps_for(L)].
std::int64_t steps_for(double L, double dt);
inline bool before(std::int64_t n, std::int64_t limit) {
  return n >= 1 && n <= limit;
}

}  // namespace ovm::sde
