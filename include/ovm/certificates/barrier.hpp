// The barrier certificate (L:stochasticbarrier, E:philowerbound, E:lowerbarrier,
// E:barrierbounds, L:phiprops, E:phibarder, E:phibds): phi_dagger enclosed on [-ybar, ybar]
// by the validated integrator (ode.hpp) and independently by its closed form; the flattened
// barrier phi with certified bounds on phi, phi', phi''.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/provers/ode.hpp"
#include "ovm/provers/prover.hpp"

namespace ovm {

// phi_dagger on [-ybar, ybar] from the integrator, in s = y + ybar in [0, 2 ybar], next to the
// closed form on the same pieces. The state is (phi, alpha, beta) with alpha' = beta' = 0, so
// that Lohner's method tracks the dependence on the parameters; a parameter box is split
// into `split` pieces along each of x_dagger, alpha, beta that are not points, or with
// max_rel > 0 x_dagger into pieces no wider than max_rel relatively (geometric).
struct BarrierStep {
  int piece = 0;
  Interval s;                        // the step in s = y + ybar
  Interval enclosure, end;           // phi_dagger over the step and at its end (integrator)
  Interval closed_over, closed_end;  // the same from the closed form
};
struct BarrierEnclosure {
  bool ok = true;          // every piece reached s = (2 ybar).hi
  std::string diagnostic;  // the first failure
  int pieces = 0;
  std::vector<BarrierStep> steps;  // up to s = (2 ybar).hi, all pieces
  Interval at_ybar;                // phi_dagger(ybar): integrator, hull over the pieces
  Interval closed_at_ybar;         // phi_dagger(ybar) from the closed form
  bool overlap = true;             // every step: integrator and closed form intersect
  double max_width_ode = 0, max_width_closed = 0;  // at the step ends
};
BarrierEnclosure enclose_phi_dagger(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                                    int split = 4, const ode::Options& options = {},
                                    double max_rel = 0.0);

// The verdict of inf_{abs(y) <= ybar} phi_dagger(y) >= bound: phi_dagger is decreasing where
// every step enclosure has phi > 0 (f(phi) < 0), so the inf is phi_dagger(ybar), enclosed by
// the integrator and the closed form; inconclusive when the integration did not succeed.
Verdict verdict_inf_phi_dagger_ge(const Params<Interval>& p, const BarrierEnclosure& e,
                                  const Interval& bound);

// sup |g| over [lo, hi] by branch and bound, for g given by a box enclosure: `enclose(T)`
// contains g over T; the lower end comes from points m <= lb_max (so that it is attained).
// Boxes narrower than min_width are not split (over a parameter box lo and hi cannot meet).
using SupResult = MaximumResult;  // lo: |g| at a point, hi: proved bound
SupResult sup_abs(const std::function<Interval(const Interval&)>& enclose, double lo, double hi,
                  double lb_max, double rel_tol = 1e-9, long max_boxes = 200000,
                  double min_width = 0.0);

// sup |phi'| and sup |phi''| over the transition 0 <= y <= min(varpi, ybar), with t = y/varpi
// (mean value form from order-3 jets of phi_transition, intersected with
// transition_enclosure).
SupResult sup_transition(const Params<Interval>& p, const BarrierConstants<Interval>& b,
                         int derivative, double rel_tol = 1e-12);

// The barrier certificate; `options` set the validated integrator (order, tol, h_min). Each
// claim is one function (claim_graph.hpp); barrier_claim_decls() are their declarations.
std::vector<ClaimDecl> barrier_claim_decls();
Certificate certify_barrier(const Scenario& s, const ode::Options& options = {});

// barrier.json/.md plus the figure: barrier.gp, barrier-curves.dat, barrier-widths.dat and,
// when gnuplot is installed, barrier.png (referenced from barrier.md).
void write_barrier(const Certificate& c, const std::filesystem::path& dir);

}  // namespace ovm
