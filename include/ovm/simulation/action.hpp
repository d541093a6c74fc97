// The Freidlin-Wentzell rate of the rare events at a fixed horizon, by a minimum-action method
// (issue 10, stretch). The noise acts on y only, so the action is degenerate: over paths with
// x' = y it is S_T[x] = (1/2) int_0^T (x'' - B_2(x, x'))^2 dt, and
//   lim_{eps -> 0} eps^2 log P(event before L) = -I_L,   I_L = inf_{T <= L} inf_x S_T[x]
// over paths from (x0, y0) that reach the event's set at T (H = h_exceed, or x = r); the
// contraction principle from Schilder's theorem gives this LDP, B being smooth on x > 0.
// The minimisation is numerical (a discretised action, L-BFGS, a scan over T): an upper
// estimate of I_L, not a proof; the rigorous lower brackets come from small_noise.hpp.
#pragma once

#include <vector>

#include "ovm/model/params.hpp"
#include "ovm/simulation/ams.hpp"

namespace ovm::ldp {

struct ActionResult {
  double action = 0;            // the minimal discretised action I_L (upper estimate)
  double T = 0;                 // the hitting time of the minimiser (from the scan)
  double violation = 0;         // exceedance: h_exceed - H at the end (penalty residual)
  std::vector<double> t, x, y;  // the minimising path
  int iterations = 0;
};

// The event of c (exceedance: H > c.h_exceed; near collision: X < c.r) from (x0, y0) by
// c.steps * c.dt; `nodes` grid intervals per path.
ActionResult minimum_action(const ams::Config& c, int nodes = 150);

}  // namespace ovm::ldp
