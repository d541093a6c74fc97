// The region certificate (E:digammaclaim): digamma <= 0 on the danger region
// { (x, y) : phi_lower/2 <= x <= phi(y), |y| <= ybar }, and digamma_max = sup digamma there.
#pragma once

#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/provers/prover2d.hpp"

namespace ovm {

// sup digamma over the danger region, by branch and bound (prover2d.hpp) on the barrier's
// interval enclosures of phi and phi' (barrier_model.hpp): the part y <= 0 reduced to one
// dimension, the transition in t = y/varpi_dagger split into a fixed list of slices that run
// on `threads` threads (0: every hardware thread); the result does not depend on `threads`.
// `cover` (optional) gets the cover the search ended with, so that check_digamma_cover can
// re-verify the bound without searching.
struct DigammaCover;
Region2dMaximum certify_digamma_max(const Params<Interval>& p, long max_boxes = 30000,
                                    int threads = 0, DigammaCover* cover = nullptr);

// sup digamma over the danger region for every parameter of a box however wide, without
// search: the inequalities for which varpi_dagger is chosen, each enclosed over the box.
// y <= 0: d digamma/dx = -phi'(y) (P''(x) - 2 beta y/x^3) > 0, so the sup over a section is at
// x = phi(y) = phi_dagger(y), where digamma = alpha (V(phi/d) - v0)/(alpha + beta/phi^2) (the
// y terms cancel, phi' = f(phi)) <= -(v0/2) alpha/(alpha + beta/phi_dagger(0)^2), as phi <=
// x_dagger <= d V^-1(v0/2). 0 <= y = varpi t <= varpi: x >= phi_lower/2 gives (alpha +
// beta/x^2) y <= (alpha + 4 beta/phi_lower^2) varpi t = (alpha v0/2) t (E:varpidef), and
// x <= phi(0) <= x_dagger gives P'(x) <= -alpha v0/2, so the bracket of digamma is <= -(alpha
// v0/2)(1 - t) <= 0; with -phi' >= rho(t) |phi_dagger'(y)| >= rho(t)/(alpha +
// beta/phi_dagger(varpi)^2) (phi' of E:barrierderivatives, rho' <= 0: L:phiprops), digamma <=
// -(K rho(t) (1 - t) + varpi t) with K = (alpha v0/2)/(alpha + beta/phi_dagger(varpi)^2),
// bounded below on 1024 pieces of t. y >= varpi: digamma = -y <= -varpi. value.hi is minus the
// least of the three margins, value.lo the flat part's attained -varpi (or -inf); boxes = 1024.
// The paper's shape only (varpi = varpi_dagger, the cut phi_lower/2).
Region2dMaximum structural_digamma_max(const Params<Interval>& p);

// The three margins of structural_digamma_max, each a proved lower bound of -digamma on one
// part of the danger region for every parameter of p: `left` on y <= 0; `transition` on
// 0 <= y <= varpi, the least over t in [0, 1] of the bound -digamma >= K rho(t) (1 - t) +
// varpi t at y = varpi t (K as above; its least piece [t_at, t_at + 1/1024]); `flat` on
// y >= varpi (varpi.lo).
struct StructuralMargins {
  double left = 0, transition = 0, flat = 0;
  Interval K;
  double t_at = 0;
};
StructuralMargins structural_margins(const Params<Interval>& p);

// The boxes on which certify_digamma_max bounded digamma, as the preorders of its bisection
// trees (split_tree.hpp): the 64 slices of [-ybar, 0] on which digamma is increasing in x
// ('l' a leaf, 's' a split), the 1-D tree over the values of phi there, and one tree over
// (x, t) for each of the 32 slices of the transition ('x', 't' a split).
struct DigammaCover {
  std::string left_slopes, left_values;
  std::vector<std::string> transition;
};
// Re-verifies digamma <= bound on the danger region from a cover, without search: the fixed
// decomposition (y <= 0, the transition's slices, y >= varpi), each tree walked from its root
// (the splits at midpoints, x clipped to the region as the prover clips it), and each leaf
// decided by one evaluation of the prover's bound on it. "" when every leaf is bounded, else
// the first leaf that is not (or what is malformed).
std::string check_digamma_cover(const Params<Interval>& p, const DigammaCover& cover, double bound);

// The claim with the paper's two choices as inputs (the sharpness atlas): the transition width
// varpi = m varpi_dagger in place of varpi_dagger (E:barrierdef) and the cut x >= c phi_lower in
// place of x >= phi_lower/2. Boxes m, c mean every m in m and every c in c (c > 0). The
// defaults m = 1, c = 1/2 give the paper's claim, bit for bit as certify_digamma_max(p).
struct DangerShape {
  Interval m{1.0};
  Interval c{0.5};
};
Region2dMaximum certify_digamma_max(const Params<Interval>& p, const DangerShape& shape,
                                    long max_boxes = 30000, int threads = 0,
                                    DigammaCover* cover = nullptr);
// The barrier constants with varpi = m varpi_dagger (and phi_varpi = phi_dagger(varpi)).
BarrierConstants<Interval> shaped_barrier_constants(const Params<Interval>& p,
                                                    const DangerShape& shape);

// The same over a parameter box, bisecting the box (widest parameter first) where the sign is
// undecided, up to max_parameter_boxes pieces. value is the hull over the pieces.
struct RegionCover {
  Interval value;
  Region2dMaximum best, worst;  // the pieces with the largest lower and upper ends
  long boxes = 0;
  int parameter_boxes = 0;
  bool complete = false;  // false when a refuting piece stopped the cover early
  std::string why;        // an enclosure that left a formula's domain on some piece, if any
};
RegionCover certify_digamma_max_cover(const Params<Interval>& p, int max_parameter_boxes,
                                      int threads = 0);
RegionCover certify_digamma_max_cover(const Params<Interval>& p, const DangerShape& shape,
                                      int max_parameter_boxes, int threads = 0);

Certificate certify_region(const Scenario& s, int max_parameter_boxes = 64, int threads = 0);

}  // namespace ovm
