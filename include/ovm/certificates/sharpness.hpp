// The sharpness atlas (issue 9): how far the paper's choices in E:digammaclaim can move. The
// transition width varpi = m varpi_dagger (the paper: m = 1) and the cut x >= c phi_lower (the
// paper: c = 1/2) are bracketed, each between a value where the region prover proves the claim
// and one where it fails at a witness re-checked by a separate interval evaluation; beside
// phi_lower, varpi_dagger and fprime_bound_paper the sharp values they stand for.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/params.hpp"
#include "ovm/provers/region.hpp"

namespace ovm {

// digamma at the point (x, y), re-evaluated with plain interval arithmetic (phi_enclosure, not
// the prover's slices in t) for every parameter of p, when (x, y) lies in the danger region of
// `shape` for every parameter (c phi_lower <= x <= phi(y), |y| <= ybar); nullopt otherwise.
std::optional<Interval> digamma_at_witness(const Params<Interval>& p, const DangerShape& shape,
                                           double x, double y);

// One run of the region prover with a shape: proved when sup digamma <= 0 is implied, refuted
// when its best point re-checks (digamma_at_witness strictly positive).
struct ShapeTrial {
  double value = 0;  // m or c
  Interval sup;      // the prover's enclosure of sup digamma
  bool proved = false, refuted = false;
  double x = 0, y = 0;  // the witness, when refuted
  Interval at_witness;  // its re-checked enclosure of digamma
  std::string why;      // an enclosure that left a formula's domain, if any
};
ShapeTrial try_shape(const Params<Interval>& p, const DangerShape& shape, double value,
                     int threads = 0);

struct BracketOptions {
  double rel_tol = 1e-4;  // bisect each end until it is this close (relative)
  // Over a parameter box the proved end stops at this (its enclosures are as wide as the box).
  double piece_rel_tol = 1e-2;
  double m_cap = 64;         // search m up to this
  double c_floor = 0x1p-20;  // search c down to this
  int threads = 0;
};

// The centre of a parameter box, as a point.
Params<Interval> centre_of(const Params<Interval>& p);

// The bracket of one knob: for m the largest value, for c the smallest, at which the claim
// holds (the other knob at the paper's value). Over a parameter box the proved end holds for
// every parameter of the box, the refuted end at its centre (centre_of).
struct ShapeBracket {
  std::string knob;                       // "m" or "c"
  double paper = 0;                       // 1 or 1/2
  std::optional<double> proved;           // the claim is proved at this value
  std::optional<ShapeTrial> refuted;      // the claim fails here (re-checked witness)
  double limit = 0;                       // how far the search went without a refutation
  std::vector<ShapeTrial> trials;         // every run on the box (at a point: every run), in order
  std::vector<ShapeTrial> refute_trials;  // over a box: the runs at its centre
};
ShapeBracket bracket_width(const Params<Interval>& p, const BracketOptions& o);
ShapeBracket bracket_cut(const Params<Interval>& p, const BracketOptions& o);

// The claim for every m in [1, hi] at once (m is not known to act monotonically): m-intervals
// bisected left to right; proved_to is the end of the proved prefix [1, proved_to].
struct WidthCover {
  double proved_to = 1;
  int pieces = 0;
  bool complete = false;  // proved_to = hi
};
WidthCover cover_width(const Params<Interval>& p, double hi, int max_pieces = 256, int threads = 0);

struct SharpnessOptions {
  BracketOptions bracket;
  int splits = 2;          // a parameter box is bisected this often (2^splits pieces)
  int figure_points = 24;  // per sweep of the figure
};
void validate_sharpness_options(const SharpnessOptions& o);  // throws BadInput

// The claims of the part, each with the claims it uses (claim_graph.hpp).
std::vector<ClaimDecl> sharpness_claim_decls();

Certificate certify_sharpness(const Scenario& s, const SharpnessOptions& o = {});
// sharpness.json, sharpness.md and the figure sharpness.png (digamma's sup against m and c).
void write_sharpness(const Certificate& c, const std::filesystem::path& dir);

}  // namespace ovm
