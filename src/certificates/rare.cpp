#include "ovm/certificates/rare.hpp"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/rare_barrier.hpp"
#include "ovm/certificates/small_noise.hpp"
#include "ovm/io/progress.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/action.hpp"
#include "ovm/simulation/cost_to_go.hpp"
#include "ovm/simulation/sde.hpp"
#include "ovm/simulation/stats.hpp"

namespace ovm {

namespace {

using nlohmann::json;

const char* const kBruteForce = "AMS/brute-force";
const char* const kExceedanceAms = "T:Hbounded/exponential (AMS)";
const char* const kNearCollisionAms = "T:main/near-collision (AMS)";

std::string num(double x, int digits = 4) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// The cells of the check: an event (with its threshold) at one eps and one dt.
struct Cell {
  ams::Event event;
  double r = 0;      // near collision: the simulation's threshold
  Interval r_bound;  // the threshold interval the bound is taken over
  std::string r_name;
  double eps = 0, dt = 0;
  std::uint64_t seed = 0;
  std::shared_ptr<const ams::CostToGo> cost_to_go;  // the AMS coordinate (null: the simple one)
  std::string coordinate;                           // "cost-to-go", or "simple" and why
};

struct Outcome {
  ams::Estimate a;
  double bound = 1;
  Verdict bound_verdict = Verdict::consistent;
  bool mc = false;
  std::uint64_t mc_events = 0, mc_paths = 0;
  BinomialInterval mc_ci{0, 1, 0.95};
  bool overlap = true;
  std::uint64_t capped = 0, extinct = 0;
  double iterations = 0;
};

ams::Config ams_config(const Params<double>& p, const RareOptions& o, const Cell& c) {
  ams::Config a;
  a.p = p;
  a.event = c.event;
  a.eps = c.eps;
  a.dt = c.dt;
  a.steps = sde::steps_for(o.L, c.dt);
  a.h_exceed = h0(p) + 1.0;
  a.r = c.r;
  a.particles = o.particles;
  a.replicas = o.replicas;
  a.seed = c.seed;
  a.time_weight = o.time_weight;
  a.cost_to_go = c.cost_to_go;
  return a;
}

// The AMS estimate of a cell beside the rigorous bound of its event.
void run_ams(const Params<double>& p, const SmallNoiseConstants& snk, const RareOptions& o,
             const Cell& c, Outcome& out) {
  out.a = ams::estimate(ams_config(p, o, c), o.threads, o.level);
  for (const ams::Replica& r : out.a.replicas) {
    out.extinct += r.extinct;
    out.iterations += static_cast<double>(r.iterations) / static_cast<double>(o.replicas);
  }
  out.capped = out.a.capped;
  out.bound = c.event == ams::Event::exceedance
                  ? exceedance_bound(snk, c.eps, o.L)
                  : near_collision_bound(snk, c.r_bound, c.eps, o.L, false);
  // Refuted only when the whole interval lies above the bound.
  out.bound_verdict = out.a.lo > out.bound ? Verdict::refuted : Verdict::consistent;
  if (out.capped > 0 || out.a.all_extinct) out.bound_verdict = Verdict::inconclusive;
}

// Brute-force Monte Carlo of the same cell (the same scheme), its Clopper-Pearson interval
// against the AMS interval.
void run_brute_force(const Params<double>& p, const RareOptions& o, const Cell& c, Outcome& out) {
  sde::Config m;
  m.p = p;
  m.eps = c.eps;
  m.dt = c.dt;
  m.steps = sde::steps_for(o.L, c.dt);
  m.seed = c.seed;
  m.levels = sde::default_levels(p);
  m.levels.x_near = c.event == ams::Event::near_collision ? c.r : 0.0;
  const std::vector<sde::PathResult> res = sde::simulate(m, o.mc_paths, o.threads);
  for (const sde::PathResult& r : res) {
    out.mc_events += c.event == ams::Event::exceedance ? r.n_H >= 1 : r.n_r >= 1;
  }
  out.mc = true;
  out.mc_paths = o.mc_paths;
  out.mc_ci = clopper_pearson(out.mc_events, o.mc_paths, o.level);
  out.overlap = out.a.lo <= out.mc_ci.hi && out.mc_ci.lo <= out.a.hi;
}

Outcome run_cell(const Params<double>& p, const SmallNoiseConstants& snk, const RareOptions& o,
                 const Cell& c, bool with_mc) {
  Outcome out;
  run_ams(p, snk, o, c, out);
  if (with_mc) run_brute_force(p, o, c, out);
  return out;
}

// Path-steps brute force would need for the same relative half-width h at level z:
// n = z^2 (1 - p) / (p h^2) paths of `steps` steps.
double brute_force_steps(double p, double h, double z, std::int64_t steps) {
  if (!(p > 0) || !(h > 0) || !std::isfinite(h)) return NAN;
  return z * z * (1 - p) / (p * h * h) * static_cast<double>(steps);
}

json row_json(const Cell& c, const Outcome& r, const RareOptions& o) {
  json j = {{"event", ams::event_name(c.event)},
            {"eps", c.eps},
            {"L", o.L},
            {"dt", c.dt},
            {"seed", c.seed},
            {"particles", o.particles},
            {"replicas", o.replicas},
            {"time_weight", o.time_weight},
            {"coordinate", c.coordinate},
            {"all_extinct", r.a.all_extinct},
            {"estimate", r.a.mean},
            {"sd", r.a.sd},
            {"ci", {r.a.lo, r.a.hi}},
            {"ci_level", r.a.level},
            {"ci_method", "Student t over independent replicas"},
            {"rel_halfwidth", std::isfinite(r.a.rel_halfwidth) ? json(r.a.rel_halfwidth) : json()},
            {"eps2_log_estimate", r.a.mean > 0 ? json(c.eps * c.eps * std::log(r.a.mean)) : json()},
            {"iterations_mean", r.iterations},
            {"path_steps", r.a.path_steps},
            {"seconds", r.a.seconds},
            {"cpu_seconds", r.a.cpu_seconds},
            {"extinct_replicas", r.extinct},
            {"capped_replicas", r.capped},
            {"lower_only", r.a.lower_only},
            {"largest_replica_share", r.a.largest_share},
            {"bound", r.bound},
            {"eps2_log_bound", c.eps * c.eps * std::log(r.bound)},
            {"bound_verdict", to_string(r.bound_verdict)}};
  if (c.event == ams::Event::near_collision) j["r"] = c.r, j["r_name"] = c.r_name;
  if (r.mc) {
    j["mc"] = {{"paths", r.mc_paths},
               {"events", r.mc_events},
               {"ci", {r.mc_ci.lo, r.mc_ci.hi}},
               {"overlap", r.overlap}};
  }
  return j;
}

// The large-deviation rate of one event (and threshold): the minimum action (numerical) and
// the rigorous lower bracket from the bounds' limits.
struct RateRow {
  ams::Event event;
  double r = 0;
  std::string r_name;
  double lower = 0;
  ldp::ActionResult action;
  double cost_to_go = 0;  // V(0, x0, y0) of the dynamic programming (cost_to_go.hpp)
  std::string observed;   // eps: eps^2 log P of the AMS estimates
};

// The state of the part: the parameters, the thresholds, the estimates and the rates.
struct RareCtx {
  const RareOptions& o;
  Params<Interval> pe;
  Params<double> p;
  SmallNoiseConstants snk;
  double z = 0;                                    // the normal quantile of the level
  double r_D = 0;                                  // the simulation's phi_lower/2
  std::vector<std::pair<double, std::string>> rs;  // the near-collision thresholds
  std::vector<std::pair<Cell, Outcome>> done;      // the grid of cells
  std::vector<RateRow> rates;
  std::vector<BarrierRow> barriers;             // the quasi-potential section (with the rates)
  std::vector<std::pair<Cell, Outcome>> study;  // the time-step study
  // The cost to go of each event (and threshold), built once for all eps and dt.
  std::map<std::pair<ams::Event, double>, std::shared_ptr<const ams::CostToGo>> cost_to_go;
};

RareCtx rare_context(const Scenario& s, const RareOptions& o) {
  const Params<Interval> pe = s.enclosure();
  RareCtx x{o, pe, midpoint(pe), small_noise_constants(pe), 0, 0, {}, {}, {}, {}, {}, {}};
  x.z = boost::math::quantile(boost::math::normal(), 1.0 - (1.0 - o.level) / 2.0);
  x.r_D = sde::default_levels(x.p).x_danger;
  if (o.r.empty()) {
    x.rs = {{0.5 * x.p.x0, "x0/2"}, {x.r_D, "phi_lower/2"}};
  } else {
    for (double r : o.r) x.rs.push_back({r, num(r, 6)});
  }
  return x;
}

// The threshold interval the bound is taken over: phi_lower/2 holds both the exact value and
// the simulation's double.
Interval r_interval(const RareCtx& x, double r) {
  return r == x.r_D ? Interval::hull(Interval(r), phi_lower(x.pe) / 2.0) : Interval(r);
}

// The cost to go of the cell's event and threshold (its eps and dt play no part), built on
// first use.
std::shared_ptr<const ams::CostToGo> cost_to_go_of(RareCtx& x, const Cell& c) {
  std::shared_ptr<const ams::CostToGo>& v = x.cost_to_go[{c.event, c.r}];
  if (!v) v = std::make_shared<const ams::CostToGo>(ams_config(x.p, x.o, c), x.o.threads);
  return v;
}

double rate_lower_bracket(const RareCtx& x, ams::Event e, double r);

// The cell's coordinate: the cost to go, unless its V(0, x0, y0) shows that the grid cannot
// rank the start (at the cap) or is wrong there (below the rigorous bracket of the rate); then
// the simple coordinate, and the reason.
void choose_coordinate(RareCtx& x, Cell& c) {
  c.coordinate = "simple";
  if (!x.o.cost_to_go) return;
  const std::shared_ptr<const ams::CostToGo> v = cost_to_go_of(x, c);
  const double V0 = v->at_start(), lower = rate_lower_bracket(x, c.event, c.r);
  if (ams::CostToGo::at_cap(V0)) {
    c.coordinate =
        "simple (the cost to go is at its cap " + num(ams::CostToGo::cap()) + " at the start)";
  } else if (V0 < lower) {
    c.coordinate = "simple (the cost to go's V(0, x0, y0) = " + num(V0) +
                   " lies below the rigorous bracket " + num(lower) + ")";
  } else {
    c.coordinate = "cost-to-go";
    c.cost_to_go = v;
  }
}

Cell make_cell(RareCtx& x, ams::Event e, std::size_t threshold, double eps, double dt,
               std::uint64_t seed) {
  Cell c{e, 0, Interval(0.0), "", eps, dt, seed, nullptr, ""};
  if (e == ams::Event::near_collision) {
    c.r = x.rs[threshold].first;
    c.r_bound = r_interval(x, c.r);
    c.r_name = x.rs[threshold].second;
  }
  choose_coordinate(x, c);
  return c;
}

bool with_brute_force(const RareOptions& o, double eps) {
  return o.mc_paths > 0 && eps >= o.mc_eps_min;
}

// Every event (each near-collision threshold) at every eps.
void run_grid(RareCtx& x) {
  const RareOptions& o = x.o;
  for (ams::Event e : o.events) {
    const std::size_t nr = e == ams::Event::near_collision ? x.rs.size() : 1;
    for (std::size_t k = 0; k < nr; ++k) {
      for (double eps : o.eps) {
        const Cell c = make_cell(x, e, k, eps, o.dt, o.seed);
        if (o.progress) {
          progress_note(
              "check-rare: " + ams::event_name(c.event) +
              (c.event == ams::Event::near_collision ? " r = " + num(c.r) : std::string()) +
              ", eps = " + num(c.eps) + " ...");
        }
        x.done.push_back({c, run_cell(x.p, x.snk, o, c, with_brute_force(o, c.eps))});
      }
    }
  }
}

// The limit of -eps^2 log(bound): 2 alpha (1 - 0) for exceedance (derivation (a)),
// (m - A_+ L)^2/(2 L) for near collision when m > A_+ L (derivation (b)).
double rate_lower_bracket(const RareCtx& x, ams::Event e, double r) {
  if (e != ams::Event::near_collision) return 2.0 * x.snk.p.alpha.lo();
  const Interval rh(r_interval(x, r).hi());
  const Interval m = x.snk.U0 - (x.snk.p.alpha * rh - x.snk.p.beta / rh);
  const Interval gap = m - x.snk.drift_sup * Interval(x.o.L);
  return gap.lo() > 0 ? (sqr(Interval(gap.lo())) / (2.0 * Interval(x.o.L))).lo() : 0.0;
}

std::string observed_rates(const RareCtx& x, ams::Event e, double r) {
  std::string obs;
  for (const auto& [cell, out] : x.done) {
    if (cell.event != e || cell.r != r || !(out.a.mean > 0)) continue;
    obs += num(cell.eps) + ": " + num(cell.eps * cell.eps * std::log(out.a.mean), 4) + "; ";
  }
  return obs;
}

// The minimum action I_L of each event at the horizon (an upper estimate of the rate).
void run_rates(RareCtx& x) {
  const RareOptions& o = x.o;
  if (!o.rates) return;
  std::vector<std::pair<ams::Event, std::pair<double, std::string>>> kinds;
  for (ams::Event e : o.events) {
    if (e == ams::Event::exceedance) {
      kinds.push_back({e, {0.0, "-"}});
    } else {
      for (const auto& r : x.rs) kinds.push_back({e, r});
    }
  }
  for (const auto& [e, rr] : kinds) {
    const Cell c{e,       rr.first, Interval(rr.first), rr.second, o.eps.front(), o.dt, o.seed,
                 nullptr, ""};
    x.rates.push_back({e, c.r, rr.second, rate_lower_bracket(x, e, c.r),
                       ldp::minimum_action(ams_config(x.p, o, c)), cost_to_go_of(x, c)->at_start(),
                       observed_rates(x, e, c.r)});
  }
}

// The quasi-potential barrier of each event from the equilibrium (rare_barrier.hpp), with the
// rigorous bracket 2 alpha (h0 + 1) for exceedance.
void run_barriers(RareCtx& x) {
  std::vector<BarrierTarget> targets;
  std::vector<double> lower;
  for (ams::Event e : x.o.events) {
    if (e == ams::Event::exceedance) {
      targets.push_back({e, 0.0, "-"});
      lower.push_back((2.0 * x.pe.alpha * (h0(x.pe) + 1.0)).lo());
      continue;
    }
    for (const auto& [r, name] : x.rs) targets.push_back({e, r, name}), lower.push_back(0.0);
  }
  x.barriers = rare_barriers(x.p, targets, lower, x.o.seed, x.o.threads, x.o.progress);
}

// The time-step study: the same cells at each step size, independent random numbers each.
void run_dt_study(RareCtx& x) {
  const RareOptions& o = x.o;
  std::uint64_t k = 1;
  for (ams::Event e : o.events) {
    for (double eps : o.dt_study_eps) {
      for (double dt : o.dt_study) {
        const Cell c = make_cell(x, e, 0, eps, dt, o.seed + 1000003 * k++);
        if (o.progress) {
          progress_note("check-rare: dt study " + ams::event_name(e) + " eps = " + num(eps) +
                        " dt = " + num(dt) + " ...");
        }
        x.study.push_back({c, run_cell(x.p, x.snk, o, c, with_brute_force(o, eps))});
      }
    }
  }
}

// ----------------------------------------------------------------------------- claims

std::string ams_method(const RareOptions& o) {
  return "Adaptive multilevel splitting (generalized AMS, Brehier et al. 2016): " +
         std::to_string(o.particles) + " particles, kill every particle at the minimum level, " +
         std::to_string(o.replicas) + " independent replicas; " + num(o.level * 100, 3) +
         "% Student t interval over the replica estimates; reaction coordinate " +
         (o.cost_to_go ? std::string("-V(t, X, Y), V the cost to go of the event (dynamic "
                                     "programming)")
                       : "H + " + num(o.time_weight) +
                             " t (exceedance) or -(g* - g)|g* - g|/(L - t + dt) with g = -U "
                             "(near collision)") +
         "; the (X, U) scheme, dt = " + num(o.dt) + ", L = " + num(o.L) +
         "; Philox streams keyed by (seed, replica, branch). Sampling never proves.";
}

// Whether the AMS interval and the Clopper-Pearson interval of k events in n paths, both at
// `level`, overlap (an AMS estimate without an interval: yes).
bool agree_at(const ams::Estimate& a, std::uint64_t k, std::uint64_t n, double level) {
  const double R = static_cast<double>(a.replicas.size());
  const double q = boost::math::quantile(boost::math::students_t(R - 1), 1.0 - (1.0 - level) / 2);
  const double lo = a.mean - q * a.sd / std::sqrt(R);
  const double hi = a.lower_only || a.all_extinct ? INFINITY : a.mean + q * a.sd / std::sqrt(R);
  const BinomialInterval mc = clopper_pearson(k, n, level);
  return lo <= mc.hi && mc.lo <= hi;
}

// One comparison of the claim: an AMS estimate beside brute force on the same scheme.
struct Comparison {
  const ams::Estimate* a;
  std::uint64_t k, n;
};

std::vector<Comparison> comparisons(const RareCtx& x) {
  std::vector<Comparison> out;
  for (const auto* cells : {&x.done, &x.study}) {
    for (const auto& [cell, r] : *cells) {
      if (r.mc) out.push_back({&r.a, r.mc_events, r.mc_paths});
    }
  }
  for (const BarrierRow& b : x.barriers) {
    for (const EquilibriumAmsRow& a : b.ams_rows) {
      if (a.mc) out.push_back({&a.a, a.mc_events, a.mc_paths});
    }
  }
  return out;
}

// Refuted only when some pair misses at the Bonferroni level 1 - 0.05/n over the n pairs, so a
// correct AMS is refuted by chance with probability at most 5% in all.
Claim claim_ams_brute_force(RareCtx& x, const ClaimUses&) {
  const std::vector<Comparison> pairs = comparisons(x);
  const double level = 1.0 - 0.05 / static_cast<double>(std::max<std::size_t>(pairs.size(), 1));
  std::size_t bad = 0, bad95 = 0, blind = 0;
  for (const Comparison& c : pairs) {
    bad += !agree_at(*c.a, c.k, c.n, level);
    bad95 += !agree_at(*c.a, c.k, c.n, 0.95);
    blind += c.a->all_extinct;
  }
  Claim c;
  c.id = kBruteForce;
  c.statement =
      "the AMS interval meets the brute-force Clopper-Pearson interval (the same "
      "scheme) in each of the " +
      std::to_string(pairs.size()) +
      " cells where both ran (the cells with eps >= " + num(x.o.mc_eps_min) +
      " and the runs from the equilibrium), both at the Bonferroni level " + num(level, 6) + ": " +
      std::to_string(pairs.size() - bad) + " of " + std::to_string(pairs.size()) +
      " meet (at 95% each: " + std::to_string(pairs.size() - bad95) + ")" +
      (blind > 0 ? "; in " + std::to_string(blind) +
                       " every AMS replica was extinct (no interval, no comparison)"
                 : std::string());
  c.verdict = bad > 0 ? Verdict::refuted : blind > 0 ? Verdict::inconclusive : Verdict::consistent;
  c.method = ams_method(x.o);
  return c;
}

// The rigorous bound of event e against the AMS intervals of its cells.
Claim bound_claim(const RareCtx& x, ams::Event e) {
  Claim c;
  c.id = e == ams::Event::exceedance ? kExceedanceAms : kNearCollisionAms;
  std::size_t n = 0, refuted = 0, capped = 0;
  for (const auto& [cell, r] : x.done) {
    if (cell.event != e) continue;
    ++n;
    refuted += r.bound_verdict == Verdict::refuted;
    capped += r.capped > 0;
  }
  c.statement = std::string(e == ams::Event::exceedance
                                ? "P(tau^H < L) <= the exponential bound (a)"
                                : "P(min_{t<=L} X_t < r) <= the structural bound (b), A_+") +
                " of the stochastic report, against the AMS interval: refuted in " +
                std::to_string(refuted) + " of " + std::to_string(n) + " cells" +
                (capped ? ", " + std::to_string(capped) + " cells hit the iteration cap" : "");
  c.verdict = refuted ? Verdict::refuted : capped ? Verdict::inconclusive : Verdict::consistent;
  c.method = ams_method(x.o) + " Refuted only when the interval lies wholly above the bound.";
  return c;
}

Claim claim_exceedance_ams(RareCtx& x, const ClaimUses&) {
  return bound_claim(x, ams::Event::exceedance);
}
Claim claim_near_collision_ams(RareCtx& x, const ClaimUses&) {
  return bound_claim(x, ams::Event::near_collision);
}

// The claims in the order of the certificate: the brute-force validation, then one bound
// claim per event in the order of --event. A bound claim reads the AMS intervals, so it rests
// on their agreement with brute force where both run (an empirical use: consistent on
// consistent; a refutation, a witness of its own, stays).
std::vector<ClaimRule<RareCtx>> rare_rules(const std::vector<ams::Event>& events) {
  static const std::string validated =
      "AMS/brute-force: the AMS intervals the bound is checked against are validated by brute "
      "force";
  std::vector<ClaimRule<RareCtx>> rules = {{{kBruteForce, {}, ""}, claim_ams_brute_force}};
  for (ams::Event e : events) {
    if (e == ams::Event::exceedance) {
      rules.push_back({{kExceedanceAms, {kBruteForce}, validated}, claim_exceedance_ams});
    } else {
      rules.push_back({{kNearCollisionAms, {kBruteForce}, validated}, claim_near_collision_ams});
    }
  }
  return rules;
}

// ---------------------------------------------------------------------------- markdown

std::string md_threshold(const Cell& c) {
  return c.event == ams::Event::near_collision ? num(c.r) + " (" + c.r_name + ")" : "-";
}

std::string md_estimate(const Cell& c, const Outcome& r) {
  const std::string note =
      c.coordinate != "cost-to-go" ? " (coordinate: " + c.coordinate + ")" : "";
  if (r.a.all_extinct) return "0 (every replica extinct: no interval)" + note;
  return (r.a.lower_only ? ">= " : "") + num(r.a.mean) + note +
         (r.a.lower_only ? " (" + std::to_string(r.a.capped) + " capped replicas)" : "") +
         (r.a.largest_share > 0.5 ? " (one replica carries " + num(100 * r.a.largest_share, 2) +
                                        "%: heavy tail, interval unreliable)"
                                  : "");
}

std::string md_brute_force(const Outcome& r) {
  return r.mc ? std::to_string(r.mc_events) + "/" + std::to_string(r.mc_paths) + ", [" +
                    num(r.mc_ci.lo, 3) + ", " + num(r.mc_ci.hi, 3) + "]"
              : "-";
}

// One row of the estimates table (and of the time-step study, with_dt).
std::string md_estimate_row(const Cell& c, const Outcome& r, bool with_dt) {
  std::ostringstream md;
  md << "| " << ams::event_name(c.event) << " | " << md_threshold(c) << " | " << num(c.eps)
     << (with_dt ? " | " + num(c.dt) : std::string()) << " | " << md_estimate(c, r) << " | ["
     << num(r.a.lo, 3) << ", " << num(r.a.hi, 3) << "] | "
     << (std::isfinite(r.a.rel_halfwidth) ? num(r.a.rel_halfwidth, 3) : "inf") << " | "
     << (r.a.mean > 0 ? num(c.eps * c.eps * std::log(r.a.mean), 4) : "-inf") << " | "
     << fmt_upper(r.bound, 4) << " | " << num(c.eps * c.eps * std::log(r.bound), 4) << " | "
     << md_brute_force(r) << " | " << (r.mc ? (r.overlap ? "yes" : "**no**") : "-") << " | **"
     << to_string(r.bound_verdict) << "** |\n";
  return md.str();
}

std::string md_estimates(const RareCtx& x) {
  const RareOptions& o = x.o;
  std::ostringstream md;
  md << "## Rare-event estimates\n\n"
     << "AMS with " << o.particles << " particles and " << o.replicas
     << " independent replicas per cell; the interval is a " << num(o.level * 100, 3)
     << "% Student t interval over the replica estimates (asymptotic in the number of "
        "replicas). Brute force: "
     << o.mc_paths
     << " paths of the packet kernel, Clopper-Pearson, where eps >= " << num(o.mc_eps_min)
     << ". The bound is the rigorous one of the stochastic report (interval hi end).\n\n"
     << "| event | r | eps | estimate | 95% CI | rel. half-width | eps^2 log P | bound | eps^2 "
        "log bound | brute force (events/paths, CI) | overlap | bound verdict |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [c, r] : x.done) md << md_estimate_row(c, r, false);
  md << "\nRate: derivation (a) gives eps^2 log P(tau^H < L) <= -2 alpha (1 - eps^2 L/2) = "
     << num(-2 * x.p.alpha) << " + " << num(x.p.alpha)
     << " eps^2 L; the eps^2 log P column of the "
        "exceedance rows approaches its eps -> 0 limit from above as the prefactor's share "
        "eps^2 log(prefactor) vanishes.\n\n";
  return md.str();
}

std::string md_cost(const RareCtx& x) {
  const RareOptions& o = x.o;
  std::ostringstream md;
  md << "## Cost\n\nPath-steps simulated per estimate (all replicas) and wall time on " << o.threads
     << " threads; brute force for the same relative half-width needs "
        "z^2 (1 - p)/(p h^2) paths of L/dt steps (z the normal quantile of the level).\n\n"
     << "| event | r | eps | estimate | rel. half-width | AMS path-steps | AMS seconds | mean "
        "iterations | ns per path-step (processor) | brute-force path-steps for the same accuracy "
        "| ratio |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [c, r] : x.done) {
    const double steps = static_cast<double>(r.a.path_steps);
    const double bf =
        brute_force_steps(r.a.mean, r.a.rel_halfwidth, x.z, sde::steps_for(o.L, c.dt));
    md << "| " << ams::event_name(c.event) << " | "
       << (c.event == ams::Event::near_collision ? num(c.r) : "-") << " | " << num(c.eps) << " | "
       << num(r.a.mean) << " | " << num(r.a.rel_halfwidth, 3) << " | " << num(steps, 3) << " | "
       << num(r.a.seconds, 3) << " | " << num(r.iterations, 4) << " | "
       << num(r.a.cpu_seconds / steps * 1e9, 3) << " | " << num(bf, 3) << " | "
       << num(bf / steps, 3) << " |\n";
  }
  return md.str();
}

std::string md_dt_study(const RareCtx& x) {
  if (x.study.empty()) return "";
  std::ostringstream md;
  md << "\n## Time-step study\n\nThe same cells at " << x.o.dt_study.size()
     << " step sizes, each with its own seed (independent random numbers). The difference "
        "between the rows of one cell is the time-discretisation bias plus noise.\n\n"
     << "| event | r | eps | dt | estimate | 95% CI | rel. half-width | eps^2 log P | bound | "
        "eps^2 log bound | brute force | overlap | bound verdict |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [c, r] : x.study) md << md_estimate_row(c, r, true);
  return md.str();
}

// The cost to go's rate beside the rigorous bracket: at its cap, or below the bracket, said so.
std::string md_rate_estimate(double v, double lower) {
  if (ams::CostToGo::at_cap(v)) return ">= " + num(v, 3) + " (the grid's cap)";
  return num(v, 5) + (v < lower ? " (**below the rigorous bracket: wrong**)" : "");
}

std::string md_rates(const RareCtx& x) {
  if (!x.o.rates) return "";
  std::ostringstream md;
  md << "\n## Large-deviation rate\n\nI_L = inf of (1/2) int (x'' - B_2(x, x'))^2 dt over "
        "paths from (x0, y0) reaching the event by L (minimum-action method: "
        "discretised action, 150 nodes, L-BFGS, the hitting time scanned over L/4, L/2, "
        "3L/4, L; the noise "
        "acts on y only, so the path is x(t) with y = x'). eps^2 log P -> -I_L as eps -> "
        "0. The rigorous lower bracket of I_L is the limit of -eps^2 log(bound): 2 alpha "
        "(1 - 0) for exceedance (derivation (a)), (m - A_+ L)^2/(2 L) for near collision "
        "when m > A_+ L (derivation (b)). The minimum action is numerical (an upper "
        "estimate of I_L up to discretisation), not a proof. V(0, x0, y0) is I_L again, by "
        "dynamic programming on a grid (the cost to go of the Method section, the cost of the "
        "scheme at step D = L/100): a second numerical estimate, which does not depend on a "
        "starting path. Neither is to be trusted alone where they differ; a value at the cap "
        "says the grid cannot rank the start, and one below the rigorous bracket is wrong "
        "(both are marked).\n\n"
        "| event | r | lower bracket (rigorous) | I_L (minimum action) | hitting time | "
        "V(0, x0, y0) (dynamic programming) | eps: eps^2 log P (AMS) |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const RateRow& r : x.rates) {
    md << "| " << ams::event_name(r.event) << " | " << r.r_name << " | " << fmt_lower(r.lower, 5)
       << " | " << md_minimum_action(r.action, r.lower) << " | " << num(r.action.T, 3) << " | "
       << md_rate_estimate(r.cost_to_go, r.lower) << " | " << r.observed << " |\n";
  }
  return md.str();
}

std::string md_method() {
  return "\n## Method\n\n"
         "- AMS (Cerou and Guyader 2007; the generalized version of Brehier, Gazeau, Goudenege, "
         "Lelievre and Rousset, Ann. Appl. Probab. 26 (2016), whose Theorem 4.1 gives "
         "unbiasedness on a Markov chain, ties included): the chain is (n, X_n, U_n) of the "
         "default scheme, stopped at the step count of L or at the event. A particle's score is "
         "the running maximum of xi over its grid points (+inf at the event). Each iteration "
         "kills every particle with the minimal score (K of them), multiplies the weight by "
         "1 - K/N, and replaces each by a copy of a uniformly drawn survivor cut at that "
         "survivor's first grid point with xi above the level, continued with fresh noise. The "
         "run stops when every particle has seen the event (estimate: the weight) or all are "
         "killed at once (estimate 0).\n"
         "- The reaction coordinate (--coordinate cost-to-go, the default): xi = -V(t, X, Y), V "
         "the cost to go of the event, inf of (1/2) sum c_k^2 D over controls c replacing the "
         "noise increments eps dW of steps of length D = L/100 of the same (X, U) scheme, "
         "subject to reaching the event by L; computed backward by dynamic programming on a "
         "121 x 121 grid of (x, y) (x nodes dense near the leader), each node's control by a "
         "coarse search and golden section, V interpolated bilinearly in (x, y) and linearly "
         "in t between levels (in the last level it grows as D/(L - t)), with 1e-9 times the "
         "simple coordinate added to order states where V is flat at its cap. A cell whose "
         "V(0, x0, y0) is at the cap or below the rigorous bracket of the rate uses the simple "
         "coordinate, and its row says so. The committor behaves like exp(-V/eps^2) as eps -> 0, "
         "so -V ranks states by "
         "their chance to reach the event in the time left. With --coordinate simple: "
         "xi = H + kappa t for exceedance (kappa = --time-weight); for X < r, "
         "xi = -(g* - g)|g* - g|/(L - t + dt) with g = -U and g* = beta/r - alpha r (X reaches r "
         "only when U <= alpha r - beta/r). Exceedance is tau^H with the Brownian-bridge "
         "crossing between grid points, as in check-stochastic. Any xi gives an unbiased "
         "estimate; xi only sets the variance (the energy coordinate gave heavy-tailed replica "
         "estimates: a few replicas carrying most of the mean).\n"
         "- Confidence: the replicas are independent and identically distributed with mean P, "
         "so the Student t interval over them is asymptotically exact in the number of "
         "replicas; the relative half-width is reported.\n"
         "- Reproducibility: segment noise from Philox streams keyed by (seed, replica, branch) "
         "with path ids that never meet check-stochastic's; survivor draws from a stream keyed "
         "by (seed, replica); one replica a thread: the same bits for any --threads.\n";
}

// ------------------------------------------------------------------------------ extra

json rows_json(const std::vector<std::pair<Cell, Outcome>>& cells, const RareOptions& o) {
  json rows = json::array();
  for (const auto& [c, r] : cells) rows.push_back(row_json(c, r, o));
  return rows;
}

json rates_json(const RareCtx& x) {
  json rates = json::array();
  for (const RateRow& r : x.rates) {
    const ldp::ActionResult& a = r.action;
    rates.push_back({{"event", ams::event_name(r.event)},
                     {"r", r.r},
                     {"rate_lower_bracket", r.lower},
                     {"minimum_action", a.action},
                     {"cost_to_go_action", r.cost_to_go},
                     {"hitting_time", a.T},
                     {"end_violation", a.violation},
                     {"path", {{"t", a.t}, {"x", a.x}, {"y", a.y}}}});
  }
  return rates;
}

void add_extra(const RareCtx& x, Certificate& cert) {
  const RareOptions& o = x.o;
  cert.extra["rows"] = rows_json(x.done, o);
  cert.extra["dt_study"] = rows_json(x.study, o);
  cert.extra["rates"] = rates_json(x);
  cert.extra["barriers"] = barriers_json(x.barriers);
  cert.extra["options"] = {{"eps", o.eps},
                           {"L", o.L},
                           {"dt", o.dt},
                           {"particles", o.particles},
                           {"replicas", o.replicas},
                           {"time_weight", o.time_weight},
                           {"coordinate", o.cost_to_go ? "cost-to-go" : "simple"},
                           {"seed", o.seed},
                           {"threads", o.threads},
                           {"mc_paths", o.mc_paths},
                           {"mc_eps_min", o.mc_eps_min},
                           {"dt_study", o.dt_study},
                           {"dt_study_eps", o.dt_study_eps}};
}

// --L a whole number of steps of --dt and of every --dt-study step, at most 1e8 of them.
void validate_horizon(const RareOptions& o) {
  std::vector<double> dts = o.dt_study;
  dts.push_back(o.dt);
  for (double dt : dts) {
    const double k = o.L / dt;
    if (std::fabs(k - std::round(k)) > 1e-9 * std::max(1.0, k) || std::round(k) < 1) {
      throw BadInput("--L " + num(o.L, 17) + ": must be a positive multiple of the step " +
                     num(dt, 17));
    }
    if (k > 1e8) throw BadInput("--L: more than 1e8 steps of " + num(dt));
  }
}

// The AMS options (particles, replicas, time weight) as the AMS runs check them.
void validate_ams(const RareOptions& o, const Scenario& s) {
  ams::Config a;
  a.p = midpoint(s.enclosure());
  a.eps = o.eps.front();
  a.dt = o.dt;
  a.steps = sde::steps_for(o.L, o.dt);
  a.particles = o.particles;
  a.replicas = o.replicas;
  a.r = 0.5 * a.p.x0;
  a.event = ams::Event::near_collision;
  a.time_weight = o.time_weight;
  ams::validate(a);
}

}  // namespace

void validate_rare_options(const RareOptions& o, const Scenario& s) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  const auto admissible_eps = [&](double e) { return positive(e) && e >= 1e-100 && e <= 1e3; };
  if (o.eps.empty() || !std::all_of(o.eps.begin(), o.eps.end(), admissible_eps)) {
    throw BadInput("--eps: expected a comma-separated list of numbers in [1e-100, 1e3]");
  }
  if (!positive(o.dt) || o.dt > 1) throw BadInput("--dt: expected a number in (0, 1]");
  if (!positive(o.L)) throw BadInput("--L: expected a number > 0");
  for (double dt : o.dt_study) {
    if (!positive(dt) || dt > 1) throw BadInput("--dt-study: expected numbers in (0, 1]");
  }
  validate_horizon(o);
  if (!(o.mc_eps_min >= 0) || !std::isfinite(o.mc_eps_min)) {
    throw BadInput("--mc-eps-min: expected a number >= 0");
  }
  for (double e : o.dt_study_eps) {
    if (!admissible_eps(e)) throw BadInput("--dt-study-eps: expected numbers in [1e-100, 1e3]");
  }
  if (o.events.empty()) throw BadInput("--event: expected exceedance and/or near-collision");
  for (std::size_t i = 0; i < o.events.size(); ++i) {
    if (std::count(o.events.begin(), o.events.begin() + i, o.events[i])) {
      throw BadInput("--event: " + ams::event_name(o.events[i]) + " is named twice");
    }
  }
  const double x0 = midpoint(s.enclosure()).x0;
  for (double r : o.r) {
    if (!(r > 0 && r < x0)) throw BadInput("--r " + num(r) + ": expected numbers in (0, x0)");
  }
  if (o.threads < 1 || o.threads > 256) throw BadInput("--threads: expected 1 .. 256");
  if (o.mc_paths > 100000000) throw BadInput("--mc-paths: expected 0 .. 1e8");
  validate_ams(o, s);
}

std::vector<ClaimDecl> rare_claim_decls() {
  return declarations(rare_rules({ams::Event::exceedance, ams::Event::near_collision}));
}

Certificate check_rare(const Scenario& s, const RareOptions& o) {
  validate_rare_options(o, s);
  RareCtx x = rare_context(s, o);
  run_grid(x);
  run_rates(x);
  if (o.rates) run_barriers(x);
  run_dt_study(x);
  Certificate cert;
  cert.proof = "rare";
  cert.scenario = s;
  cert.claims = run_claims(rare_rules(o.events), x);
  cert.markdown_extra = md_estimates(x) + md_cost(x) + md_dt_study(x) + md_rates(x) +
                        barriers_markdown(x.barriers) + md_method();
  add_extra(x, cert);
  return cert;
}

}  // namespace ovm
