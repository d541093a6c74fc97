// The flow certificate: claims, constants and findings from the enclosure (flow.cpp), the
// boundary-region lemmas as interval inequalities, and the phase portrait.
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/certificates/flow.hpp"
#include "ovm/certificates/flow_lemmas.hpp"
#include "ovm/certificates/part_claims.hpp"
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

}  // namespace

Certificate certify_flow(const Scenario& s, const FlowOptions& o) {
  const Params<Interval> p = s.enclosure();
  Certificate c;
  c.proof = "flow";
  c.scenario = s;

  FlowEnclosure e;
  MinGap gap;
  bool have_gap = false;
  const Interval xi = x_inf(p);
  const Interval xm = x_minus(p);
  const Interval xm2 = xm / 2.0;
  const Interval hz = h0(p);
  const Interval yb = ybar(p);

  // ---------------------------------------------------------------- T:absorbing
  Claim absorbing = timed_claim([&] {
    Claim cl;
    cl.id = "T:absorbing";
    e = enclose_flow(p, o);
    // Local asymptotic stability: the linearisation at (x_inf, 0) has trace -(alpha +
    // beta/x_inf^2) < 0 and determinant P''(x_inf) > 0.
    const Interval det = potential_second(p, xi);
    const Interval trace = -(p.alpha + p.beta / sqr(xi));
    const bool hurwitz = det.lo() > 0 && trace.hi() < 0;
    double t_cap = 0, w_cap = 0, t_final = 0;
    long steps = 0;
    for (const FlowPiece& pc : e.pieces) {
      t_cap = std::fmax(t_cap, pc.capture_time);
      w_cap = std::fmax(w_cap, pc.capture_width);
      t_final = std::fmax(t_final, pc.final_time);
      steps += static_cast<long>(pc.steps.size());
    }
    const CaptureSet* S = e.pieces.empty() ? nullptr : &e.pieces.front().capture;
    std::ostringstream st;
    st << "for every initial point of the scenario" << (s.is_box() ? "'s box" : "")
       << ": the solution exists for all t >= 0 (T = inf) and converges to (x_inf, 0); "
       << "the enclosure enters the capture set S = {" << (S ? fmt_short(S->xa) : "?")
       << " <= x <= " << (S ? fmt_short(S->xb) : "?")
       << ", H + kappa (x - x_inf) y <= " << (S ? fmt_short(S->level) : "?")
       << "} (kappa = " << (S ? fmt_short(S->kappa) : "?") << ") by t = " << fmt_short(t_cap)
       << ", width " << fmt_short(w_cap) << " there";
    cl.statement = st.str();
    cl.method =
        "validated Taylor integration (ode.hpp, Lohner QR) of E:B_dynamic in " +
        coords_name(e.pieces.empty() ? FlowCoordinates::xy : e.pieces.front().coordinates) +
        " coordinates with x > 0 enforced on every step, until the end box lies in S; S is "
        "forward invariant and attracting: W = H + kappa (x - x_inf) y has dW/dt = -[kappa g u^2 "
        "+ kappa b u y + (b - kappa) y^2] (u = x - x_inf, b = alpha + beta/x^2, g = P'(x)/u = "
        "P''(xi)), a form proved positive definite for every x of the strip by interval "
        "bisection (g over hull(X, x_inf), 4 (b - kappa) g > kappa b^2), and min_y W = P - "
        "kappa^2 u^2/2 > level on both sides of the strip, so S is compact, no solution leaves "
        "it, W decreases strictly off the equilibrium and the omega-limit set is (x_inf, 0); "
        "the linearisation is Hurwitz (trace " +
        fmt_interval(trace) + ", det " + fmt_interval(det) + ")";
    nlohmann::json set = nlohmann::json::object();
    if (S) {
      set = {{"kappa", S->kappa},
             {"level", S->level},
             {"xa", S->xa},
             {"xb", S->xb},
             {"x_range", interval_pair(S->x_range)},
             {"y_range", interval_pair(S->y_range)},
             {"definiteness_boxes", S->boxes}};
    }
    cl.details = {
        {"pieces", e.pieces.size()}, {"parameter_boxes", e.roots}, {"steps", steps},
        {"capture_time", t_cap},     {"capture_width", w_cap},     {"enclosed_until", t_final},
        {"capture_set", set},        {"diagnostic", e.diagnostic}};
    if (!e.captured) {
      cl.verdict = Verdict::inconclusive;
      cl.statement += "; not proved: " + e.diagnostic;
    } else {
      cl.verdict = hurwitz ? Verdict::proved : Verdict::inconclusive;
    }
    return cl;
  });
  const bool captured = e.captured;
  // The checks along the enclosure run only when it reached capture (otherwise they cannot be
  // proved, and a long failed run would make them slow).
  const std::vector<FlowPiece> none;
  const std::vector<FlowPiece>& checked = captured ? e.pieces : none;

  if (captured) {
    gap = certify_min_gap(e, o);
    have_gap = true;
  }

  // ---------------------------------------------------------------- P:decreasing
  Claim decreasing = timed_claim([&] {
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
    long bad_identity = 0, bad_order = 0, not_isolated = 0, steps = 0, undecided = 0;
    double sup_dh = -kInf;
    for (const FlowPiece& pc : checked) {
      double running = hz.hi();
      for (const auto& st : pc.steps) {
        ++steps;
        try {
          const ode::Box<2> z = pc.xy(st.enclosure);
          const Interval identity = dH_dt(p, z[0], z[1]);
          const auto b = B(p, z[0], z[1]);
          const Interval chain = potential_prime(p, z[0]) * z[1] + z[1] * b[1];
          if (!identity.overlaps(chain)) ++bad_identity;
          sup_dh = std::fmax(sup_dh, identity.hi());
          if (z[1].contains(0.0) && b[1].contains(0.0)) ++not_isolated;
          const ode::Box<2> end = pc.xy(st.end);
          const Interval h = H(p, end[0], end[1]);
          if (h.lo() > running) ++bad_order;
          running = std::fmin(running, h.hi());
        } catch (const DomainError&) {
          ++undecided;  // an enclosure outside a formula's domain decides nothing
        }
      }
    }
    cl.margin = Interval(-sup_dh);
    cl.details = {{"steps", steps},
                  {"sup_dH_dt_over_steps", sup_dh},
                  {"identity_mismatches", bad_identity},
                  {"order_violations", bad_order},
                  {"steps_undecided", undecided},
                  {"steps_without_isolated_zero", not_isolated}};
    if (bad_order > 0 || bad_identity > 0) {
      cl.verdict = Verdict::refuted;
    } else if (undecided > 0) {
      cl.verdict = Verdict::inconclusive;
      cl.details["why"] = "steps whose enclosure left a formula's domain";
    } else {
      cl.verdict = (captured && sup_dh <= 0) ? Verdict::proved : Verdict::inconclusive;
    }
    return cl;
  });

  // ---------------------------------------------------------------- L:collision
  Claim collision = timed_claim([&] {
    Claim cl;
    cl.id = "L:collision";
    cl.statement =
        "T = inf for this data (T:absorbing), so the premise of L:collision fails; what its proof "
        "uses, E:compactset (x_t, y_t) in (0, xbar] x [-ybar, ybar], holds on every step "
        "enclosure up to capture (and after, since H <= h0)";
    cl.method =
        "every step's a-priori enclosure has x > 0 (enforced by the integrator), |y| <= ybar.lo "
        "and P(x) <= (h0 + 1).lo (which gives x <= xbar, P being increasing right of x_inf)";
    long outside = 0;
    for (const FlowPiece& pc : checked) {
      for (const auto& st : pc.steps) {
        try {
          const ode::Box<2> z = pc.xy(st.enclosure);
          const bool in =
              z[0].lo() > 0 && z[1].mag() <= yb.lo() && potential(p, z[0]).hi() <= (hz + 1.0).lo();
          if (!in) ++outside;
        } catch (const DomainError&) {
          ++outside;
        }
      }
    }
    cl.details = {{"steps_outside", outside}};
    cl.verdict = (captured && outside == 0) ? Verdict::proved : Verdict::inconclusive;
    return cl;
  });

  // ---------------------------------------------------------------- boundary-region lemmas
  const FlowLemmas lemmas = flow_parameter_lemmas(p);
  const Claim& upperinvariant = lemmas.upperinvariant;
  const Claim& yinc = lemmas.yinc;
  const Claim& xi_claim = lemmas.xi_prime;
  const Interval m_upper = lemmas.m_upper;
  const bool upper_ok = upperinvariant.verdict == Verdict::proved;

  Claim driftright = timed_claim([&] {
    Claim cl;
    cl.id = "L:upperdriftright";
    cl.statement = "if (x_t', y_t') in Upper then x_t >= x_t' for t > t' (while x < x_-/2)";
    cl.method =
        "dx/dt = y >= 0 in Upper, which is invariant by L:upperinvariant (the paper's one-line "
        "proof; nothing else to compute)";
    cl.verdict = upper_ok ? Verdict::proved : Verdict::inconclusive;
    return cl;
  });

  Claim bottombox = timed_claim([&] {
    Claim cl;
    cl.id = "L:bottombox";
    cl.statement =
        "under the contradiction hypothesis T < inf, (x_t, y_t) in Lower for t in [t_check, T); "
        "for this data T = inf (T:absorbing), so the hypothesis fails";
    cl.method =
        "the paper's argument from L:upperinvariant, L:upperdriftright and L:collision (each "
        "certified here); nothing else to compute";
    cl.verdict = (upper_ok && captured) ? Verdict::proved : Verdict::inconclusive;
    return cl;
  });

  // ---------------------------------------------------------------- L:collision_avoid
  Interval y_check(-kInf, kInf), paper_bound(0.0);
  bool entered = false;
  Claim avoid = timed_claim([&] {
    Claim cl;
    cl.id = "L:collision_avoid";
    cl.method =
        "the entries into x < x_-/2: bisection in time (depth 40) of the Taylor form of every step "
        "that can cross x = x_-/2 with y < 0 encloses the entry velocities, hence the most "
        "negative one, y_check; the paper's bound "
        "((x_-/2)^-1 + (-y_check)/beta)^-1 compared with the "
        "certified min_gap";
    if (!have_gap) {
      cl.statement = "not decided: the flow was not enclosed up to capture";
      cl.verdict = Verdict::inconclusive;
      return cl;
    }
    // Piece by piece (x_- depends on x0): the entry velocities, the paper's bound, and the
    // piece's lower bound of x (the certified min_gap for a single piece).
    long vacuous = 0, undecided = 0, below = 0;
    bool first = true;
    for (const FlowPiece& pc : e.pieces) {
      const Interval half = x_minus(pc.p) / 2.0;
      double lower = pc.final_x_range.lo();
      for (const auto& st : pc.steps) lower = std::fmin(lower, pc.xy(st.enclosure)[0].lo());
      const EntryVelocity v = entry_velocity(pc, half, o);
      if (e.pieces.size() == 1) lower = gap.value.lo();
      if (!v.entered) {
        (lower > half.hi() ? vacuous : undecided) += 1;
        continue;
      }
      entered = true;
      const Interval yc = v.y;
      const Interval bound = reference_curve(pc.p, half, yc, Interval(0.0));
      y_check = first ? yc : Interval::hull(y_check, yc);
      paper_bound = first ? bound : Interval::hull(paper_bound, bound);
      first = false;
      if (!(bound.hi() <= lower)) ++below;
    }
    cl.details = {{"pieces_never_entering", vacuous},
                  {"pieces_undecided", undecided},
                  {"pieces_not_separated_from_bound", below}};
    if (!entered) {
      cl.statement = "the trajectory never enters x < x_-/2 (min_gap " + fmt_interval(gap.value) +
                     ", x_-/2 = " + fmt_interval(xm2) + "): the lemma holds vacuously";
      cl.verdict = undecided == 0 ? Verdict::proved : Verdict::inconclusive;
      cl.margin = gap.value - xm2;
      return cl;
    }
    cl.statement =
        "inf of x over the excursions into x < x_-/2 >= ((x_-/2)^-1 + "
        "(-y_check)/beta)^-1 in " +
        fmt_interval(paper_bound) + " (y_check in " + fmt_interval(y_check) +
        "): certified min_gap " + fmt_interval(gap.value) + ", ratio " +
        fmt_interval(gap.value / paper_bound);
    cl.margin = gap.value - paper_bound;
    cl.details["y_check"] = interval_pair(y_check);
    cl.details["paper_bound"] = interval_pair(paper_bound);
    cl.details["min_gap"] = interval_pair(gap.value);
    if (e.pieces.size() == 1 && paper_bound.lo() > gap.value.hi()) {
      cl.verdict = Verdict::refuted;
      cl.witness = {{"t", gap.t_at}};
    } else {
      cl.verdict = (below == 0 && undecided == 0) ? Verdict::proved : Verdict::inconclusive;
    }
    return cl;
  });

  // ---------------------------------------------------------------- structural identity
  Interval floor(0.0);
  Claim identity = timed_claim([&] {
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
    long bad = 0, undecided = 0;
    double max_minus_u = -kInf;
    for (const FlowPiece& pc : checked) {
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
          if (!chain.overlaps(drift)) ++bad;
          integral = integral + pc.duration(j) * drift;
          const ode::Box<2> end = pc.xy(st.end);
          if (!(U_of(p, end[0], end[1]) - U0).overlaps(integral)) ++bad;
          max_minus_u = std::fmax(max_minus_u, (-U_of(p, z[0], z[1])).hi());
        } catch (const DomainError&) {
          ++undecided;  // max -U is then unknown on this step: no floor
        }
      }
      if (pc.captured) {
        const Interval mu = -U_of(p, pc.final_x_range, pc.final_y_range);
        max_minus_u = std::fmax(max_minus_u, mu.hi());
      }
    }
    if (captured && undecided == 0) {
      floor = min(p.x0, pathwise_floor_root(p, Interval(max_minus_u)));
    }
    cl.details = {{"mismatches", bad},
                  {"steps_undecided", undecided},
                  {"max_minus_U", max_minus_u},
                  {"pathwise_floor", interval_pair(floor)}};
    if (bad > 0) {
      cl.verdict = Verdict::refuted;
    } else if (undecided > 0 || !have_gap) {
      cl.verdict = Verdict::inconclusive;
    } else {
      // floor <= min_gap is proved only when every floor value lies below every value of
      // min_gap. Over a box both are ranges over different trajectories, so overlapping ranges
      // decide nothing (floor.lo stays a lower bound of min_gap by the pathwise-floor theorem,
      // but that is the argument, not this check).
      cl.verdict = verdict_le(floor, gap.value);
      if (cl.verdict == Verdict::inconclusive) {
        cl.details["why"] =
            "the floor's range and min_gap's range overlap (over a box they belong to "
            "different trajectories)";
      }
      cl.statement +=
          ": floor " + fmt_lower(floor.lo(), 6) + " <= min_gap " + fmt_interval(gap.value);
      cl.margin = gap.value - floor;
    }
    return cl;
  });

  c.claims = {absorbing, decreasing, collision, upperinvariant, driftright,
              bottombox, yinc,       xi_claim,  avoid,          identity};
  apply_declared_uses(c);  // part_claims.cpp: each claim proved only when its uses are

  // ---------------------------------------------------------------- constants and findings
  double t_cap = 0, w_cap = 0;
  for (const FlowPiece& pc : e.pieces) {
    t_cap = std::fmax(t_cap, pc.capture_time);
    w_cap = std::fmax(w_cap, pc.capture_width);
  }
  c.constants.push_back({"x_minus", xm, "min{x0, x_inf} (E:xminusdef)"});
  if (have_gap) {
    c.constants.push_back(
        {"min_gap", gap.value,
         "min over t >= 0 of x_t (lo proved, hi attained at t = " + fmt_short(gap.t_at) + ")"});
    c.constants.push_back({"min_gap_time", gap.t_range, "the times where x_t can be min_gap"});
    c.constants.push_back(
        {"capture_time", Interval(t_cap), "time at which the enclosure lies in the capture set"});
    c.constants.push_back({"capture_width", Interval(w_cap), "enclosure width at capture"});
    c.constants.push_back(
        {"pathwise_floor", floor, "min{x0, r(max -U)}, a lower bound of min_gap"});
  }
  if (entered) {
    c.constants.push_back({"y_check", y_check, "most negative velocity entering x < x_-/2"});
    c.constants.push_back({"collision_avoid_bound", paper_bound,
                           "((x_-/2)^-1 + (-y_check)/beta)^-1 (L:collision_avoid)"});
  }
  c.constants.push_back({"upperinvariant_margin", m_upper,
                         "inf of dy/dt on (0, x_-/2) x {0} (L:upperinvariant, L:yinc)"});

  if (have_gap) {
    std::ostringstream f;
    f << "Certified minimum gap: min_gap = " << fmt_interval(gap.value) << " at t in "
      << fmt_interval(gap.t_range) << " (" << e.pieces.size() << " piece(s), branch and bound "
      << "in time on the Taylor form of every step: " << gap.boxes << " boxes); the pathwise "
      << "floor min{x0, r(max -U)} gives " << fmt_lower(floor.lo(), 6) << " independently.";
    c.findings.push_back(f.str());
    if (entered) {
      c.findings.push_back(
          "L:collision_avoid, quantitatively: the paper's bound ((x_-/2)^-1 + "
          "(-y_check)/beta)^-1 = " +
          fmt_interval(paper_bound) + " against the certified min_gap " + fmt_interval(gap.value) +
          ": the bound is " + fmt_interval(gap.value / paper_bound) +
          " times smaller than the true minimum.");
    } else {
      c.findings.push_back(
          "The trajectory never enters the boundary region x < x_-/2 = " + fmt_interval(xm2) +
          ": L:collision_avoid and the boundary-region lemmas are vacuous "
          "for this data (they are certified as inequalities all the same).");
    }
  }
  // A referee's reading of the proofs of T:absorbing and the boundary-region lemmas.
  const Interval uniform = 1.0 / (1.0 / xm2 + yb / p.beta);
  {
    std::ostringstream f;
    f << "Referee, T:absorbing (gap, closed): Poincare-Bendixson needs the omega-limit set inside "
         "the state space x > 0, i.e. liminf x_t > 0, but the proof only shows T = inf (the "
         "orbit's closure is placed in [0, xbar] x [-ybar, ybar], which meets the singular line "
         "x = 0). Closing argument: by E:compactset |y_t| <= ybar for all t, and the proof of "
         "L:collision_avoid applies to every excursion into x < x_-/2 (y increases there by "
         "L:yinc until the orbit enters Upper, where x increases by L:upperdriftright), with "
         "entry velocity >= -ybar; hence x_t >= ((x_-/2)^-1 + ybar/beta)^-1 = "
      << fmt_interval(uniform) << " for all t >= 0";
    if (have_gap) {
      f << " (certified min_gap " << fmt_interval(gap.value) << ": "
        << (uniform.hi() <= gap.value.lo() ? "consistent" : "**not separated**") << ")";
    }
    f << ".";
    c.findings.push_back(f.str());
  }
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
      fmt_interval(potential_second(p, xi)) +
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
      fmt_interval(m_upper) + ").");
  c.findings.push_back(
      "T:absorbing's stability half: the paper invokes Poincare-Bendixson and the strict decrease "
      "of H. That argument is sound but does not give a proof a computer can check; the "
      "certificate replaces it by the strict Lyapunov function W = H + kappa (x - x_inf) y on a "
      "strip, whose derivative is a quadratic form in (x - x_inf, y) with coefficients depending "
      "on x only (P'(x) = (x - x_inf) P''(xi)), so definiteness is a one-dimensional interval "
      "check; H alone has dH/dt = -(alpha + beta/x^2) y^2, only <= 0, and would need LaSalle.");

  // The figure's data (dropped from flow.json by write_flow).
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
  const CaptureSet* S = e.pieces.empty() ? nullptr : &e.pieces.front().capture;
  c.extra["figure"] = {{"enclosures", boxes},         {"kappa", S ? S->kappa : 0.0},
                       {"level", S ? S->level : 0.0}, {"xa", S ? S->xa : 0.0},
                       {"xb", S ? S->xb : 0.0},       {"y_check", entered ? y_check.lo() : 0.0},
                       {"entered", entered}};
  nlohmann::json set = nlohmann::json::object();
  if (S) {
    set = {{"kappa", S->kappa},
           {"level", S->level},
           {"xa", S->xa},
           {"xb", S->xb},
           {"x_range", interval_pair(S->x_range)},
           {"y_range", interval_pair(S->y_range)}};
  }
  c.extra["capture_set"] = set;
  c.extra["pieces"] = e.pieces.size();
  c.extra["enclosure_seconds"] = e.seconds;

  std::ostringstream md;
  md << "## The enclosure\n\n"
     << e.pieces.size() << " piece(s) of initial data, " << e.roots << " parameter box(es), "
     << total << " validated steps in " << fmt_seconds(e.seconds)
     << " s; capture by t = " << fmt_short(t_cap) << " (width " << fmt_short(w_cap) << ")";
  if (S) {
    md << " in S = {" << fmt_short(S->xa) << " <= x <= " << fmt_short(S->xb)
       << ", W <= " << fmt_short(S->level) << "}, W = H + " << fmt_short(S->kappa)
       << " (x - x_inf) y, contained in " << fmt_interval(S->x_range) << " x "
       << fmt_interval(S->y_range);
  }
  md << ".\n\n";
  if (!e.pieces.empty() && e.pieces.size() == 1) {
    const FlowPiece& pc = e.pieces.front();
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
  c.markdown_extra = md.str();
  return c;
}

void write_flow(const Certificate& c, const std::filesystem::path& dir) {
  Certificate out = c;
  const nlohmann::json fig = out.extra.value("figure", nlohmann::json::object());
  out.extra.erase("figure");
  const Params<double> p = midpoint(out.scenario.enclosure());
  {
    std::ostringstream d;
    d.precision(17);
    d << "# x_lo x_hi y_lo y_hi: the step enclosures\n";
    for (const auto& b : fig.value("enclosures", nlohmann::json::array())) {
      d << b[0].get<double>() << " " << b[1].get<double>() << " " << b[2].get<double>() << " "
        << b[3].get<double>() << "\n";
    }
    write_file_atomic(dir / "flow-enclosures.dat", d.str());
  }
  {
    // The level set H = h0, the capture set's boundary W = level, the barrier phi_dagger and
    // the reference curve R (midpoint parameters, double: for the picture only).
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
    write_file_atomic(dir / "flow-curves.dat", d.str());
  }
  const double xm2 = x_minus(p) / 2.0;
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,700 noenhanced\n"
     << "set output 'flow.png'\n"
     << "set title 'Phase portrait: enclosures, H = h0, capture set, boundary region'\n"
     << "set xlabel 'x (gap)'\nset ylabel 'y (relative velocity)'\nset key top right box opaque\n"
     << "set object 1 rect from graph 0, graph 0 to first " << xm2
     << ", graph 1 fc rgb '#f4dede' fs solid 0.5 noborder behind\n"
     << "set label 1 'x < x_-/2' at first " << xm2 / 2 << ", graph 0.95 center\n"
     << "plot 'flow-enclosures.dat' u (($1+$2)/2):(($3+$4)/2):1:2:3:4 w boxxyerror lc rgb "
        "'#3060c0' t 'step enclosures', "
     << "'flow-curves.dat' i 0 u 1:2 w l lc rgb '#888888' t 'H = h0', '' i 0 u 1:3 w l lc rgb "
        "'#888888' notitle, "
     << "'' i 1 u 1:2 w l lw 2 lc rgb '#20a040' t 'capture set W = level', '' i 1 u 1:3 w l lw 2 "
        "lc rgb '#20a040' notitle, "
     << "'' i 2 u 1:2 w l dt 2 lc rgb '#c07000' t 'phi_dagger'"
     << (fig.value("entered", false)
             ? ", '' i 3 u 1:2 w l lc rgb '#c02020' t 'R (L:collision_avoid)'"
             : "")
     << "\n";
  write_file_atomic(dir / "flow.gp", gp.str());
  const FigureOutcome fig_outcome = run_gnuplot(dir, "flow.gp", "flow.png");
  out.markdown_extra += "## Figure\n\n" +
                        (fig_outcome.drawn ? std::string("![phase portrait](flow.png)\n\n")
                                           : "Not drawn: " + fig_outcome.note + "\n\n") +
                        "Data: `flow-enclosures.dat`, `flow-curves.dat`; script: `flow.gp`.\n\n";
  write_certificate(out, dir);
}

}  // namespace ovm
