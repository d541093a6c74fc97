// The flow certificate: claims, constants and findings from the enclosure (flow.cpp), the
// boundary-region lemmas as interval inequalities, and the phase portrait. Each claim is one
// function of the part's shared state (FlowCtx), declared with its uses in flow_rules()
// (claim_graph.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/flow.hpp"
#include "ovm/certificates/flow_lemmas.hpp"
#include "ovm/io/figure.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/prover.hpp"

namespace ovm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string coords_name(FlowCoordinates c) {
  return c == FlowCoordinates::xU ? "(x, U)" : "(x, y)";
}

bool same(const Interval& a, const Interval& b) {
  return a.lo() == b.lo() && a.hi() == b.hi();
}

// A capture set with the model parameters it is proved for (those of its parameter box).
struct RootSet {
  Params<Interval> p;
  CaptureSet S;
};

// The distinct capture sets of the pieces: the pieces of one parameter box share its
// parameters and S; boxes split only in x0 or y0 may share both, and are one set here.
std::vector<RootSet> root_sets(const FlowEnclosure& e) {
  std::vector<RootSet> out;
  for (const FlowPiece& pc : e.pieces) {
    const auto match = [&](const RootSet& r) {
      return same(r.p.alpha, pc.p.alpha) && same(r.p.beta, pc.p.beta) && same(r.p.d, pc.p.d) &&
             same(r.p.v0, pc.p.v0) && r.S.kappa == pc.capture.kappa &&
             r.S.level == pc.capture.level && r.S.xa == pc.capture.xa && r.S.xb == pc.capture.xb;
    };
    if (std::none_of(out.begin(), out.end(), match)) out.push_back({pc.p, pc.capture});
  }
  return out;
}

// The state the flow claims share: the enclosure (up to capture), min_gap, the
// boundary-region lemmas, and what the claims compute for the constants after them.
struct FlowCtx {
  FlowCtx(const Scenario& scenario, const FlowOptions& options)
      : s(scenario),
        o(options),
        p(scenario.enclosure()),
        xi(x_inf(p)),
        xm(x_minus(p)),
        xm2(xm / 2.0),
        hz(h0(p)),
        yb(ybar(p)) {}

  const Scenario& s;
  const FlowOptions& o;
  const Params<Interval> p;
  const Interval xi, xm, xm2, hz, yb;
  FlowEnclosure e;
  std::vector<RootSet> sets;  // root_sets(e), after min_gap's refinement
  MinGap gap;
  bool have_gap = false;
  bool captured = false;
  FlowLemmas lemmas;
  // Set by L:collision_avoid and structural-identity, read by the constants and findings.
  Interval y_check{-kInf, kInf}, paper_bound{0.0};
  bool entered = false;
  Interval floor{0.0};

  // The checks along the enclosure run only when it reached capture (otherwise they cannot be
  // proved, and a long failed run would make them slow).
  const std::vector<FlowPiece>& checked() const {
    static const std::vector<FlowPiece> none;
    return captured ? e.pieces : none;
  }
  // The capture set when there is one; with several parameter boxes each has its own S_k,
  // proved for its parameters only, and none is the capture set of the scenario.
  const CaptureSet* capture() const { return sets.size() == 1 ? &sets.front().S : nullptr; }
  // The set the figure draws: the first parameter box's.
  const CaptureSet* drawn() const { return sets.empty() ? nullptr : &sets.front().S; }
};

// Over the pieces: the latest capture, the widest enclosure there, the end of the enclosure,
// and the number of steps.
struct CaptureStats {
  double t_cap = 0, w_cap = 0, t_final = 0;
  long steps = 0;
};

CaptureStats capture_stats(const FlowEnclosure& e) {
  CaptureStats out;
  for (const FlowPiece& pc : e.pieces) {
    out.t_cap = std::fmax(out.t_cap, pc.capture_time);
    out.w_cap = std::fmax(out.w_cap, pc.capture_width);
    out.t_final = std::fmax(out.t_final, pc.final_time);
    out.steps += static_cast<long>(pc.steps.size());
  }
  return out;
}

nlohmann::json capture_set_json(const CaptureSet* S, bool with_boxes) {
  nlohmann::json set = nlohmann::json::object();
  if (S) {
    set = {{"kappa", S->kappa},
           {"level", S->level},
           {"xa", S->xa},
           {"xb", S->xb},
           {"x_range", interval_pair(S->x_range)},
           {"y_range", interval_pair(S->y_range)}};
    if (with_boxes) set["definiteness_boxes"] = S->boxes;
  }
  return set;
}

// flow.json's capture set, or with several parameter boxes their capture sets, each with the
// parameters it is proved for.
void put_capture_sets(nlohmann::json& j, const FlowCtx& x, bool with_boxes) {
  if (x.sets.size() <= 1) {
    j["capture_set"] = capture_set_json(x.capture(), with_boxes);
    return;
  }
  nlohmann::json all = nlohmann::json::array();
  for (const RootSet& r : x.sets) {
    nlohmann::json set = capture_set_json(&r.S, with_boxes);
    set["parameters"] = {{"alpha", interval_pair(r.p.alpha)},
                         {"beta", interval_pair(r.p.beta)},
                         {"d", interval_pair(r.p.d)},
                         {"v0", interval_pair(r.p.v0)}};
    all.push_back(set);
  }
  j["capture_sets"] = all;
}

// "S = {...} (kappa = ...)", or with several parameter boxes the sentence that each has its own.
std::string capture_words(const FlowCtx& x) {
  const CaptureSet* S = x.capture();
  if (!S) {
    return "its own capture set S_k (one for each of the " + std::to_string(x.sets.size()) +
           " parameter boxes, proved for that box's parameters only; flow.json: capture_sets, "
           "each with its parameters)";
  }
  return "the capture set S = {" + fmt_short(S->xa) + " <= x <= " + fmt_short(S->xb) +
         ", H + kappa (x - x_inf) y <= " + fmt_short(S->level) +
         "} (kappa = " + fmt_short(S->kappa) + ")";
}

// The argument of a boundary cover (flow.hpp, BoxCover), for flow.md.
constexpr const char* kBoundaryCover =
    "**The box through its boundary.** Only the four edges of the box B of initial data are "
    "enclosed, as 1-D pieces; the interior follows for each parameter value by the topology "
    "of the flow. The flow map phi_t of the C^1 field on x > 0 is a homeomorphism onto its "
    "image, so phi_t(B) is the closed region bounded by the Jordan curve phi_t(dB). (i) The "
    "region lies in every rectangle that holds the curve, hence in the rectangle of the "
    "boundary enclosures and the capture set S, a compact subset of x > 0: every solution "
    "from B exists for all t >= 0. (ii) Each boundary point lies in S from its piece's capture "
    "time on (S is forward invariant), so phi_T(dB) lies in S at the latest capture time T; "
    "the complement of S is connected (each vertical section of S is an interval, W being "
    "convex in y), so phi_T(B) lies in S and every solution from B converges (T:absorbing). "
    "(iii) For every t, min x over phi_t(B) is attained on phi_t(dB) (the half-plane x < m is "
    "connected, unbounded and misses the curve, so it lies outside it), and so are max -U (the "
    "set -U > m lies below a graph over x > 0) and the bounds of E:compactset (a rectangle): "
    "min_gap, the pathwise floor and L:collision hold for the box. P:decreasing and the "
    "structural identity are checked along the boundary enclosures (identities along every "
    "trajectory); L:collision_avoid is checked on the boundary trajectories and holds for the "
    "interior by the paper's proof on the certified xi' inequality. The figure shows the "
    "boundary tubes.";

// What the pieces cover: the box of initial data, its boundary, or the one initial point.
std::string cover_name(const FlowCtx& x) {
  if (x.e.boundary) return "boundary";
  return x.s.x0.is_box() || x.s.y0.is_box() ? "whole" : "point";
}

// For the statements of a boundary cover (flow.hpp, BoxCover): how many pieces, of what.
std::string boundary_words(const FlowCtx& x) {
  return std::to_string(x.e.pieces.size()) + " pieces of the four edges of the box";
}

// ---------------------------------------------------------------- T:absorbing

// T:absorbing for the interior of a box covered through its boundary (flow.hpp, BoxCover, (i)
// and (ii)).
std::string absorbing_interior(const FlowCtx& x) {
  return "; the enclosures are those of the " + boundary_words(x) +
         ", and every point of the box follows by the topology of the flow: for each parameter "
         "value the flow map phi_t of the C^1 field on x > 0 is a homeomorphism onto its image, "
         "so phi_t(B) is the closed region bounded by the Jordan curve phi_t(dB); that region "
         "lies in every rectangle holding the curve, hence in the rectangle of the boundary "
         "enclosures and S, a compact subset of x > 0, so every solution from B exists for all "
         "t >= 0; each boundary point is in S from its piece's capture time on (S is forward "
         "invariant), so phi_T(dB) lies in S at the latest capture time T, and since the "
         "complement of S is connected (each vertical section of S is an interval, W being "
         "convex in y) the region it bounds, phi_T(B), lies in S: every solution from B "
         "converges";
}

std::string absorbing_statement(const FlowCtx& x, const CaptureStats& k) {
  std::ostringstream st;
  st << "for every initial point of the scenario" << (x.s.is_box() ? "'s box" : "")
     << ": the solution exists for all t >= 0 (T = inf) and converges to (x_inf, 0)";
  if (!x.e.captured) return st.str();  // claim_absorbing appends why it is not proved
  st << (x.capture() ? "; the enclosure enters "
                     : "; the enclosure from each parameter box enters ")
     << capture_words(x) << " by t = " << fmt_short(k.t_cap) << ", width " << fmt_short(k.w_cap)
     << " there";
  if (x.e.boundary) st << absorbing_interior(x);
  if (x.e.boundary && !x.capture()) st << " (for each parameter value, with its box's S_k as S)";
  return st.str();
}

std::string absorbing_method(const FlowCtx& x, const Interval& trace, const Interval& det) {
  return "validated Taylor integration (ode.hpp, Lohner QR) of E:B_dynamic in " +
         coords_name(x.e.pieces.empty() ? FlowCoordinates::xy : x.e.pieces.front().coordinates) +
         " coordinates with x > 0 enforced on every step, until the end box lies in S; S is "
         "forward invariant and attracting: W = H + kappa (x - x_inf) y has dW/dt = -[kappa g "
         "u^2 + kappa b u y + (b - kappa) y^2] (u = x - x_inf, b = alpha + beta/x^2, g = P'(x)/u "
         "= P''(xi)), a form proved positive definite for every x of the strip by interval "
         "bisection (g over hull(X, x_inf), 4 (b - kappa) g > kappa b^2), and min_y W = P - "
         "kappa^2 u^2/2 > level on both sides of the strip, so S is compact, no solution leaves "
         "it, W decreases strictly off the equilibrium and the omega-limit set is (x_inf, 0); "
         "the linearisation is Hurwitz (trace " +
         fmt_interval(trace) + ", det " + fmt_interval(det) + ")";
}

Claim claim_absorbing(FlowCtx& x, const ClaimUses&) {
  const Params<Interval>& p = x.p;
  Claim cl;
  cl.id = "T:absorbing";
  // Local asymptotic stability: the linearisation at (x_inf, 0) has trace -(alpha +
  // beta/x_inf^2) < 0 and determinant P''(x_inf) > 0.
  const Interval det = potential_second(p, x.xi);
  const Interval trace = -(p.alpha + p.beta / sqr(x.xi));
  const bool hurwitz = det.lo() > 0 && trace.hi() < 0;
  const CaptureStats k = capture_stats(x.e);
  cl.statement = absorbing_statement(x, k);
  cl.method = absorbing_method(x, trace, det);
  cl.details = {{"pieces", x.e.pieces.size()},  {"cover", cover_name(x)},
                {"parameter_boxes", x.e.roots}, {"steps", k.steps},
                {"capture_time", k.t_cap},      {"capture_width", k.w_cap},
                {"enclosed_until", k.t_final},  {"diagnostic", x.e.diagnostic}};
  put_capture_sets(cl.details, x, true);
  if (!x.e.captured) {
    cl.verdict = Verdict::inconclusive;
    cl.statement += "; not proved: " + x.e.diagnostic;
  } else {
    cl.verdict = hurwitz ? Verdict::proved : Verdict::inconclusive;
  }
  return cl;
}

// ---------------------------------------------------------------- P:decreasing

struct DecreasingScan {
  long bad_identity = 0, bad_order = 0, not_isolated = 0, steps = 0, undecided = 0;
  double sup_dh = -kInf;
};

DecreasingScan scan_decreasing(const FlowCtx& x) {
  const Params<Interval>& p = x.p;
  const PotentialConstants<Interval> k = potential_constants(p);
  DecreasingScan r;
  for (const FlowPiece& pc : x.checked()) {
    double running = x.hz.hi();
    for (const auto& st : pc.steps) {
      ++r.steps;
      try {
        const ode::Box<2> z = pc.xy(st.enclosure);
        const Interval identity = dH_dt(p, z[0], z[1]);
        const auto b = B(p, z[0], z[1]);
        const Interval chain = potential_prime(p, z[0]) * z[1] + z[1] * b[1];
        if (!identity.overlaps(chain)) ++r.bad_identity;
        r.sup_dh = std::fmax(r.sup_dh, identity.hi());
        if (z[1].contains(0.0) && b[1].contains(0.0)) ++r.not_isolated;
        const ode::Box<2> end = pc.xy(st.end);
        const Interval h = H(p, end[0], end[1], k);
        if (h.lo() > running) ++r.bad_order;
        running = std::fmin(running, h.hi());
      } catch (const DomainError&) {
        ++r.undecided;  // an enclosure outside a formula's domain decides nothing
      }
    }
  }
  return r;
}

Claim claim_decreasing(FlowCtx& x, const ClaimUses&) {
  Claim cl;
  cl.id = "P:decreasing";
  cl.statement =
      "(x_inf, 0) is the only equilibrium; along the enclosure dH/dt = -(alpha + beta/x^2) y^2 "
      "<= 0 (E:energyLevel) and the enclosures of H at the step ends are consistent with a "
      "non-increasing H; H decreases strictly (the paper's argument: y = 0 on an interval "
      "forces the equilibrium)";
  cl.method =
      "on every step's a-priori enclosure: dH/dt by the chain rule P'(x) y + y B_2(x, y) (the "
      "model's B) intersects -(alpha + beta/x^2) y^2, whose upper end is <= 0; H(end of step "
      "i+1).lo <= min_{j<=i} H(end of step j).hi (steps where the enclosures of y and dy/dt "
      "both contain 0 are counted in the details); equilibria: B(x, y) = 0 iff y = 0 and P'(x) = "
      "0, and P' is strictly increasing "
      "(V' > 0), so x = x_inf";
  if (x.e.boundary) {
    cl.statement += "; checked along the enclosures of the " + boundary_words(x) +
                    " (dH/dt = -(alpha + beta/x^2) y^2 is an identity along every trajectory, "
                    "those from the interior of the box included)";
  }
  const DecreasingScan r = scan_decreasing(x);
  cl.margin = Interval(-r.sup_dh);
  cl.details = {{"steps", r.steps},
                {"sup_dH_dt_over_steps", r.sup_dh},
                {"identity_mismatches", r.bad_identity},
                {"order_violations", r.bad_order},
                {"steps_undecided", r.undecided},
                {"steps_without_isolated_zero", r.not_isolated}};
  if (r.bad_order > 0 || r.bad_identity > 0) {
    cl.verdict = Verdict::refuted;
  } else if (r.undecided > 0) {
    cl.verdict = Verdict::inconclusive;
    cl.details["why"] = "steps whose enclosure left a formula's domain";
  } else {
    cl.verdict = (x.captured && r.sup_dh <= 0) ? Verdict::proved : Verdict::inconclusive;
  }
  return cl;
}

// ---------------------------------------------------------------- L:collision

// The step enclosures of a piece outside its E:compactset box (0, xbar] x [-ybar, ybar], with
// the lower ends of h0 and ybar over the piece's initial data (each of its solutions has its
// own, larger ones).
long outside_compactset(const FlowPiece& pc) {
  const PotentialConstants<Interval> k = potential_constants(pc.p);
  const Interval hz1 = h0(pc.p) + 1.0, yb = ybar(pc.p);
  long outside = 0;
  for (const auto& st : pc.steps) {
    try {
      const ode::Box<2> z = pc.xy(st.enclosure);
      const bool in =
          z[0].lo() > 0 && z[1].mag() <= yb.lo() && potential(pc.p, z[0], k).hi() <= hz1.lo();
      if (!in) ++outside;
    } catch (const DomainError&) {
      ++outside;
    }
  }
  return outside;
}

Claim claim_collision(FlowCtx& x, const ClaimUses&) {
  Claim cl;
  cl.id = "L:collision";
  cl.statement =
      "E:compactset, (x_t, y_t) in (0, xbar] x [-ybar, ybar], which the lemma's proof uses, "
      "holds on every step enclosure up to capture (and after, since H <= h0 by P:decreasing); "
      "the lemma itself, x_t -> 0 as t -> T when T < inf, follows from it by the paper's "
      "compactness argument, with nothing else to compute";
  cl.method =
      "every step's a-priori enclosure has x > 0 (enforced by the integrator), |y| <= ybar.lo "
      "and P(x) <= (h0 + 1).lo (which gives x <= xbar, P being increasing right of x_inf), "
      "with h0 and ybar of the piece's initial data";
  long outside = 0;
  for (const FlowPiece& pc : x.checked()) outside += outside_compactset(pc);
  if (x.e.boundary) {
    cl.statement += "; the enclosures are those of the " + boundary_words(x) +
                    "; the solutions from the interior of the box stay in their own box while "
                    "they exist, since H decreases along them (P:decreasing), as after capture";
  }
  cl.details = {{"steps_outside", outside}};
  cl.verdict = (x.captured && outside == 0) ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

// ---------------------------------------------------------------- boundary-region lemmas

Claim claim_upperinvariant(FlowCtx& x, const ClaimUses&) {
  return x.lemmas.upperinvariant;
}
Claim claim_yinc(FlowCtx& x, const ClaimUses&) {
  return x.lemmas.yinc;
}
Claim claim_xi_prime(FlowCtx& x, const ClaimUses&) {
  return x.lemmas.xi_prime;
}

bool upper_ok(const FlowCtx& x) {
  return x.lemmas.upperinvariant.verdict == Verdict::proved;
}

Claim claim_driftright(FlowCtx& x, const ClaimUses&) {
  Claim cl;
  cl.id = "L:upperdriftright";
  cl.statement = "if (x_t', y_t') in Upper then x_t >= x_t' for t > t' (while x < x_-/2)";
  cl.method =
      "dx/dt = y >= 0 in Upper, which is invariant by L:upperinvariant (the paper's one-line "
      "proof; nothing else to compute)";
  cl.verdict = upper_ok(x) ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

Claim claim_bottombox(FlowCtx& x, const ClaimUses&) {
  Claim cl;
  cl.id = "L:bottombox";
  cl.statement =
      "under the contradiction hypothesis T < inf, (x_t, y_t) in Lower for t in [t_check, T) "
      "(a step of the proof by contradiction that T = inf)";
  cl.method =
      "the paper's argument from L:upperinvariant, L:upperdriftright and L:collision (each "
      "certified here); nothing else to compute";
  cl.verdict = (upper_ok(x) && x.captured) ? Verdict::proved : Verdict::inconclusive;
  return cl;
}

// ---------------------------------------------------------------- L:collision_avoid

struct AvoidScan {
  long vacuous = 0, undecided = 0, below = 0;
};

// Piece by piece (x_- depends on x0): the entry velocities, the paper's bound, and the
// piece's lower bound of x (the certified min_gap for a single piece); sets x.entered,
// x.y_check and x.paper_bound.
AvoidScan scan_entries(FlowCtx& x) {
  AvoidScan r;
  bool first = true;
  for (const FlowPiece& pc : x.e.pieces) {
    const Interval half = x_minus(pc.p) / 2.0;
    double lower = pc.final_x_range.lo();
    for (const auto& st : pc.steps) lower = std::fmin(lower, pc.xy(st.enclosure)[0].lo());
    const EntryVelocity v = entry_velocity(pc, half, x.o);
    if (x.e.pieces.size() == 1) lower = x.gap.value.lo();
    if (!v.entered) {
      (lower > half.hi() ? r.vacuous : r.undecided) += 1;
      continue;
    }
    x.entered = true;
    const Interval yc = v.y;
    const Interval bound = reference_curve(pc.p, half, yc, Interval(0.0));
    x.y_check = first ? yc : Interval::hull(x.y_check, yc);
    x.paper_bound = first ? bound : Interval::hull(x.paper_bound, bound);
    first = false;
    if (!(bound.hi() <= lower)) ++r.below;
  }
  return r;
}

// L:collision_avoid where some piece enters x < x_-/2: the paper's bound beside min_gap.
void decide_entered(const FlowCtx& x, const AvoidScan& r, Claim& cl) {
  const Interval& gap = x.gap.value;
  cl.statement =
      "inf of x over the excursions into x < x_-/2 >= ((x_-/2)^-1 + "
      "(-y_check)/beta)^-1 in " +
      fmt_interval(x.paper_bound) + " (y_check in " + fmt_interval(x.y_check) +
      "): certified min_gap " + fmt_interval(gap) + ", ratio " + fmt_interval(gap / x.paper_bound);
  cl.margin = gap - x.paper_bound;
  cl.details["y_check"] = interval_pair(x.y_check);
  cl.details["paper_bound"] = interval_pair(x.paper_bound);
  cl.details["min_gap"] = interval_pair(gap);
  if (x.e.pieces.size() == 1 && x.paper_bound.lo() > gap.hi()) {
    cl.verdict = Verdict::refuted;
    cl.witness = {{"t", x.gap.t_at}};
  } else {
    cl.verdict = (r.below == 0 && r.undecided == 0) ? Verdict::proved : Verdict::inconclusive;
  }
}

Claim claim_avoid(FlowCtx& x, const ClaimUses&) {
  Claim cl;
  cl.id = "L:collision_avoid";
  cl.method =
      "the entries into x < x_-/2: bisection in time (depth 40) of the Taylor form of every step "
      "that can cross x = x_-/2 with y < 0 encloses the entry velocities, hence the most "
      "negative one, y_check; the paper's bound "
      "((x_-/2)^-1 + (-y_check)/beta)^-1 compared with the "
      "certified min_gap";
  if (!x.have_gap) {
    cl.statement = "not decided: the flow was not enclosed up to capture";
    cl.verdict = Verdict::inconclusive;
    return cl;
  }
  const AvoidScan r = scan_entries(x);
  cl.details = {{"pieces_never_entering", r.vacuous},
                {"pieces_undecided", r.undecided},
                {"pieces_not_separated_from_bound", r.below}};
  if (x.entered) {
    decide_entered(x, r, cl);
  } else {
    cl.statement = std::string(x.e.boundary ? "no trajectory from the boundary of the box enters"
                                            : "the enclosed trajectories never enter") +
                   " x < x_-/2 (min_gap " + fmt_interval(x.gap.value) +
                   ", x_-/2 = " + fmt_interval(x.xm2) + ")" +
                   (x.e.boundary ? "" : ": the lemma holds vacuously");
    cl.verdict = r.undecided == 0 ? Verdict::proved : Verdict::inconclusive;
    cl.margin = x.gap.value - x.xm2;
  }
  if (x.e.boundary) {
    cl.statement += "; checked on the trajectories from the boundary of the box (the " +
                    boundary_words(x) +
                    "); for those from its interior the lemma is the paper's proof, whose one "
                    "computed premise, the xi' inequality, is certified for every parameter "
                    "(L:collision_avoid/xi_prime)";
  }
  return cl;
}

// ---------------------------------------------------------------- structural identity

struct IdentityScan {
  long bad = 0, undecided = 0;
  double max_minus_u = -kInf;
};

// One piece: the chain rule and the integral of dU/dt on every step, and max -U.
void scan_identity_piece(const Params<Interval>& p, const FlowPiece& pc, IdentityScan& r) {
  const ode::Box<2> z0 = pc.xy(pc.start);
  const Interval U0 = U_of(p, z0[0], z0[1]);
  Interval integral(0.0);
  for (std::size_t j = 0; j < pc.steps.size(); ++j) {
    const auto& st = pc.steps[j];
    try {
      const ode::Box<2> z = pc.xy(st.enclosure);
      const auto b = B(p, z[0], z[1]);
      const Interval chain = b[1] + (p.alpha + p.beta / sqr(z[0])) * b[0];
      const Interval drift = -potential_prime(p, z[0]);
      if (!chain.overlaps(drift)) ++r.bad;
      integral = integral + pc.duration(j) * drift;
      const ode::Box<2> end = pc.xy(st.end);
      if (!(U_of(p, end[0], end[1]) - U0).overlaps(integral)) ++r.bad;
      r.max_minus_u = std::fmax(r.max_minus_u, (-U_of(p, z[0], z[1])).hi());
    } catch (const DomainError&) {
      ++r.undecided;  // max -U is then unknown on this step: no floor
    }
  }
  if (pc.captured) {
    const Interval mu = -U_of(p, pc.final_x_range, pc.final_y_range);
    r.max_minus_u = std::fmax(r.max_minus_u, mu.hi());
  }
}

// floor <= min_gap is proved only when every floor value lies below every value of min_gap.
// Over a box both are ranges over different trajectories, so overlapping ranges decide
// nothing (floor.lo stays a lower bound of min_gap by the pathwise-floor theorem, but that is
// the argument, not this check).
void decide_floor(const FlowCtx& x, Claim& cl) {
  cl.verdict = verdict_le(x.floor, x.gap.value);
  if (cl.verdict == Verdict::inconclusive) {
    cl.details["why"] =
        "the floor's range and min_gap's range overlap (over a box they belong to "
        "different trajectories)";
  }
  cl.statement +=
      ": floor " + fmt_lower(x.floor.lo(), 6) + " <= min_gap " + fmt_interval(x.gap.value);
  cl.margin = x.gap.value - x.floor;
}

Claim claim_identity(FlowCtx& x, const ClaimUses&) {
  const Params<Interval>& p = x.p;
  Claim cl;
  cl.id = "structural-identity";
  cl.statement =
      "along the enclosure dU/dt = -alpha (V(x/d) - v0) for U = y + alpha x - beta/x, U(t) - "
      "U(0) lies in the enclosure of -int_0^t alpha (V(x/d) - v0) at every step end, and the "
      "pathwise floor min{x0, r(max -U)} is a lower bound of min_gap";
  cl.method =
      "on every step: the chain rule B_2 + (alpha + beta/x^2) B_1 intersects -P'(x) (the model's "
      "B, U_of, potential_prime); the integral as the sum of h_j (-P'(x over step j)) (h_j a "
      "band slab's enclosed duration); max -U "
      "over the step enclosures and the final sublevel set's box";
  if (x.e.boundary) {
    cl.statement += "; checked along the enclosures of the " + boundary_words(x) +
                    ", whose max -U is that of the whole box (at every t the set -U > m lies "
                    "below a graph over x > 0, connected and unbounded, so it misses the region "
                    "bounded by phi_t(dB) when it misses the curve)";
  }
  IdentityScan r;
  for (const FlowPiece& pc : x.checked()) scan_identity_piece(p, pc, r);
  if (x.captured && r.undecided == 0) {
    x.floor = min(p.x0, pathwise_floor_root(p, Interval(r.max_minus_u)));
  }
  cl.details = {{"mismatches", r.bad},
                {"steps_undecided", r.undecided},
                {"max_minus_U", r.max_minus_u},
                {"pathwise_floor", interval_pair(x.floor)}};
  if (r.bad > 0) {
    cl.verdict = Verdict::refuted;
  } else if (r.undecided > 0 || !x.have_gap) {
    cl.verdict = Verdict::inconclusive;
  } else {
    decide_floor(x, cl);
  }
  return cl;
}

// ---------------------------------------------------------------- the rule table

const std::vector<ClaimRule<FlowCtx>>& flow_rules() {
  static const std::vector<ClaimRule<FlowCtx>> rules = {
      {{"T:absorbing",
        {"L:collision", "L:bottombox", "L:yinc", "L:collision_avoid", "P:decreasing"},
        ""},
       claim_absorbing},
      {{"P:decreasing", {"E:equil"}, ""}, claim_decreasing},
      {{"L:collision",
        {"P:decreasing"},
        "P:decreasing: E:compactset, which the proof uses, is the decrease of H; after capture, "
        "and for the solutions from the interior of a box covered through its boundary, it "
        "is not checked on enclosures"},
       claim_collision},
      {{"L:upperinvariant", {"R:Pstructure"}, ""}, claim_upperinvariant},
      {{"L:upperdriftright", {"L:upperinvariant"}, ""}, claim_driftright},
      {{"L:bottombox", {"L:upperinvariant", "L:upperdriftright", "L:collision"}, ""},
       claim_bottombox},
      {{"L:yinc", {"L:bottombox", "R:Pstructure"}, ""}, claim_yinc},
      {{"L:collision_avoid/xi_prime", {}, ""}, claim_xi_prime},
      {{"L:collision_avoid",
        {"R:Pstructure", "L:collision_avoid/xi_prime"},
        "L:collision_avoid/xi_prime: the lemma for the trajectories that are not enclosed one "
        "by one (the interior of a box of initial data covered through its boundary) is the "
        "paper's proof, whose one computed premise is this inequality"},
       claim_avoid},
      {{"structural-identity", {}, ""}, claim_identity},
  };
  return rules;
}

// ---------------------------------------------------------------- constants and findings

void add_constants(Certificate& c, const FlowCtx& x) {
  const CaptureStats k = capture_stats(x.e);
  c.constants.push_back({"x_minus", x.xm, "min{x0, x_inf} (E:xminusdef)"});
  if (x.have_gap) {
    c.constants.push_back(
        {"min_gap", x.gap.value,
         "min over t >= 0 of x_t (lo proved, hi attained at t = " + fmt_short(x.gap.t_at) + ")" +
             (x.e.boundary ? "; over the box, from its boundary (min x over phi_t(B) is "
                             "attained on phi_t(dB))"
                           : "")});
    c.constants.push_back({"min_gap_time", x.gap.t_range, "the times where x_t can be min_gap"});
    c.constants.push_back(
        {"capture_time", Interval(k.t_cap), "time at which the enclosure lies in the capture set"});
    c.constants.push_back({"capture_width", Interval(k.w_cap), "enclosure width at capture"});
    c.constants.push_back(
        {"pathwise_floor", x.floor, "min{x0, r(max -U)}, a lower bound of min_gap"});
  }
  if (x.entered) {
    c.constants.push_back({"y_check", x.y_check,
                           std::string("most negative velocity entering x < x_-/2") +
                               (x.e.boundary ? " (of the trajectories from the boundary)" : "")});
    c.constants.push_back({"collision_avoid_bound", x.paper_bound,
                           "((x_-/2)^-1 + (-y_check)/beta)^-1 (L:collision_avoid)"});
  }
  c.constants.push_back({"upperinvariant_margin", x.lemmas.m_upper,
                         "inf of dy/dt on (0, x_-/2) x {0} (L:upperinvariant, L:yinc)"});
}

// Where min_gap's upper end comes from (flow.hpp, certify_min_gap).
std::string attained_words(const MinGap& g) {
  if (!g.point_run) {
    return "an upper bound of x at t = " + fmt_short(g.t_at) +
           " over the enclosure of one piece, so below it for each of the piece's solutions";
  }
  return "attained by the solution from (x0, y0) = (" + fmt_interval(g.point[0]) + ", " +
         fmt_interval(g.point[1]) +
         "), a point of the scenario's initial data (a corner of a box rounded inward), "
         "enclosed on its own";
}

// min_gap, and L:collision_avoid's bound against it (when the enclosure reached capture).
void add_gap_findings(Certificate& c, const FlowCtx& x) {
  if (!x.have_gap) return;
  const Interval& gap = x.gap.value;
  std::ostringstream f;
  f << "Certified minimum gap: min_gap = " << fmt_interval(gap) << " at t in "
    << fmt_interval(x.gap.t_range) << " ("
    << (x.e.boundary ? boundary_words(x) + ", which give the box's minimum"
                     : std::to_string(x.e.pieces.size()) + " piece(s)")
    << "; branch and bound in time on the Taylor form of every step: " << x.gap.boxes << " boxes; "
    << x.gap.bisections << " bisections of the piece that set the lower end, each half enclosed "
    << "again" << (x.gap.out_of_time ? ", stopped by the time budget (--max-seconds)" : "")
    << "; the upper end " << attained_words(x.gap)
    << "); the pathwise floor min{x0, r(max -U)} gives " << fmt_lower(x.floor.lo(), 6)
    << " independently.";
  c.findings.push_back(f.str());
  if (x.entered) {
    c.findings.push_back(
        "L:collision_avoid, quantitatively: the paper's bound ((x_-/2)^-1 + "
        "(-y_check)/beta)^-1 = " +
        fmt_interval(x.paper_bound) + " against the certified min_gap " + fmt_interval(gap) +
        ": the bound is " + fmt_interval(gap / x.paper_bound) +
        " times smaller than the true minimum" +
        (x.e.boundary ? " (y_check over the trajectories from the box's boundary)." : "."));
  } else if (x.e.boundary) {
    c.findings.push_back(
        "No trajectory from the boundary of the box enters the boundary region "
        "x < x_-/2 (x_-/2 in " +
        fmt_interval(x.xm2) + " over the box).");
  } else {
    c.findings.push_back(
        "The trajectory never enters the boundary region x < x_-/2 = " + fmt_interval(x.xm2) +
        ": L:collision_avoid and the boundary-region lemmas are vacuous "
        "for this data (they are certified as inequalities all the same).");
  }
}

// A referee's reading of T:absorbing: the missing liminf x_t > 0, with the uniform bound.
std::string referee_liminf(const FlowCtx& x) {
  const Interval uniform = 1.0 / (1.0 / x.xm2 + x.yb / x.p.beta);
  std::ostringstream f;
  f << "Referee, T:absorbing (gap, closed): Poincare-Bendixson needs the omega-limit set inside "
       "the state space x > 0, i.e. liminf x_t > 0, but the proof only shows T = inf (the "
       "orbit's closure is placed in [0, xbar] x [-ybar, ybar], which meets the singular line "
       "x = 0). Closing argument: by E:compactset |y_t| <= ybar for all t, and the proof of "
       "L:collision_avoid applies to every excursion into x < x_-/2 (y increases there by "
       "L:yinc until the orbit enters Upper, where x increases by L:upperdriftright), with "
       "entry velocity >= -ybar; hence x_t >= ((x_-/2)^-1 + ybar/beta)^-1 = "
    << fmt_interval(uniform) << " for all t >= 0";
  if (x.have_gap) {
    f << " (certified min_gap " << fmt_interval(x.gap.value) << ": "
      << (uniform.hi() <= x.gap.value.lo() ? "consistent" : "**not separated**") << ")";
  }
  f << ".";
  return f.str();
}

// A referee's reading of the proofs of T:absorbing and the boundary-region lemmas (after the
// first, referee_liminf).
void add_referee_findings(Certificate& c, const FlowCtx& x) {
  c.findings.push_back(referee_liminf(x));
  c.findings.push_back(
      "Referee, T:absorbing (slip): the omega-limit argument says 'H must be periodic along "
      "periodic orbits, but t -> H(x_t, y_t) is strictly decreasing'; the trajectory is not the "
      "periodic orbit. Correct form: H(z_t) decreases to a limit H*, so H = H* on the invariant "
      "omega-limit set, hence dH/dt = 0 there, i.e. y = 0 on an invariant set, which is the "
      "equilibrium. This also covers the third case of Poincare-Bendixson (equilibria joined "
      "by homoclinic orbits), which the proof omits.");
  c.findings.push_back(
      "Referee, T:absorbing (gap, closed): 'globally asymptotically stable' also needs Lyapunov "
      "stability, which is not argued. It follows from H: its Hessian at (x_inf, 0) is "
      "diag(P''(x_inf), 1) with P''(x_inf) = " +
      fmt_interval(potential_second(x.p, x.xi)) +
      " > 0, so small sublevel sets of H are small invariant neighbourhoods; the certificate "
      "also proves the linearisation Hurwitz and uses the strict Lyapunov function W.");
  c.findings.push_back(
      "Referee, proof of T:absorbing (gap, closed): '(varphi(y_t), y_t) satisfies "
      "E:OV_deterministic_delta_0' is circular as written (it uses the true y_t). Fix: let "
      "y~ solve dy~/dt = B_2(varphi(y~), y~) from y_check and x~ = varphi(y~); then dx~/dt = "
      "varphi'(y~) B_2 = y~ because ff(y, Phi) = y / B_2(Phi, y), so (x~, y~) solves the ODE from "
      "(x_check, y_check) and equals (x, y) by uniqueness.");
  c.findings.push_back(
      "Referee, L:bottombox (slip): E:bottombox is claimed for t in [t_check, T), but x_{t_check} "
      "= x_-/2 (E:checkt and continuity) is not in (0, x_-/2), so (x, y) at t_check is not in "
      "Lower; the lemma holds on (t_check, T), which is all that L:yinc and the proof of "
      "T:absorbing use.");
  c.findings.push_back(
      "Referee, L:collision (imprecise, closed): 'by the uniqueness of the backward solution, "
      "lim (x_t, y_t) = (x*, y*)' is not the right reason; the standard one is that the field is "
      "bounded by some M on a compact neighbourhood K of (x*, y*) in the state space, so the "
      "solution through z_{t_n} in K exists for a time >= dist/M independent of n, beyond T.");
}

// The referee's reading of L:collision_avoid and the boundary-region lemmas, and why the
// certificate proves T:absorbing's stability half by W rather than by the paper's argument.
void add_method_findings(Certificate& c, const FlowCtx& x) {
  c.findings.push_back(
      "Referee, L:collision_avoid (typo and a step): the displayed xi' has V(varphi^2(y)/d) where "
      "V(varphi(y)/d) is meant (the certificate evaluates the paper's first form and its own "
      "form over one denominator, and they agree on every box); 'xi' <= 0 where varphi < R, so "
      "xi is decreasing' needs the usual argument for a positive part (if xi(y1) > 0 take the "
      "last zero y0 < y1: on (y0, y1] xi' < 0, so xi(y1) < 0, a contradiction). The inequality "
      "itself is strict: xi' = -varphi^2 (P' + alpha y) / (beta (varphi^2 P' + (alpha varphi^2 + "
      "beta) y)) < 0.");
  c.findings.push_back(
      "Referee, L:upperinvariant, L:upperdriftright, L:yinc: correct as written (the sign of dy/dt "
      "on y = 0 and on Lower is certified above with margin " +
      fmt_interval(x.lemmas.m_upper) + ").");
  c.findings.push_back(
      "T:absorbing's stability half: the paper invokes Poincare-Bendixson and the strict decrease "
      "of H. That argument is sound but does not give a proof a computer can check; the "
      "certificate replaces it by the strict Lyapunov function W = H + kappa (x - x_inf) y on a "
      "strip, whose derivative is a quadratic form in (x - x_inf, y) with coefficients depending "
      "on x only (P'(x) = (x - x_inf) P''(xi)), so definiteness is a one-dimensional interval "
      "check; H alone has dH/dt = -(alpha + beta/x^2) y^2, only <= 0, and would need LaSalle.");
}

// ---------------------------------------------------------------- the figure's data, markdown

// The step enclosures for the figure, at most about 20000 of them (dropped from flow.json by
// write_flow).
nlohmann::json figure_boxes(const FlowEnclosure& e) {
  nlohmann::json boxes = nlohmann::json::array();
  long total = 0;
  for (const FlowPiece& pc : e.pieces) total += static_cast<long>(pc.steps.size());
  const long stride = std::max<long>(1, total / 20000);
  long k = 0;
  for (const FlowPiece& pc : e.pieces) {
    for (const auto& st : pc.steps) {
      if (k++ % stride != 0) continue;
      try {
        const ode::Box<2> z = pc.xy(st.enclosure);
        boxes.push_back({z[0].lo(), z[0].hi(), z[1].lo(), z[1].hi()});
      } catch (const DomainError&) {
      }
    }
  }
  return boxes;
}

void add_extra(Certificate& c, const FlowCtx& x) {
  const CaptureSet* S = x.drawn();
  c.extra["figure"] = {{"enclosures", figure_boxes(x.e)},
                       {"kappa", S ? S->kappa : 0.0},
                       {"level", S ? S->level : 0.0},
                       {"xa", S ? S->xa : 0.0},
                       {"xb", S ? S->xb : 0.0},
                       {"y_check", x.entered ? x.y_check.lo() : 0.0},
                       {"entered", x.entered},
                       {"boundary", x.e.boundary},
                       {"capture_sets", x.sets.size()}};
  put_capture_sets(c.extra, x, false);
  c.extra["pieces"] = x.e.pieces.size();
  c.extra["cover"] = cover_name(x);
  c.extra["enclosure_seconds"] = x.e.seconds;
}

// For a single piece: x, y and H at about 40 step ends.
void step_table(std::ostringstream& md, const Params<Interval>& p, const FlowPiece& pc) {
  md << "| t at step end | x | y | H |\n|---|---|---|---|\n";
  const long n = static_cast<long>(pc.steps.size());
  const long every = std::max<long>(1, n / 40);
  for (long i = 0; i < n; ++i) {
    if (i % every != 0 && i != n - 1) continue;
    const auto& st = pc.steps[i];
    try {
      const ode::Box<2> z = pc.xy(st.end);
      md << "| " << fmt_short(st.t.hi()) << " | " << fmt_interval(z[0]) << " | "
         << fmt_interval(z[1]) << " | " << fmt_interval(H(p, z[0], z[1])) << " |\n";
    } catch (const DomainError&) {
    }
  }
  md << "\n";
}

std::string enclosure_markdown(const FlowCtx& x) {
  const CaptureStats k = capture_stats(x.e);
  const CaptureSet* S = x.capture();
  std::ostringstream md;
  md << "## The enclosure\n\n"
     << (x.e.boundary ? boundary_words(x)
                      : std::to_string(x.e.pieces.size()) +
                            " piece(s) of "
                            "initial data")
     << ", " << x.e.roots << " parameter box(es), " << k.steps << " validated steps in "
     << fmt_seconds(x.e.seconds) << " s; capture by t = " << fmt_short(k.t_cap) << " (width "
     << fmt_short(k.w_cap) << ")";
  if (S) {
    md << " in S = {" << fmt_short(S->xa) << " <= x <= " << fmt_short(S->xb)
       << ", W <= " << fmt_short(S->level) << "}, W = H + " << fmt_short(S->kappa)
       << " (x - x_inf) y, contained in " << fmt_interval(S->x_range) << " x "
       << fmt_interval(S->y_range);
  } else if (!x.sets.empty()) {
    md << " in " << capture_words(x) << "; the figure draws the first box's";
  }
  md << ".\n\n";
  if (x.e.boundary) md << kBoundaryCover << "\n\n";
  if (!x.e.pieces.empty() && x.e.pieces.size() == 1) step_table(md, x.p, x.e.pieces.front());
  return md.str();
}

// The enclosure is T:absorbing's computation and the lemmas were timed where they were
// computed (before run_claims, which times only the copy).
void keep_timings(std::vector<Claim>& claims, const FlowCtx& x) {
  for (Claim& cl : claims) {
    if (cl.id == "T:absorbing") cl.seconds += x.e.seconds;
    for (const Claim* l : {&x.lemmas.upperinvariant, &x.lemmas.yinc, &x.lemmas.xi_prime}) {
      if (cl.id == l->id) cl.seconds = l->seconds;
    }
  }
}

}  // namespace

std::vector<ClaimDecl> flow_claim_decls() {
  return declarations(flow_rules());
}

Certificate certify_flow(const Scenario& s, const FlowOptions& o) {
  FlowCtx x(s, o);
  Certificate c;
  c.proof = "flow";
  c.scenario = s;
  x.e = enclose_flow(x.p, o);
  x.captured = x.e.captured;
  if (x.captured) {
    x.gap = refine_min_gap(x.e, o);
    x.have_gap = true;
  }
  x.sets = root_sets(x.e);
  x.lemmas = flow_parameter_lemmas(x.p);
  c.claims = run_claims(flow_rules(), x);
  keep_timings(c.claims, x);
  add_constants(c, x);
  add_gap_findings(c, x);
  add_referee_findings(c, x);
  add_method_findings(c, x);
  add_extra(c, x);
  c.markdown_extra = enclosure_markdown(x);
  return c;
}

namespace {

std::string enclosures_data(const nlohmann::json& fig) {
  std::ostringstream d;
  d.precision(17);
  d << "# x_lo x_hi y_lo y_hi: the step enclosures\n";
  for (const auto& b : fig.value("enclosures", nlohmann::json::array())) {
    d << b[0].get<double>() << " " << b[1].get<double>() << " " << b[2].get<double>() << " "
      << b[3].get<double>() << "\n";
  }
  return d.str();
}

// The level set H = h0, the capture set's boundary W = level, the barrier phi_dagger and
// the reference curve R (midpoint parameters, double: for the picture only).
std::string curves_data(const Params<double>& p, const nlohmann::json& fig) {
  std::ostringstream d;
  d.precision(17);
  const double h = h0(p), xi = x_inf(p);
  const double kappa = fig.value("kappa", 0.0), level = fig.value("level", 0.0);
  const double xa = fig.value("xa", 0.0), xb = fig.value("xb", 0.0);
  d << "# x y_plus y_minus (H = h0)\n";
  const double x_hi = 3.0 * xi + p.x0;
  for (int i = 1; i <= 2000; ++i) {
    const double x = x_hi * i / 2000.0;
    const double r = 2.0 * (h - potential(p, x));
    if (r >= 0) d << x << " " << std::sqrt(r) << " " << -std::sqrt(r) << "\n";
  }
  d << "\n\n# x y_plus y_minus (W = level, the capture set)\n";
  for (int i = 0; i <= 2000 && xb > xa; ++i) {
    const double x = xa + (xb - xa) * i / 2000.0, u = x - xi;
    const double r = kappa * kappa * u * u - 2.0 * (potential(p, x) - level);
    if (r >= 0)
      d << x << " " << -kappa * u + std::sqrt(r) << " " << -kappa * u - std::sqrt(r) << "\n";
  }
  d << "\n\n# phi_dagger(y) y (the barrier of section 4)\n";
  const BarrierConstants<double> b = barrier_constants(p);
  for (int i = 0; i <= 400; ++i) {
    const double y = -b.ybar + 2 * b.ybar * i / 400.0;
    d << phi_dagger(p, b.K0, y) << " " << y << "\n";
  }
  if (fig.value("entered", false)) {
    d << "\n\n# R(y) y (L:collision_avoid's reference curve, y from y_check to 0)\n";
    const double xm2 = x_minus(p) / 2.0, yc = fig.value("y_check", 0.0);
    for (int i = 0; i <= 400; ++i) {
      const double y = yc * (1.0 - i / 400.0);
      d << reference_curve(p, xm2, yc, y) << " " << y << "\n";
    }
  }
  return d.str();
}

std::string flow_script(const Params<double>& p, const nlohmann::json& fig) {
  const double xm2 = x_minus(p) / 2.0;
  const bool boundary = fig.value("boundary", false);
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,700 noenhanced\n"
     << "set output 'flow.png'\n"
     << "set title 'Phase portrait: "
     << (boundary ? "the tubes of the boundary of the box" : "enclosures")
     << ", H = h0, capture set, boundary region'\n"
     << "set xlabel 'x (gap)'\nset ylabel 'y (relative velocity)'\nset key top right box opaque\n"
     << "set object 1 rect from graph 0, graph 0 to first " << xm2
     << ", graph 1 fc rgb '#f4dede' fs solid 0.5 noborder behind\n"
     << "set label 1 'x < x_-/2' at first " << xm2 / 2 << ", graph 0.95 center\n"
     << "plot 'flow-enclosures.dat' u (($1+$2)/2):(($3+$4)/2):1:2:3:4 w boxxyerror lc rgb "
        "'#3060c0' t '"
     << (boundary ? "step enclosures (boundary of the box)" : "step enclosures") << "', "
     << "'flow-curves.dat' i 0 u 1:2 w l lc rgb '#888888' t 'H = h0', '' i 0 u 1:3 w l lc rgb "
        "'#888888' notitle, "
     << "'' i 1 u 1:2 w l lw 2 lc rgb '#20a040' t '"
     << (fig.value("capture_sets", 1) > 1
             ? "capture set of parameter box 1 of " + std::to_string(fig.value("capture_sets", 1))
             : std::string("capture set W = level"))
     << "', '' i 1 u 1:3 w l lw 2 lc rgb '#20a040' notitle, "
     << "'' i 2 u 1:2 w l dt 2 lc rgb '#c07000' t 'phi_dagger'"
     << (fig.value("entered", false)
             ? ", '' i 3 u 1:2 w l lc rgb '#c02020' t 'R (L:collision_avoid)'"
             : "")
     << "\n";
  return gp.str();
}

}  // namespace

void write_flow(const Certificate& c, const std::filesystem::path& dir) {
  Certificate out = c;
  const nlohmann::json fig = out.extra.value("figure", nlohmann::json::object());
  out.extra.erase("figure");
  const Params<double> p = midpoint(out.scenario.enclosure());
  write_file_atomic(dir / "flow-enclosures.dat", enclosures_data(fig));
  write_file_atomic(dir / "flow-curves.dat", curves_data(p, fig));
  write_file_atomic(dir / "flow.gp", flow_script(p, fig));
  const FigureOutcome fig_outcome = run_gnuplot(dir, "flow.gp", "flow.png");
  out.markdown_extra += "## Figure\n\n" +
                        (fig_outcome.drawn ? std::string("![phase portrait](flow.png)\n\n")
                                           : "Not drawn: " + fig_outcome.note + "\n\n") +
                        "Data: `flow-enclosures.dat`, `flow-curves.dat`; script: `flow.gp`.\n\n";
  write_certificate(out, dir);
}

}  // namespace ovm
