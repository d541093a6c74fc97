// A proved trapping band around the y-nullcline, crossed in a few interval evaluations where
// the validated integrator would crawl (the near-collision phase of certify-flow).
//
// Near collision, dy/dt = -P'(x) - b y with b = alpha + beta/x^2 relaxes y at the rate b (up to
// 10^4 at x = 0.01) onto the nullcline y = n(x) = -P'(x)/b (flow_model.hpp, y_nullcline), and the
// solution then creeps along it for a long time: explicit Taylor steps are held to b h of a few
// units by the stiffness (about 10^5 steps from (0.01, -3)). Instead, on a slab X = [a, c] of
// 0 < x < x_inf, where n > 0, take the band
//     T = {(x, y) : x in X, (1 - eps) n(x) <= y <= (1 + eps) n(x)}.
// On its upper edge dy/dt = -eps b n and d/dt[(1 + eps) n(x)] = (1 + eps)^2 n'(x) n; on the lower
// edge dy/dt = eps b n and d/dt[(1 - eps) n(x)] = (1 - eps)^2 n' n. So the flow points strictly
// into T on both edges when eps b > (1 + eps)^2 |n'| on X (proved with interval arithmetic,
// n and n' from an order-1 jet of the model's P'). In T, y > 0, so x increases strictly and the
// solution leaves T only through x = c, with y in n(c) (1 + [-eps, eps]), after a time in
// (c - x_entry) / Y, Y = n(X) (1 + [-eps, eps]) (dt = dx / y). eps may vary along the band
// (linear on each slab, continuous from slab to slab; the inequality then has a term for the
// edges' turn, flow_band.cpp), so a wide entry (a box of initial data) narrows within a slab
// or two; the band ends where it cannot be narrower than eps_max or the flow is no longer
// stiff. The exit box is thin in x (x = c): the spread of a box along the nullcline becomes a
// spread in time.
#pragma once

#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/model/params.hpp"
#include "ovm/provers/ode.hpp"

namespace ovm {

struct BandSlab {
  Interval x;         // the slab [a, c]
  double eps = 0;     // the band's relative half-width at c
  ode::Box<2> over;   // (x, y) while the solution is in the slab
  ode::Box<2> exit;   // (x, y) where it leaves the slab (x = c)
  Interval duration;  // the time it spends in the slab
};

struct TrappingBand {
  std::vector<BandSlab> slabs;  // empty: the entry box does not lie in a proved band
  double eps_entry = 0;         // the relative half-width at the first slab's left end
  Interval duration;            // the time from entry to the last slab's exit
  std::string why;              // why the band ends (or why there is none)
};

struct BandOptions {
  double growth = 1.02;    // c = a * growth
  double eps_entry = 0.5;  // the widest band at the entry (relative)
  double eps_max = 5e-2;   // the band ends where it cannot be narrower than this
  double stiff = 20;       // only while b > stiff * (alpha + beta/x_inf^2)
  int max_slabs = 4000;
};

// Whether an (x, y) box is worth a band: y > 0, x < x_inf/2, stiff there (a cheap test).
bool band_worthwhile(const Params<Interval>& p, const ode::Box<2>& entry,
                     const BandOptions& options = {});

// The band that the solutions from every point of the (x, y) box `entry` follow.
TrappingBand trapping_band(const Params<Interval>& p, const ode::Box<2>& entry,
                           const BandOptions& options = {});

}  // namespace ovm
