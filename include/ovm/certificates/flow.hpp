// The flow certificate (the paper's Section 3: T:absorbing, P:decreasing, L:collision,
// L:upperinvariant, L:upperdriftright, L:bottombox, L:yinc, L:collision_avoid) for a point or
// a box of initial data: the trajectory enclosed by the validated integrator (ode.hpp) until it
// lies in a capture set around (x_inf, 0) that is proved forward invariant and attracting.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/flow_band.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/params.hpp"
#include "ovm/provers/ode.hpp"

namespace ovm {

// The state the integrator carries: (x, y) of E:B_dynamic, or (x, U) of the structural identity
// (MATH.md), where dU/dt is bounded. Measured with the integrator alone (--bands off) on the
// near-collision starts (0.1, -10) and (0.01, -3): (x, y) takes fewer steps (1212 and 98836
// against 1719 and 112532) and gives a tighter min_gap, since the stiffness (rate beta/x^2
// towards the slow manifold) is the same in both; so (x, y) is the default. What removes the
// stiffness is the trapping band (flow_band.hpp), in either coordinates.
enum class FlowCoordinates { xy, xU };

// How the pieces cover a box of initial data B = x0 x y0 (both sides wider than a decimal
// point's enclosure).
// `boundary` (the default): only its four edges are enclosed, as 1-D pieces (O(n) pieces instead
// of O(n^2)), and the interior follows by the topology of the flow, for each parameter value:
// the flow map phi_t of the C^1 field on x > 0 is a homeomorphism onto its image, so phi_t(B) is
// the closed region bounded by the Jordan curve phi_t(dB). (i) That region lies in every
// rectangle holding the curve, so while dB stays in the rectangle Q of the boundary
// enclosures (compact in x > 0) no solution from B can leave Q: every solution from B exists.
// (ii) Each point of dB lies in the forward invariant capture set S from its piece's capture
// time on, so phi_T(dB) lies in S at the latest capture time T; the complement of S is
// connected (each vertical section of S is an interval, W being convex in y), so the region
// bounded by phi_T(dB) lies in S too. (iii) For every t, min x over phi_t(B) is attained on
// phi_t(dB) (the half-plane x < m is connected, unbounded and misses the curve, so it lies
// outside it), and so are max -U (the set -U > m lies below a graph over x > 0) and the
// bounds of E:compactset (a rectangle): min_gap, the pathwise floor and L:collision come from
// the boundary pieces. `whole`: the box itself is split into 2-D pieces (the only cover of a
// segment, x0 or y0 a point, which has no interior; used there whatever the option says).
enum class BoxCover { boundary, whole };

struct FlowOptions {
  FlowCoordinates coordinates = FlowCoordinates::xy;
  bool bands = true;  // cross the near-collision phase by trapping bands (flow_band.hpp)
  BandOptions band;
  double t_max = 5000;      // give up (inconclusive) when not captured by then
  int max_pieces = 1024;    // pieces of the box of initial data (and parameters)
  long max_steps = 400000;  // per piece
  // One deadline for the whole run, from the start of enclose_flow: the enclosure gives up
  // (inconclusive) when it passes, and min_gap's refinements (refine_min_gap's bisections,
  // certify_min_gap's point runs) stop there, keeping what they have (a wider min_gap).
  double max_seconds = 600;
  int box_order = 6;  // the Taylor order for boxes of initial data (ode.order 0)
  // The local error per step against the set's width for boxes (ode.width_tol, if smaller).
  // Measured on box-followers (order 6): 1e-8 takes 47653 steps in 305 pieces (81639 with
  // the failed pieces), 1e-6 26543 steps in 397 pieces (45228), 1.6 times faster.
  double box_width_tol = 1e-6;
  // A piece of a box is split (restarted from t = 0 as two) when its enclosure grows wider than
  // this many times its start before capture (or 1e-3 of the capture set). Near collision the
  // true image of a piece is stretched by the transient (dy/dx = -beta/x^2 gives dy/dx0 about
  // beta/x0^2, 400 at x0 = 0.05), so growth there is no sign of wrapping: on the edge y0 = -5,
  // x0 in [0.05, 0.2] of the hard box, 16 took 2747 pieces, 64 498 and 128 (or more) 125; on
  // box-followers the pieces are the same for 16 to 256.
  double split_growth = 128;
  // refine_min_gap: at most this many bisections of the piece that sets min_gap's lower end,
  // until min_gap is as narrow as gap_rel_tol of its value.
  int gap_refinements = 48;
  double gap_rel_tol = 1e-4;
  BoxCover box_cover = BoxCover::boundary;
  ode::Options ode;  // the integrator's order and tolerance
};

// S = {(x, y) : xa <= x <= xb, W(x, y) <= level}, W = H + kappa (x - x_inf) y (flow_model.hpp).
// Proved (for every parameter of the box): W > level on the sides x = xa and x = xb, and the
// quadratic form -dW/dt = kappa g u^2 + kappa b u y + (b - kappa) y^2 positive definite for
// every x in [xa, xb]. Then S is compact, forward invariant, and every solution in S converges
// to (x_inf, 0): W decreases strictly off the equilibrium, so the omega-limit set (nonempty,
// invariant, in S, where W is constant) is the equilibrium.
struct CaptureSet {
  bool proved = false;
  std::string why;  // when not proved
  double kappa = 0, level = 0, xa = 0, xb = 0;
  Interval x_range, y_range;  // a box containing S
  long boxes = 0;             // boxes of the definiteness proof
  // Every point of the box (x, y) lies in the sublevel set S_w = {(x, y) in S : W <= w} (w <=
  // level; every S_w is forward invariant by the same proof), for every parameter of p.
  bool contains(const Params<Interval>& p, const Interval& x, const Interval& y) const;
  bool contains(const Params<Interval>& p, const Interval& x, const Interval& y, double w) const;
  // Boxes containing S_w.
  Interval x_range_at(const Params<Interval>& p, double w) const;
  Interval y_range_at(const Params<Interval>& p, double w, const Interval& x_range) const;
};
// The widest such set the search finds (strips around x_inf, kappa from the linearisation).
CaptureSet capture_set(const Params<Interval>& p);
// The proof for given kappa, strip and level (proved = false, with why, when it fails).
CaptureSet verify_capture_set(const Params<Interval>& p, double kappa, double xa, double xb,
                              double level);

// One piece of the box of initial data (p.x0, p.y0), enclosed from t = 0 until capture.
struct FlowPiece {
  Params<Interval> p;
  FlowCoordinates coordinates = FlowCoordinates::xy;
  bool captured = false;
  std::string diagnostic;  // why not, when not captured
  CaptureSet capture;
  ode::Box<2> start;                // the initial box, in the integrator's coordinates
  std::vector<ode::Step<2>> steps;  // up to capture, in the integrator's coordinates
  double capture_time = 0, capture_width = 0;
  // The enclosure goes on after capture until it lies in a sublevel set S_w whose x-range
  // starts above the gaps already seen, so that the set does not loosen min_gap.
  double final_time = 0, final_level = 0;
  Interval final_x_range, final_y_range;
  // (x, y) enclosures of a step over its whole time interval and at its end.
  ode::Box<2> xy(const ode::Box<2>& u) const;
  // Near collision the trajectory crosses proved trapping bands (flow_band.hpp) instead of
  // being integrated: steps [first, first + count) are the band's slabs (enclosure: the slab's
  // box, end: its exit box, t: the hull of the times the solution can be in it), not Taylor
  // steps. Every later step is timed from the lower end of the band's exit time: its true
  // times are st.t + [0, slack(j)].
  struct Band {
    std::size_t first = 0, count = 0;
    Interval exit_time;
    std::vector<Interval> durations;  // per slab
  };
  std::vector<Band> bands;
  bool in_band(std::size_t j) const;
  double slack(std::size_t j) const;
  Interval duration(std::size_t j) const;  // an enclosure of the time step j takes
};

struct FlowEnclosure {
  // The pieces: a cover of the box of initial data, or of its boundary (`boundary`).
  std::vector<FlowPiece> pieces;
  bool boundary = false;
  bool captured = false;   // every piece captured
  int roots = 1;           // parameter boxes (split from t = 0 where a run failed)
  std::string diagnostic;  // the first failure
  double seconds = 0;
  ode::Box<2> initial;  // the box of initial data (enclose_flow's p.x0, p.y0)
  // The end of the time budget (FlowOptions::max_seconds from the start of enclose_flow),
  // which the refinements of min_gap share.
  std::chrono::steady_clock::time_point deadline;
};
FlowEnclosure enclose_flow(const Params<Interval>& p, const FlowOptions& options = {});
// Whether enclose_flow covers (p.x0, p.y0) through its boundary: BoxCover::boundary and both
// sides wider than the enclosure of a decimal point (relative width above 1e-10).
bool boundary_cover(const Params<Interval>& p, const FlowOptions& options = {});

// min over t >= 0 (and over every piece) of x_t, by branch and bound in time on the Taylor form
// of every step (c_k at the step's start, c_{n+1} over its a-priori enclosure), with the
// capture sets' x-ranges for t after capture. value.lo proved, value.hi attained (evaluated at a
// time t_at); t_range contains every time where x can be below value.hi (hi = inf when the
// capture set's range cannot be excluded; after a band, t_at is on the piece's clock, which
// lags the true time by at most FlowPiece::slack, and t_range includes that slack). Over a
// boundary cover it is the same for the whole box (BoxCover, (iii)): a time where an interior
// solution is at the minimum is one where a boundary solution is.
struct MinGap {
  Interval value, t_range;
  double t_at = 0;
  long boxes = 0;
  int piece = -1;            // the piece that sets value.lo (-1: none)
  int bisections = 0;        // by refine_min_gap
  bool out_of_time = false;  // a refinement stopped at FlowEnclosure::deadline
  // The initial data of the point run that attained value.hi, when one did (point_run): each
  // side a double inside the scenario's decimal box, or a decimal point's enclosure.
  bool point_run = false;
  ode::Box<2> point;
};
// value.hi is also the attained min gap of a point of the piece that sets value.lo (the ends
// of its diagonal and its centre, enclosed as points), when that is smaller: a box piece's
// enclosure is as wide as its image. Each such point is rounded inward into the box of initial
// data (an end of the enclosure of a decimal such as 0.05 lies outside the decimal box); a side
// that is a decimal point's enclosure stays that enclosure. Skipped after e.deadline.
MinGap certify_min_gap(const FlowEnclosure& e, const FlowOptions& options = {});
// The same with value.lo sharpened: the piece that sets it is bisected and its halves enclosed
// again (e stays a cover of the same set), up to options.gap_refinements times, until value is
// narrower than options.gap_rel_tol of value.hi or three bisections in a row leave value.lo
// where it was, or e.deadline passes.
MinGap refine_min_gap(FlowEnclosure& e, const FlowOptions& options = {});

// Where the piece's trajectory crosses x = level with y < 0 (an entry into x < level): an
// enclosure of y there, by bisection in time of the Taylor form of every step that can cross.
// The Taylor form of one step of a piece: u(t0 + s) in sum_{k<=n} c_k s^k + r s^{n+1} for s in
// [0, h], with c_k over the step's start box and r = c_{n+1} over its a-priori enclosure (the
// Lagrange remainder, component by component). min_gap and the entry velocity bisect in time
// on it.
struct StepTaylorForm {
  std::vector<ode::Box<2>> c;
  ode::Box<2> r;
  double t0 = 0, h = 0;  // s in [0, h] (h the integrator's own bound)
  int n = 0;
  ode::Box<2> at(const Interval& s) const;  // the state (integrator coordinates) at t0 + s
  // A lower bound of component i over s in S: the mean-value form of the polynomial part
  // (valid for every choice of its coefficients in c_k), intersected with the natural form.
  double lower(int i, const Interval& S) const;
};
StepTaylorForm step_taylor_form(const FlowPiece& piece, std::size_t step,
                                const FlowOptions& options = {});

struct EntryVelocity {
  bool entered = false;  // some step can cross (false: x never equals level with y < 0)
  Interval y;            // contains y at every such crossing
};
EntryVelocity entry_velocity(const FlowPiece& piece, const Interval& level,
                             const FlowOptions& options = {});

// Each claim is one function (claim_graph.hpp); flow_claim_decls() are their declarations.
std::vector<ClaimDecl> flow_claim_decls();
Certificate certify_flow(const Scenario& s, const FlowOptions& options = {});

// flow.json/.md plus the phase portrait: flow.gp and its data files, and flow.png when gnuplot
// is installed.
void write_flow(const Certificate& c, const std::filesystem::path& dir);

}  // namespace ovm
