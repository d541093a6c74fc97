// The cost to go of a rare event (issue 10): the AMS reaction coordinate and the
// large-deviation rates. For the controlled scheme, where the Brownian increment eps dW of a
// step of length D is replaced by c D,
//   V(t, x, y) = inf over controls of (1/2) sum_k c_k^2 D,  the event reached by L,
// computed backward by dynamic programming on a grid of (x, y) with levels t_k = k D:
//   V(t_k, z) = min_c [c^2 D / 2 + V(t_{k+1}, F_D(z, c))],  V = 0 in the event's set,
// F_D the (X, U) step of sde.hpp with time step D (explicit in U, implicit in X). The committor
// of the state behaves like exp(-V/eps^2) as eps -> 0 (Freidlin-Wentzell), so -V orders states
// by their chance to reach the event in the time left, as AMS wants: the energy H ignores the
// time left and the dissipation on the way, which made the exceedance estimates heavy-tailed.
// With no horizon, the fixed point of the same step from the equilibrium (x_inf, 0) is the
// quasi-potential barrier W of the event.
//
// All of it is numerical (grid, control search, interpolation): V only chooses where AMS
// splits, which any function of (n, state) may do without bias; V(0, x0, y0) and W are
// estimates of rates, beside the minimum-action method of action.hpp, not proofs.
#pragma once

#include <cstdint>
#include <vector>

#include "ovm/simulation/ams.hpp"

namespace ovm::ams {

struct CostToGoGrid {
  int nx = 121, ny = 121;  // grid nodes in x and in y
  int levels = 100;        // time levels over [0, L] (the step D = L/levels)
};

// The grid of an event, the controlled step and one step of dynamic programming on it.
class ValueGrid {
 public:
  ValueGrid(const Config& c, const CostToGoGrid& g, double D);

  struct Best {
    double value, control;
  };
  std::size_t nodes() const {
    return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  }
  double D() const { return D_; }
  bool in_event(double x, double y) const;
  double interpolate(const double* slab, double x, double y) const;  // clamped to the grid
  // min over c of c^2 D/2 + V(F_D(z, c)), V = `next` off the event's set, 0 on it, by a coarse
  // search, golden section and the candidate `warm`, and the c that attains it.
  Best best(const double* next, double x, double y, double warm) const;
  // F_D(z, c) for z = (x, y): its x returned, its y in *yn.
  double step_to(double x, double y, double c, double* yn) const;
  // out = the update of next at every node; control: the warm controls in, the best out.
  void update(const double* next, double* out, std::vector<double>& control, int threads) const;
  // The values before the first update: 0 on the event's set, the cap off it.
  std::vector<double> terminal() const;

  double x_lo() const { return x_lo_; }
  double x_hi() const { return x_hi_; }
  double y_hi() const { return y_hi_; }

 private:
  double x_node(int i) const;
  double x_coordinate(double x) const;
  double potential_table(double x) const;

  Config c_;
  int nx_, ny_;
  double D_;
  bool log_x_ = false;           // x nodes uniform in log x (else in sqrt(x - x_lo))
  double x_lo_, x_hi_, y_hi_;    // the grid [x_lo, x_hi] x [-y_hi, y_hi]
  double hy_;                    // the y nodes' spacing
  std::vector<double> p_table_;  // P on a fine uniform grid of [x_lo, x_hi] (exceedance)
};

class CostToGo {
 public:
  // The event and horizon of c (its eps, particles and replicas play no part).
  CostToGo(const Config& c, int threads, const CostToGoGrid& g = {});

  // V at time t in [0, L] (linear in t between levels; in the last level V(t_{K-1}) grows as
  // D / (L - t) like the cost of a Brownian push), (x, y) clamped to the grid. Where the state
  // is in the event's set V interpolates nodes of value 0; the simulation decides the event.
  double value(double t, double x, double y) const;
  double at_start() const;
  // The most likely path to the event from (x, y) at t = 0 to the grid: at each level the
  // step of length D with the best control against the next level.
  struct Path {
    std::vector<double> t, x, y;
    bool reached = false;  // it ends in the event's set (else at L)
  };
  Path optimal_path(double x, double y) const;
  // Whether this V is the one of c's event: the same parameters, event, threshold and horizon.
  bool serves(const Config& c) const;
  // The largest value V takes (off the event's set at the horizon; a state with V = cap is
  // hopeless to the grid, and V(0, x0, y0) = cap says the grid cannot rank the start).
  static double cap();
  // Whether a value is at the cap, within 1e-4 of it (the value iteration approaches the cap
  // from below where the grid cannot rank a state).
  static bool at_cap(double v);

  double x_lo() const { return grid_.x_lo(); }
  double x_hi() const { return grid_.x_hi(); }
  double y_hi() const { return grid_.y_hi(); }

 private:
  const double* slab(int k) const {
    return v_.data() + static_cast<std::size_t>(k) * grid_.nodes();
  }

  Config c_;
  int levels_;
  ValueGrid grid_;
  std::vector<double> v_;  // V at the levels 0 .. levels, level-major, x-major
};

// The quasi-potential barrier W of the event from the equilibrium (x_inf, 0), as the cost to go
// V_T(x_inf, 0) with a horizon T long against the relaxation time (V_T decreases to W as T
// grows: an upper estimate up to the grid), by the dynamic programming of CostToGo with steps
// of length D, two levels kept at a time.
struct QuasiPotential {
  double W = 0;
  double T = 0;
  double tail_change = 0;  // V_{3T/4} - V_T at (x_inf, 0): how far from converged
};
QuasiPotential quasi_potential(const Config& c, int threads, double T = 20, double D = 0.05,
                               const CostToGoGrid& g = {});

}  // namespace ovm::ams
