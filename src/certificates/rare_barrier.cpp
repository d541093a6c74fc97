#include "ovm/certificates/rare_barrier.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "ovm/io/figure.hpp"
#include "ovm/io/progress.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/sde.hpp"
#include "ovm/simulation/stats.hpp"

namespace ovm {

namespace {

using nlohmann::json;

constexpr double kHorizon = 20;            // the horizon T of V_T(x_inf, 0) and of the MAM
constexpr double kExitDt = 2e-3;           // the step of the exit-time paths
constexpr std::uint64_t kExitPaths = 400;  // paths per noise level
// The noise levels of the exit-time study: those where exp(W/eps^2) is each of these (time
// units); each path runs 4 times that.
constexpr double kExitMeans[] = {10, 30, 100, 300};
// AMS from the equilibrium: horizon, particles and replicas, and its noise levels, where
// exp(W/eps^2) is each of these (the first is a brute-force level, for the comparison).
constexpr double kAmsHorizon = 20;
constexpr int kAmsParticles = 50, kAmsReplicas = 16;
constexpr double kAmsMeans[] = {30, 1e4, 1e6};

std::string num(double x, int digits = 4) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// The event of t (exceedance: H > h_exceed) with p's start and the horizon T.
ams::Config event_config(const Params<double>& p, const BarrierTarget& t, double h_exceed) {
  ams::Config c;
  c.p = p;
  c.event = t.event;
  c.h_exceed = h_exceed;
  c.r = t.r;
  c.dt = 1e-3;
  c.steps = sde::steps_for(kHorizon, c.dt);
  return c;
}

// The same event from the equilibrium (x_inf, 0).
Params<double> at_equilibrium(Params<double> p) {
  p.x0 = x_inf(p);
  p.y0 = 0.0;
  return p;
}

ExitTimeRow exit_time_row(const Params<double>& p, const BarrierTarget& t, double eps,
                          double mean_guess, std::uint64_t seed, int threads) {
  sde::Config m;
  m.p = at_equilibrium(p);
  m.eps = eps;
  m.dt = kExitDt;
  m.steps = sde::steps_for(4.0 * mean_guess, kExitDt);
  m.seed = seed;
  m.levels = sde::default_levels(p);  // h0 + 1 of the scenario's start
  m.levels.x_near = t.event == ams::Event::near_collision ? t.r : 0.0;
  ExitTimeRow row{eps, kExitDt, static_cast<double>(m.steps) * kExitDt, kExitPaths, 0, 0, 0, 0, 0};
  for (const sde::PathResult& r : sde::simulate(m, kExitPaths, threads)) {
    const std::int64_t n = t.event == ams::Event::exceedance ? r.n_H : r.n_r;
    row.events += n >= 0;
    row.exposure += n >= 0 ? static_cast<double>(n) * kExitDt : row.T_max;
    row.events_before_L += sde::before(n, sde::steps_for(kAmsHorizon, kExitDt));
  }
  const RateInterval rate = poisson_rate(row.events, row.exposure);
  row.mean = row.events > 0 ? row.exposure / static_cast<double>(row.events)
                            : std::numeric_limits<double>::infinity();
  row.lo = 1.0 / rate.hi;
  const BinomialInterval early = clopper_pearson(row.events_before_L, row.paths, 0.99);
  const double p_exp = -std::expm1(-kAmsHorizon / row.mean);
  row.exponential_fits = early.lo <= p_exp && p_exp <= early.hi;
  row.hi = rate.lo > 0 ? 1.0 / rate.lo : std::numeric_limits<double>::infinity();
  return row;
}

// The closed curve H = h: y = +-sqrt(2 (h - P(x))) over the x where P(x) <= h (R:Pstructure:
// an interval), sampled on 400 points of [0, x_far] each way, x_far past xbar.
void level_curve(const Params<double>& p, double h, BarrierRow& row) {
  double x_far = 2.0 * (x_inf(p) + 1.0);
  while (potential(p, x_far) <= h && x_far < 1e12) x_far *= 2.0;  // past xbar
  for (int side : {1, -1}) {
    for (int i = 0; i <= 400; ++i) {
      const double x = side > 0 ? x_far * i / 400 : x_far * (400 - i) / 400;
      const double q = h - potential(p, x);
      if (!(q >= 0) || x <= 0) continue;
      row.curve_x.push_back(x);
      row.curve_y.push_back(side * std::sqrt(2.0 * q));
    }
  }
  if (!row.curve_x.empty()) {
    row.curve_x.push_back(row.curve_x.front());
    row.curve_y.push_back(row.curve_y.front());
  }
}

// The AMS rows of a barrier row: P(tau < L_eq) from the equilibrium at the noise levels of
// kAmsMeans, beside the exit-time paths' fraction where they ran at the same eps.
void equilibrium_ams(const Params<double>& p, const BarrierTarget& t, std::uint64_t seed,
                     int threads, BarrierRow& row) {
  ams::Config c = event_config(at_equilibrium(p), t, h0(p) + 1.0);
  c.dt = kExitDt;
  c.steps = sde::steps_for(kAmsHorizon, kExitDt);
  c.particles = kAmsParticles;
  c.replicas = kAmsReplicas;
  c.seed = seed;
  c.cost_to_go = std::make_shared<const ams::CostToGo>(c, threads);
  row.path = c.cost_to_go->optimal_path(c.p.x0, c.p.y0);
  // Where the grid cannot rank the start, the simple coordinate, as in the grid of cells.
  if (ams::CostToGo::at_cap(c.cost_to_go->at_start())) c.cost_to_go = nullptr;
  row.ams_coordinate = c.cost_to_go ? "cost-to-go" : "simple";
  for (double mean : kAmsMeans) {
    EquilibriumAmsRow a;
    a.eps = c.eps = std::sqrt(row.dp.W / std::log(mean));
    a.L = kAmsHorizon;
    a.a = ams::estimate(c, threads);
    for (const ExitTimeRow& e : row.exit_times) {
      if (e.eps != a.eps) continue;
      a.mc = true;
      a.mc_events = e.events_before_L;
      a.mc_paths = e.paths;
      const BinomialInterval ci = clopper_pearson(e.events_before_L, e.paths);
      a.mc_lo = ci.lo;
      a.mc_hi = ci.hi;
    }
    row.ams_rows.push_back(a);
  }
}

BarrierRow barrier_row(const Params<double>& p, const BarrierTarget& t, double lower,
                       std::uint64_t seed, int threads) {
  BarrierRow row{t.event, false, t.r, t.r_name, {}, {}, lower, {}, {}, {}, "", {}, {}};
  if (t.event == ams::Event::exceedance) level_curve(p, h0(p) + 1.0, row);
  // h0 + 1 is the scenario's: the equilibrium only moves the start.
  row.dp = ams::quasi_potential(event_config(p, t, h0(p) + 1.0), threads, kHorizon);
  const ams::Config eq = event_config(at_equilibrium(p), t, h0(p) + 1.0);
  row.mam = ldp::minimum_action(eq, 300);
  // At the grid's cap W says nothing, and the noise levels taken from it would be meaningless.
  if (ams::CostToGo::at_cap(row.dp.W)) return row;
  std::uint64_t k = 0;
  for (double mean : kExitMeans) {
    const double eps = std::sqrt(row.dp.W / std::log(mean));
    row.exit_times.push_back(exit_time_row(p, t, eps, mean, seed + 7919 * ++k, threads));
  }
  equilibrium_ams(p, t, seed + 7919 * ++k, threads, row);
  return row;
}

}  // namespace

std::vector<BarrierRow> rare_barriers(const Params<double>& p,
                                      const std::vector<BarrierTarget>& targets,
                                      const std::vector<double>& lower, std::uint64_t seed,
                                      int threads, bool progress) {
  std::vector<BarrierRow> rows;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const BarrierTarget& t = targets[i];
    // From an equilibrium inside the event's set there is no barrier.
    if (t.event == ams::Event::near_collision && !(t.r < x_inf(p))) {
      rows.push_back({t.event, true, t.r, t.r_name, {}, {}, lower[i], {}, {}, {}, "", {}, {}});
      continue;
    }
    if (progress) {
      progress_note("check-rare: quasi-potential of " + ams::event_name(t.event) +
                    (t.event == ams::Event::near_collision ? " r = " + num(t.r) : std::string()) +
                    " ...");
    }
    rows.push_back(barrier_row(p, t, lower[i], seed + 104729 * i, threads));
  }
  return rows;
}

namespace {

std::string equilibrium_ams_markdown(const std::vector<BarrierRow>& rows) {
  std::ostringstream md;
  md << "\nP(tau < " << num(kAmsHorizon)
     << ") from the equilibrium by AMS (the cost to go of that horizon as coordinate, dt = "
     << num(kExitDt) << ", " << kAmsParticles << " particles, " << kAmsReplicas
     << " replicas), at the eps where exp(W/eps^2) is 30 (beside the fraction of the "
        "exit-time paths with tau < "
     << num(kAmsHorizon)
     << ", the same eps and scheme), 1e4 and 1e6. When P is small and the relaxation from the "
        "equilibrium is much shorter than "
     << num(kAmsHorizon) << ", P is about " << num(kAmsHorizon)
     << " / E tau; in any case eps^2 log P -> -V_T(x_inf, 0) as eps -> 0 (the W shown, the "
        "least action within the same horizon); the gap at finite eps is eps^2 log of the "
        "prefactor.\n\n"
        "| event | r | eps | AMS estimate | 95% CI | rel. half-width | brute force | eps^2 log P "
        "| -W |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const BarrierRow& r : rows) {
    for (const EquilibriumAmsRow& a : r.ams_rows) {
      md << "| " << ams::event_name(r.event)
         << (r.ams_coordinate != "cost-to-go" ? " (simple coordinate: the grid is at its cap)" : "")
         << " | " << (r.r > 0 ? r.r_name : "-") << " | " << num(a.eps) << " | " << num(a.a.mean, 4)
         << " | [" << num(a.a.lo, 3) << ", " << num(a.a.hi, 3) << "] | "
         << num(a.a.rel_halfwidth, 3) << " | "
         << (a.mc ? std::to_string(a.mc_events) + "/" + std::to_string(a.mc_paths) + ", [" +
                        num(a.mc_lo, 3) + ", " + num(a.mc_hi, 3) + "]"
                  : std::string("-"))
         << " | " << (a.a.mean > 0 ? num(a.eps * a.eps * std::log(a.a.mean), 4) : "-") << " | "
         << num(-r.dp.W, 5) << " |\n";
    }
  }
  return md.str();
}

std::string md_barrier(double W, double lower) {
  if (ams::CostToGo::at_cap(W)) return ">= " + num(W, 3) + " (the grid's cap; no exit times)";
  return num(W, 5) + (W < lower ? " (**below the rigorous bracket: wrong**)" : "");
}

}  // namespace

std::string md_minimum_action(const ldp::ActionResult& a, double lower) {
  if (std::fabs(a.violation) > 1e-2) {
    return num(a.action, 5) + " (did not reach the event: H short by " + num(a.violation, 2) + ")";
  }
  return num(a.action, 5) + (a.action < lower ? " (**below the rigorous bracket: wrong**)" : "");
}

namespace {

// W of each event, or why there is none.
std::string md_barrier_table(const std::vector<BarrierRow>& rows) {
  std::ostringstream md;
  md << "\n## Quasi-potential barrier from the equilibrium\n\n"
        "W = inf over T and over paths from the equilibrium (x_inf, 0) to the event's set of the "
        "action (1/2) int c^2 dt (Freidlin-Wentzell; the noise acts on y only). Dynamic "
        "programming gives V_T(x_inf, 0), the least action within T = "
     << num(kHorizon)
     << " (steps of 0.05, the grid of the cost to go): it decreases to W as T grows, so "
        "it is an upper estimate up to the grid, and its change over the last T/4 says how far "
        "from converged it is (over 1% of W: marked). The minimum-action method from the "
        "equilibrium (horizon T, 300 nodes) is a second upper estimate, when its path reaches "
        "the event. For exceedance, derivation (a) of stochastic.md read from the equilibrium "
        "(energy 0, gap h0 + 1) gives the rigorous lower bracket 2 alpha (h0 + 1). Numerical: not "
        "a proof.\n\n"
        "| event | r | lower bracket (rigorous) | W (dynamic programming) | its change over the "
        "last T/4 | W (minimum action) |\n|---|---|---|---|---|---|\n";
  for (const BarrierRow& r : rows) {
    md << "| " << ams::event_name(r.event) << " | " << (r.r > 0 ? r.r_name : "-") << " | ";
    if (r.skipped) {
      md << "- | none: r >= x_inf, the equilibrium is in the event's set | - | - |\n";
      continue;
    }
    md << (r.lower > 0 ? fmt_lower(r.lower, 5) : "-") << " | " << md_barrier(r.dp.W, r.lower)
       << " | " << num(r.dp.tail_change, 2)
       << (r.dp.tail_change > 0.01 * r.dp.W ? " (**not converged**: T is short against the "
                                              "relaxation)"
                                            : "")
       << " | " << md_minimum_action(r.mam, r.lower) << " |\n";
  }
  return md.str();
}

std::string md_exit_table(const std::vector<BarrierRow>& rows) {
  std::ostringstream md;
  md << "\nThe mean time to the event from the equilibrium by brute force (the default scheme, "
        "dt = "
     << num(kExitDt) << ", " << kExitPaths
     << " paths of 4 exp(W/eps^2) each, censored there), at the eps where exp(W/eps^2) is 10, "
        "30, 100 and 300: not yet small noise. If the exit time is exponential (the small-noise "
        "limit), the rate's estimate is the events over the total time observed, with "
        "Garwood's interval (approximate under censoring at a fixed time). Each row checks "
        "that law: the fraction of paths with tau < "
     << num(kAmsHorizon) << " against the exponential's 1 - exp(-" << num(kAmsHorizon)
     << "/E tau), at 99%; where it fails, the start-up from the equilibrium or a slow "
        "relaxation is not negligible and the interval is not to be trusted. Freidlin-Wentzell: "
        "eps^2 log E tau -> W as eps -> 0, from above or below by eps^2 log(prefactor).\n\n"
        "| event | r | eps | events/paths | E tau | 95% CI | exponential law | eps^2 log E tau | "
        "W (dynamic programming) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const BarrierRow& r : rows) {
    for (const ExitTimeRow& e : r.exit_times) {
      md << "| " << ams::event_name(r.event) << " | " << (r.r > 0 ? r.r_name : "-") << " | "
         << num(e.eps) << " | " << e.events << "/" << e.paths << " | " << num(e.mean, 4) << " | ["
         << num(e.lo, 3) << ", " << num(e.hi, 3) << "] | "
         << (e.exponential_fits ? "fits"
                                : "**fails** (" + std::to_string(e.events_before_L) +
                                      " paths before " + num(kAmsHorizon) + ")")
         << " | " << num(e.eps * e.eps * std::log(e.mean), 4) << " | " << num(r.dp.W, 5) << " |\n";
    }
  }
  return md.str();
}

}  // namespace

std::string barriers_markdown(const std::vector<BarrierRow>& rows) {
  if (rows.empty()) return "";
  return md_barrier_table(rows) + md_exit_table(rows) + equilibrium_ams_markdown(rows);
}

namespace {

json path_json(const std::vector<double>& t, const std::vector<double>& x,
               const std::vector<double>& y) {
  return {{"t", t}, {"x", x}, {"y", y}};
}

json exit_json(const ExitTimeRow& e) {
  return {{"eps", e.eps},
          {"dt", e.dt},
          {"T_max", e.T_max},
          {"paths", e.paths},
          {"events", e.events},
          {"exposure", e.exposure},
          {"mean", std::isfinite(e.mean) ? json(e.mean) : json()},
          {"ci", {e.lo, std::isfinite(e.hi) ? json(e.hi) : json()}},
          {"ci_method", "Garwood (Poisson rate), exponential exit law"},
          {"events_before_L", e.events_before_L},
          {"exponential_fits", e.exponential_fits}};
}

json equilibrium_ams_json(const EquilibriumAmsRow& a) {
  json j = {{"eps", a.eps},
            {"L", a.L},
            {"estimate", a.a.mean},
            {"ci", {a.a.lo, a.a.hi}},
            {"rel_halfwidth", std::isfinite(a.a.rel_halfwidth) ? json(a.a.rel_halfwidth) : json()},
            {"largest_replica_share", a.a.largest_share},
            {"capped_replicas", a.a.capped},
            {"path_steps", a.a.path_steps}};
  if (a.mc) j["mc"] = {{"events", a.mc_events}, {"paths", a.mc_paths}, {"ci", {a.mc_lo, a.mc_hi}}};
  return j;
}

}  // namespace

json barriers_json(const std::vector<BarrierRow>& rows) {
  json out = json::array();
  for (const BarrierRow& r : rows) {
    json exits = json::array(), ams_rows = json::array();
    for (const ExitTimeRow& e : r.exit_times) exits.push_back(exit_json(e));
    for (const EquilibriumAmsRow& a : r.ams_rows) ams_rows.push_back(equilibrium_ams_json(a));
    out.push_back({{"event", ams::event_name(r.event)},
                   {"r", r.r},
                   {"skipped", r.skipped},
                   {"W_dynamic_programming", r.dp.W},
                   {"horizon", r.dp.T},
                   {"tail_change", r.dp.tail_change},
                   {"W_minimum_action", r.mam.action},
                   {"minimum_action_end_violation", r.mam.violation},
                   {"rate_lower_bracket", r.lower > 0 ? json(r.lower) : json()},
                   {"path_dynamic_programming", path_json(r.path.t, r.path.x, r.path.y)},
                   {"path_dynamic_programming_reaches", r.path.reached},
                   {"path_minimum_action", path_json(r.mam.t, r.mam.x, r.mam.y)},
                   {"level_curve", {{"x", r.curve_x}, {"y", r.curve_y}}},
                   {"exit_times", exits},
                   {"equilibrium_ams", ams_rows}});
  }
  return out;
}

namespace {

std::string event_title(const json& b) {
  return b["event"].get<std::string>() == "exceedance" ? std::string("exceedance")
                                                       : "X < " + num(b["r"].get<double>(), 4);
}

// rare_paths.dat: per barrier row, blocks of the minimum-action path, the dynamic-programming
// path and the level curve; rare_exit.dat: per row, 1/eps^2, E tau and its interval.
void write_figure_data(const json& barriers, const std::filesystem::path& dir) {
  std::ostringstream paths, exits;
  for (const json& b : barriers) {
    for (const char* key : {"path_minimum_action", "path_dynamic_programming", "level_curve"}) {
      const json& xs = b[key]["x"];
      const json& ys = b[key]["y"];
      paths << "# " << key << "\n";
      for (std::size_t i = 0; i < xs.size(); ++i) paths << xs[i] << " " << ys[i] << "\n";
      if (xs.empty()) paths << "nan nan\n";
      paths << "\n\n";
    }
    for (const json& e : b["exit_times"]) {
      if (!e["mean"].is_number() || !e["ci"][1].is_number()) continue;
      const double eps = e["eps"].get<double>();
      exits << 1.0 / (eps * eps) << " " << e["mean"] << " " << e["ci"][0] << " " << e["ci"][1]
            << "\n";
    }
    exits << "nan nan nan nan\n\n\n";
  }
  write_file_atomic(dir / "rare_paths.dat", paths.str());
  write_file_atomic(dir / "rare_exit.dat", exits.str());
}

// The exit paths over the phase plane, with the level curve H = h0 + 1 and the lines x = r.
std::string paths_script(const json& barriers) {
  std::ostringstream g, plot;
  g << "set terminal pngcairo size 900,650\nset output 'rare_paths.png'\n"
    << "set xlabel 'x (gap)'\nset ylabel 'y (relative velocity)'\nset key outside right font ',9'\n"
    << "set title 'most likely paths from the equilibrium (x_{inf}, 0) to each event'\n";
  for (std::size_t i = 0; i < barriers.size(); ++i) {
    const json& b = barriers[i];
    if (b["skipped"].get<bool>()) continue;
    const std::string t = event_title(b);
    plot << (plot.tellp() > 0 ? ", " : "plot ") << "'rare_paths.dat' index " << 3 * i
         << " with lines lw 2 lc " << i + 1 << " title '" << t << ": minimum action'";
    // The dynamic programming's path (horizon 20, steps of 0.2), when it reaches the event.
    if (b["path_dynamic_programming_reaches"].get<bool>()) {
      plot << ", '' index " << 3 * i + 1 << " with lines dt 2 lc " << i + 1 << " title '" << t
           << ": dynamic programming'";
    }
    if (b["event"].get<std::string>() == "exceedance") {
      plot << ", '' index " << 3 * i + 2 << " with lines dt 3 lc 0 title 'H = h_0 + 1'";
    } else {
      g << "set arrow from " << b["r"] << ", graph 0 to " << b["r"] << ", graph 1 nohead dt 3 lc "
        << i + 1 << "\n";
    }
  }
  return g.str() + plot.str() + "\n";
}

// log E tau against 1/eps^2, with each event's line C exp(W/eps^2) through its smallest eps.
std::string exit_script(const json& barriers) {
  std::ostringstream g, plot;
  g << "set terminal pngcairo size 900,650\nset output 'rare_exit.png'\n"
    << "set logscale y\nset format y '10^{%L}'\nset key left top font ',9'\n"
    << "set xlabel '1/eps^2'\nset ylabel 'mean time to the event from (x_{inf}, 0)'\n"
    << "set title 'brute-force mean exit times (95% intervals); dashed: slope W imposed "
       "through the smallest eps'\n";
  double x_max = 0, y_lo = INFINITY, y_hi = 0;
  for (const json& b : barriers) {
    for (const json& e : b["exit_times"]) {
      x_max = std::max(x_max, 1.1 / (e["eps"].get<double>() * e["eps"].get<double>()));
      if (e["mean"].is_number()) {
        y_lo = std::min(y_lo, e["ci"][0].get<double>());
        y_hi = std::max(y_hi, e["mean"].get<double>());
      }
    }
  }
  g << "set xrange [0:" << x_max << "]\nset yrange [" << y_lo / 3 << ":" << y_hi * 10 << "]\n";
  for (std::size_t i = 0; i < barriers.size(); ++i) {
    const json& b = barriers[i];
    const double W = b["W_dynamic_programming"].get<double>();
    double x_last = 0, m_last = 0;
    for (const json& e : b["exit_times"]) {
      if (!e["mean"].is_number()) continue;
      x_last = 1.0 / (e["eps"].get<double>() * e["eps"].get<double>());
      m_last = e["mean"].get<double>();
    }
    if (!(m_last > 0)) continue;
    const double C = m_last / std::exp(W * x_last);
    plot << (plot.tellp() > 0 ? ", " : "plot ") << "'rare_exit.dat' index " << i
         << " with yerrorbars pt 7 lc " << i + 1 << " title '" << event_title(b) << "', " << C
         << " * exp(" << W << " * x) with lines dt 2 lc " << i + 1
         << " title 'slope W = " << num(W, 4) << "'";
  }
  return g.str() + plot.str() + "\n";
}

std::string figure_markdown(const FigureOutcome& f, const std::string& png,
                            const std::string& caption) {
  return f.drawn ? "![" + caption + "](" + png + ")\n\n" : "Not drawn: " + f.note + "\n\n";
}

}  // namespace

void write_rare(const Certificate& c, const std::filesystem::path& dir) {
  const json& barriers = c.extra.contains("barriers") ? c.extra["barriers"] : json::array();
  if (barriers.empty()) return write_certificate(c, dir);
  write_figure_data(barriers, dir);
  write_file_atomic(dir / "rare_paths.gp", paths_script(barriers));
  write_file_atomic(dir / "rare_exit.gp", exit_script(barriers));
  const FigureOutcome paths = run_gnuplot(dir, "rare_paths.gp", "rare_paths.png");
  const bool any_exit = std::any_of(barriers.begin(), barriers.end(),
                                    [](const json& b) { return !b["exit_times"].empty(); });
  const FigureOutcome exits = any_exit ? run_gnuplot(dir, "rare_exit.gp", "rare_exit.png")
                                       : FigureOutcome{false, "no event has exit times."};
  Certificate out = c;
  out.extra["figures"] = {paths.drawn ? json("rare_paths.png") : json(),
                          exits.drawn ? json("rare_exit.png") : json()};
  out.markdown_extra +=
      "\n## Figures\n\n" +
      figure_markdown(paths, "rare_paths.png",
                      "most likely paths from the equilibrium to each event") +
      figure_markdown(exits, "rare_exit.png", "mean exit times against exp(W/eps^2)");
  write_certificate(out, dir);
}

}  // namespace ovm
