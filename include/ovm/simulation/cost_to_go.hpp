// The finite-horizon cost to go of a rare event (issue 10's reaction coordinate for AMS): for the
// controlled scheme, where the Brownian increment eps dW of a step of length D is replaced by
// c D,
//   V(t, x, y) = inf over controls of (1/2) sum_k c_k^2 D,  the event reached by L,
// computed backward by dynamic programming on a grid of (x, y) with levels t_k = k D:
//   V(t_k, z) = min_c [c^2 D / 2 + V(t_{k+1}, F_D(z, c))],  V = 0 in the event's set,
// F_D the (X, U) step of sde.hpp with time step D (explicit in U, implicit in X). The committor
// of the state behaves like exp(-V/eps^2) as eps -> 0 (Freidlin-Wentzell), so -V orders states
// by their chance to reach the event in the time left, as AMS wants: the energy H ignores the
// time left and the dissipation on the way, which made the exceedance estimates heavy-tailed.
//
// V is numerical (grid, control search, interpolation): it only chooses where AMS splits,
// which any function of (n, state) may do without bias. V(0, x0, y0) is a second estimate of the
// rate I_L, beside the minimum-action method of action.hpp.
#pragma once

#include <cstdint>
#include <vector>

#include "ovm/simulation/ams.hpp"

namespace ovm::ams {

struct CostToGoGrid {
  int nx = 121, ny = 121;  // grid nodes in x and in y
  int levels = 100;        // time levels over [0, L]
};

class CostToGo {
 public:
  // The event and horizon of c (its eps, particles and replicas play no part).
  CostToGo(const Config& c, int threads, const CostToGoGrid& g = {});

  // V at time t in [0, L] (linear in t between levels; in the last level V(t_{K-1}) grows as
  // D / (L - t) like the cost of a Brownian push), (x, y) clamped to the grid.
  double value(double t, double x, double y) const;
  double at_start() const;

  double x_lo() const { return x_lo_; }
  double x_hi() const { return x_hi_; }
  double y_hi() const { return y_hi_; }

 private:
  double x_node(int i) const;
  double interpolate(int k, double x, double y) const;
  bool in_event(double x, double y) const;
  struct Node {
    double value, control;
  };
  void fill_level(int k, int threads, std::vector<double>& control);
  Node node_value(int k, int i, int j, double warm) const;
  double potential_table(double x) const;

  Config c_;
  CostToGoGrid g_;
  double D_;                     // L / levels
  double x_lo_, x_hi_, y_hi_;    // the grid [x_lo, x_hi] x [-y_hi, y_hi]
  double hy_;                    // the y nodes' spacing
  std::vector<double> p_table_;  // P on a fine uniform grid of [x_lo, x_hi] (exceedance)
  std::vector<double> v_;        // V at the levels 0 .. levels, level-major, x-major
};

}  // namespace ovm::ams
