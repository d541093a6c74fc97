// The flow certificate (the paper's Section 3: T:absorbing, P:decreasing, L:collision,
// L:upperinvariant, L:upperdriftright, L:bottombox, L:yinc, L:collision_avoid) for a point or
// a box of initial data: the trajectory enclosed by the validated integrator (ode.hpp) until it
// lies in a capture set around (x_inf, 0) that is proved forward invariant and attracting.
#pragma once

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

struct FlowOptions {
  FlowCoordinates coordinates = FlowCoordinates::xy;
  bool bands = true;  // cross the near-collision phase by trapping bands (flow_band.hpp)
  BandOptions band;
  double t_max = 5000;       // give up (inconclusive) when not captured by then
  int max_pieces = 1024;     // pieces of the box of initial data (and parameters)
  long max_steps = 400000;   // per piece
  double max_seconds = 600;  // give up (inconclusive) when the enclosure takes longer
  int box_order = 6;         // the Taylor order for boxes of initial data (ode.order 0)
  // The local error per step against the set's width for boxes (ode.width_tol, if smaller).
  // Measured on box-followers (order 6): 1e-8 takes 47653 steps in 305 pieces (81639 with
  // the failed pieces), 1e-6 26543 steps in 397 pieces (45228), 1.6 times faster.
  double box_width_tol = 1e-6;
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
  std::vector<FlowPiece> pieces;  // the pieces: a cover of the box of initial data
  bool captured = false;          // every piece captured
  int roots = 1;                  // parameter boxes (split from t = 0 where a run failed)
  std::string diagnostic;         // the first failure
  double seconds = 0;
};
FlowEnclosure enclose_flow(const Params<Interval>& p, const FlowOptions& options = {});

// min over t >= 0 (and over every piece) of x_t, by branch and bound in time on the Taylor form
// of every step (c_k at the step's start, c_{n+1} over its a-priori enclosure), with the
// capture sets' x-ranges for t after capture. value.lo proved, value.hi attained (evaluated at a
// time t_at); t_range contains every time where x can be below value.hi (hi = inf when the
// capture set's range cannot be excluded; after a band, t_at is on the piece's clock, which
// lags the true time by at most FlowPiece::slack, and t_range includes that slack).
struct MinGap {
  Interval value, t_range;
  double t_at = 0;
  long boxes = 0;
};
MinGap certify_min_gap(const FlowEnclosure& e, const FlowOptions& options = {});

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
