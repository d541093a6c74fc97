// Shared by the rare-event tests: the default scenario's event (exceedance of h0 + 1, or X < r)
// over L = 2.5 with dt = 5e-4.
#pragma once

#include "ovm/model/model.hpp"
#include "ovm/simulation/ams.hpp"
#include "ovm/simulation/sde.hpp"

namespace ovm::test {

inline ams::Config default_event_config(ams::Event e, double r) {
  ams::Config c;
  c.p = make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  c.event = e;
  c.dt = 5e-4;
  c.steps = sde::steps_for(2.5, c.dt);
  c.h_exceed = h0(c.p) + 1.0;
  c.r = r;
  return c;
}

}  // namespace ovm::test
