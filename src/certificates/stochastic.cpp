#include "ovm/certificates/stochastic.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/arithmetic/simd.hpp"
#include "ovm/certificates/barrier.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/small_noise.hpp"
#include "ovm/io/figure.hpp"
#include "ovm/io/progress.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/parallel.hpp"
#include "ovm/simulation/path_share.hpp"
#include "ovm/simulation/stats.hpp"

namespace ovm {

namespace {

using nlohmann::json;
using sde::Scheme;

std::string num(double x, int digits = 4) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// A list of positive numbers from a JSON number, decimal string, or array of them.
std::vector<double> json_list(const json& j, const std::string& key) {
  std::vector<double> out;
  auto one = [&](const json& v) {
    double x = NAN;
    if (v.is_number()) {
      x = v.get<double>();
    } else if (v.is_string()) {
      const std::string t = v.get<std::string>();
      char* end = nullptr;
      x = std::strtod(t.c_str(), &end);
      if (t.empty() || *end != '\0') x = NAN;
    }
    if (!std::isfinite(x) || x <= 0) {
      throw BadInput("scenario key \"" + key + "\": expected positive numbers, got " + v.dump());
    }
    out.push_back(x);
  };
  if (j.is_array()) {
    for (const json& v : j) one(v);
  } else {
    one(j);
  }
  if (out.empty()) throw BadInput("scenario key \"" + key + "\": empty list");
  return out;
}

}  // namespace

// ---------------------------------------------------------------- the flattened barrier phi

// phi, phi', phi'' in double from the barrier model's templates (barrier_model.hpp), with
// order-2 jets: phi_dagger on y <= 0, the transition phi_transition(t), t = y/varpi, on
// (0, varpi), and the constant phi_dagger(varpi) beyond. Where exp(1/(1-t) - 1/t) overflows
// (t within about 1e-3 of 1) the jets are not finite; the K scan below skips such points,
// where rho and its derivatives are below 1e-300 anyway.
BarrierPoint barrier_phi(const Params<double>& p, double y) {
  const BarrierConstants<double> b = barrier_constants(p);
  if (y >= b.varpi) return {b.phi_varpi, 0.0, 0.0};
  if (y <= 0) {
    const Jet<double> j = phi_dagger(p, b.K0, Jet<double>::variable(y, 2));
    return {j[0], j[1], 2.0 * j[2]};
  }
  const Jet<double> j = phi_transition(p, b, Jet<double>::variable(y / b.varpi, 2));
  return {j[0], j[1] / b.varpi, 2.0 * j[2] / (b.varpi * b.varpi)};
}

BarrierK barrier_K_estimates(const Params<double>& p) {
  const double yb = ybar(p);
  const double varpi = varpi_dagger(p);
  // |phi|, |phi'|, |phi''| at y.
  auto values = [&](double y) {
    const BarrierPoint b = barrier_phi(p, y);
    auto finite = [](double v) { return std::isfinite(v) ? std::fabs(v) : 0.0; };
    return std::array<double, 3>{finite(b.phi), finite(b.dphi), finite(b.d2phi)};
  };
  // Grid maxima of the three on [lo, hi], each refined by golden-section search on the grid
  // cells beside its best point (the sup of a smooth function is rarely at a grid point).
  std::array<double, 3> best{0, 0, 0};
  auto scan = [&](double lo, double hi) {
    constexpr int kGrid = 20000;
    std::array<int, 3> at{0, 0, 0};
    std::array<double, 3> top{-1, -1, -1};
    for (int i = 0; i <= kGrid; ++i) {
      const std::array<double, 3> v = values(lo + (hi - lo) * i / kGrid);
      for (int j = 0; j < 3; ++j) {
        if (v[j] > top[j]) top[j] = v[j], at[j] = i;
      }
    }
    for (int j = 0; j < 3; ++j) {
      double a = lo + (hi - lo) * std::max(0, at[j] - 1) / kGrid;
      double b = lo + (hi - lo) * std::min(kGrid, at[j] + 1) / kGrid;
      const double r = (std::sqrt(5.0) - 1) / 2;
      for (int it = 0; it < 80; ++it) {
        const double c = b - r * (b - a), d = a + r * (b - a);
        if (values(c)[j] >= values(d)[j]) {
          b = d;
        } else {
          a = c;
        }
      }
      best[j] = std::max({best[j], top[j], values((a + b) / 2)[j]});
    }
  };
  scan(-yb, 0.0);                  // phi = phi_dagger there
  scan(0.0, std::min(varpi, yb));  // the transition; phi is constant beyond varpi
  return {best[0], best[1], best[2]};
}

StochasticOptions stochastic_options(const Scenario& s) {
  StochasticOptions o;
  o.eps = {5, 2, 1, 0.5};
  o.L = {0.0025, 0.025, 0.25, 2.5};
  if (s.raw.is_object()) {
    if (s.raw.contains("eps")) o.eps = json_list(s.raw["eps"], "eps");
    if (s.raw.contains("L")) o.L = json_list(s.raw["L"], "L");
    if (s.raw.contains("paths")) {
      const json& j = s.raw["paths"];
      if (!j.is_number_integer() || j.get<long long>() < 1) {
        throw BadInput("scenario key \"paths\": expected a positive integer, got " + j.dump());
      }
      o.paths = j.get<std::uint64_t>();
    }
  }
  return o;
}

void validate_stochastic_options(const StochasticOptions& o) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  // eps^2, eps^2 L and the bounds built from them must stay finite and nonzero in double
  // arithmetic: far wider than any noise strength the model is meant for.
  const auto admissible_eps = [&](double e) { return positive(e) && e >= 1e-100 && e <= 1e3; };
  if (o.eps.empty() || !std::all_of(o.eps.begin(), o.eps.end(), admissible_eps)) {
    throw BadInput("--eps: expected a comma-separated list of numbers in [1e-100, 1e3]");
  }
  if (o.L.empty() || !std::all_of(o.L.begin(), o.L.end(), positive)) {
    throw BadInput("--L: expected a comma-separated list of numbers > 0");
  }
  if (!positive(o.dt) || o.dt > 1.0) throw BadInput("--dt: expected a number in (0, 1]");
  for (double L : o.L) {
    const double k = L / o.dt;
    if (std::fabs(k - std::round(k)) > 1e-9 * std::max(1.0, k) || std::round(k) < 1) {
      throw BadInput("--L " + num(L, 17) + ": must be a positive multiple of --dt " +
                     num(o.dt, 17));
    }
    if (k > 1e8) throw BadInput("--L " + num(L) + ": more than 1e8 steps of --dt");
  }
  if (o.paths < 1 || o.paths > 100000000) throw BadInput("--paths: expected 1 .. 1e8");
  const double need = static_cast<double>(o.paths) * sizeof(sde::PathResult);
  const double have = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
                      static_cast<double>(::sysconf(_SC_PAGE_SIZE));
  if (have > 0 && need > have / 2) {
    throw BadInput("--paths " + std::to_string(o.paths) +
                   ": the results of one (eps, L) cell "
                   "would need " +
                   num(need / 1e9) + " GB, more than half of this machine's " + num(have / 1e9) +
                   " GB");
  }
  if (o.threads < 1 || o.threads > 256) throw BadInput("--threads: expected 1 .. 256");
  if (!std::isfinite(o.r) || o.r < 0) throw BadInput("--r: expected a number >= 0");
}

namespace {

// A progress line on stderr (paths done, rate, time left) for runs longer than a second:
// simulation i counts its finished paths in done[i], each of steps[i] steps.
class ProgressLine {
 public:
  ProgressLine(bool on, double total_steps, const std::vector<std::atomic<std::uint64_t>>& done,
               const std::vector<double>& steps)
      : on_(on), total_(total_steps), done_(done), steps_(steps) {
    if (on_) thread_ = std::thread([this] { loop(); });
  }
  ~ProgressLine() {
    if (!on_) return;
    {
      std::lock_guard<std::mutex> g(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
    progress_done();
  }

 private:
  void loop() {
    const auto start = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lk(m_);
    while (!cv_.wait_for(lk, std::chrono::milliseconds(500), [this] { return stop_; })) {
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (secs < 1.0) continue;
      double steps = 0;
      for (std::size_t i = 0; i < done_.size(); ++i) {
        steps += static_cast<double>(done_[i].load()) * steps_[i];
      }
      const double rate = steps / secs;
      const double left = rate > 0 ? (total_ - steps) / rate : 0.0;
      char line[160];
      std::snprintf(line, sizeof line,
                    "check-stochastic: %.3g of %.3g path-steps, %.3g path-steps/s, ~%.0f s left",
                    steps, total_, rate, std::max(0.0, left));
      progress_redraw(line);
    }
  }
  bool on_;
  double total_;
  const std::vector<std::atomic<std::uint64_t>>& done_;
  const std::vector<double>& steps_;
  bool stop_ = false;
  std::mutex m_;
  std::condition_variable cv_;
  std::thread thread_;
};

struct Row {
  std::string claim, role, start, scheme;
  double eps = 0, L = 0, dt = 0;
  std::uint64_t paths = 0, events = 0;
  BinomialInterval ci{0, 1, 0.95};
  std::optional<double> bound;
  std::string bound_note;
  Verdict verdict = Verdict::consistent;
  json more = json::object();
};

Row make_row(std::string claim, std::string role, std::string start, Scheme scheme, double eps,
             double L, double dt, std::uint64_t paths, std::uint64_t events, double level,
             std::optional<double> bound, std::string note) {
  Row r{std::move(claim),
        std::move(role),
        std::move(start),
        sde::scheme_name(scheme),
        eps,
        L,
        dt,
        paths,
        events,
        clopper_pearson(events, paths, level),
        bound,
        std::move(note),
        Verdict::consistent,
        json::object()};
  // Refuted only when the whole interval lies above the bound.
  if (bound) r.verdict = bound_verdict(r.ci, *bound);
  return r;
}

json row_json(const Row& r) {
  json j = {{"claim", r.claim},
            {"role", r.role},
            {"start", r.start},
            {"eps", r.eps},
            {"L", r.L},
            {"dt", r.dt},
            {"scheme", r.scheme},
            {"paths", r.paths},
            {"events", r.events},
            {"estimate", static_cast<double>(r.events) / static_cast<double>(r.paths)},
            {"ci", {r.ci.lo, r.ci.hi}},
            {"ci_level", r.ci.level},
            {"bound", r.bound ? json(*r.bound) : json()},
            {"bound_note", r.bound_note},
            {"verdict", to_string(r.verdict)}};
  for (auto it = r.more.begin(); it != r.more.end(); ++it) j[it.key()] = it.value();
  return j;
}

std::string row_md(const Row& r) {
  std::ostringstream s;
  s << "| " << num(r.eps) << " | " << num(r.L) << " | " << num(r.dt) << " | " << r.scheme << " | "
    << r.paths << " | " << r.events << " | "
    << num(static_cast<double>(r.events) / static_cast<double>(r.paths)) << " | ["
    << num(r.ci.lo, 3) << ", " << num(r.ci.hi, 3) << "]"
    << (r.events == 0 ? " (upper bound only)" : "") << " | "
    << (r.bound ? num(*r.bound) : std::string("n/a")) << " " << r.bound_note << " | **"
    << to_string(r.verdict) << "** |\n";
  return s.str();
}

// The claims of the sharper bounds (small_noise.hpp).
const char* const kHexp = "T:Hbounded/exponential";
const char* const kDstruct = "P:longcollision/structural";
const char* const kNear = "T:main/near-collision";

const char* kRowHeader =
    "| eps | L | dt | scheme | paths | events | estimate | 95% CI | bound | verdict |\n"
    "|---|---|---|---|---|---|---|---|---|---|\n";

Verdict worst(const std::vector<Row>& rows, const std::string& claim) {
  for (const Row& r : rows) {
    if (r.claim == claim && r.role == "check" && r.verdict == Verdict::refuted) {
      return Verdict::refuted;
    }
  }
  return Verdict::consistent;
}

sde::Config base_config(const Params<double>& p, const StochasticOptions& o, Scheme scheme,
                        double eps, double dt, std::int64_t steps) {
  sde::Config c;
  c.p = p;
  c.scheme = scheme;
  c.eps = eps;
  c.dt = dt;
  c.steps = steps;
  c.seed = o.seed;
  c.levels = sde::default_levels(p);
  c.levels.x_near = o.r;
  c.delta = scheme == Scheme::regularised ? delta_bar(p) / 2.0 : 0.0;
  return c;
}

struct FloorStats {
  std::uint64_t paths = 0, violations = 0, finaleq_violations = 0;
  double min_slack = INFINITY, min_x = INFINITY;
  void add(const std::vector<sde::PathResult>& res, bool finaleq) {
    for (const sde::PathResult& r : res) {
      ++paths;
      violations += !r.floor_ok;
      min_slack = std::min(min_slack, r.floor_slack);
      min_x = std::min(min_x, r.x_min);
      if (finaleq && r.n_agree >= 1) {
        // E:finaleq: tau^D ^ tau^H <= tau^{eps, delta_bar}.
        const std::int64_t first =
            std::min(r.n_D < 0 ? INT64_MAX : r.n_D, r.n_H < 0 ? INT64_MAX : r.n_H);
        finaleq_violations += first > r.n_agree;
      }
    }
  }
  // The statistics of the paths of both (min ignores nothing here: neither holds a NaN).
  void merge(const FloorStats& o) {
    paths += o.paths;
    violations += o.violations;
    finaleq_violations += o.finaleq_violations;
    min_slack = std::min(min_slack, o.min_slack);
    min_x = std::min(min_x, o.min_x);
  }
};

// The paths' first hitting counts before step N: of H, of D first (before H), of D at all,
// of r and of a collision.
struct CellCounts {
  std::uint64_t nH = 0, nD = 0, nC = 0, nR = 0, nDany = 0;
};
CellCounts count_before(const std::vector<sde::PathResult>& res, std::int64_t N) {
  CellCounts k;
  for (const sde::PathResult& r : res) {
    k.nH += sde::before(r.n_H, N);
    k.nDany += sde::before(r.n_D, N);
    k.nR += sde::before(r.n_r, N);
    k.nD += sde::before(r.n_D, N) && (r.n_H < 0 || r.n_D <= r.n_H);
    k.nC += sde::before(r.n_collision, N);
  }
  return k;
}

// One simulation of the scenario start (one eps): the floor statistics of its paths and their
// counts before each L of L_sorted.
struct ScenarioCell {
  double eps = 0;
  FloorStats floor;
  std::vector<CellCounts> counts;
};

// One simulation of the stress start: its grid, scheme and eps, and what its row reports.
struct StressCell {
  double dts = 0, eps = 0;
  std::int64_t steps = 0;
  Scheme scheme = Scheme::xu;
  std::uint64_t collisions = 0, bad_floor = 0;
  FloorStats floor;
};

// P:consistency on the paths [first, first + count): the comparison's counts.
struct ConsistencyChunk {
  std::uint64_t first = 0, count = 0;
  std::uint64_t mismatch = 0, order_bad = 0, exits = 0;
  double max_dev = 0;
};

// What the claims, findings and tables of the part share: the options, the constants of the
// bounds (with the barrier certificate the part runs for its K) and the simulations' counts.
struct StochCtx {
  Scenario s;
  StochasticOptions o;
  Params<Interval> pe;
  Params<double> p;
  double level = 0;
  double ybar_hi = 0, phil_lo = 0, xdag_hi = 0;
  BarrierK K{};
  Certificate barrier;
  bool k_certified = false;
  double K1 = 0, K2 = 0, C1 = 0, C2 = 0;
  std::string k_source;
  SmallNoiseConstants snk;
  Interval r_D;
  double L_max = 0;
  std::int64_t steps = 0;
  std::vector<double> eps_sorted, L_sorted, stress_dts;
  Params<double> ps;  // the stress start for the side-by-side of the schemes
  std::uint64_t stress_paths = 0, cons_paths = 0;
  std::string start;
  std::vector<ScenarioCell> cells;  // the simulations (simulate_all), made rows afterwards
  std::vector<StressCell> stress;
  std::vector<ConsistencyChunk> cons_chunks;
  std::vector<Row> rows, stress_rows;
  FloorStats floor, floor_stress, floor_naive, all_floor;
  double eps_c = 0, dplus = 0, dminus = 0;  // P:consistency
  std::uint64_t mismatch = 0, order_bad = 0, exits = 0;
  double max_dev = 0;

  std::optional<double> hbound(double eps, double L) const {
    if (eps * eps * L > 1.0) return std::nullopt;
    return (4.0 * sqr(Interval(eps)) * sqr(Interval(ybar_hi)) * Interval(L)).hi();
  }
  double dbound(double eps, double L) const {
    return (4.0 / sqr(Interval(phil_lo)) * (Interval(C1) + Interval(C2)) * sqr(Interval(eps)) *
            Interval(L))
        .hi();
  }
};

// The K bounds of phi: the hi ends of the barrier certificate's K_phi_1, K_phi_2 when it
// proves E:phibds; else the floating-point estimates (which are always shown beside).
void barrier_K(StochCtx& x) {
  const Scenario& s = x.s;
  const Params<double>& p = x.p;
  x.K = barrier_K_estimates(p);
  const BarrierK& K = x.K;
  const auto start = std::chrono::steady_clock::now();
  x.barrier = certify_barrier(s);
  x.barrier.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Certificate& barrier = x.barrier;
  bool k_certified = false;
  for (const Claim& cl : barrier.claims) {
    if (cl.id == "E:phibds") k_certified = cl.verdict == Verdict::proved;
  }
  const Constant* kc1 = barrier.constant("K_phi_1");
  const Constant* kc2 = barrier.constant("K_phi_2");
  k_certified = k_certified && kc1 != nullptr && kc2 != nullptr;
  x.k_certified = k_certified;
  x.K1 = k_certified ? kc1->value.hi() : K.K1;
  x.K2 = k_certified ? kc2->value.hi() : K.K2;
  x.C1 = (Interval(x.xdag_hi) * Interval(x.K2)).hi();
  x.C2 = sqr(Interval(x.K1)).hi();
  x.k_source = k_certified
                   ? "hi ends of the barrier certificate's enclosures (E:phibds proved)"
                   : "floating-point estimates (the barrier certificate did not prove E:phibds)";
}

StochCtx stochastic_context(const Scenario& s, const StochasticOptions& o) {
  StochCtx x;
  x.s = s;
  x.o = o;
  x.pe = s.enclosure();
  x.p = midpoint(x.pe);
  x.level = o.level;
  const Params<Interval>& pe = x.pe;
  const Params<double>& p = x.p;
  // Rigorous ends of the constants the bounds use (for a box: over the whole box).
  x.ybar_hi = ybar(pe).hi();
  x.phil_lo = phi_lower(pe).lo();
  x.xdag_hi = x_dagger(pe).hi();
  // The sharper bounds of small_noise.hpp (derived in the report), at the threshold tau^D
  // counts (the double phi_lower/2 of the simulation) and the exact phi_lower/2 together.
  x.snk = small_noise_constants(pe);
  x.r_D = Interval::hull(Interval(sde::default_levels(p).x_danger), phi_lower(pe) / 2.0);
  x.L_max = *std::max_element(o.L.begin(), o.L.end());
  x.steps = sde::steps_for(x.L_max, o.dt);
  x.eps_sorted = o.eps;
  std::sort(x.eps_sorted.begin(), x.eps_sorted.end(), std::greater<>());
  x.L_sorted = o.L;
  std::sort(x.L_sorted.begin(), x.L_sorted.end());
  // The stress start for the side-by-side of the schemes: x0 = 0.1, y0 = -10.
  x.ps = p;
  x.ps.x0 = 0.1;
  x.ps.y0 = -10.0;
  x.stress_paths = std::min<std::uint64_t>(o.paths, 1000);
  x.stress_dts = {o.dt, 10.0 * o.dt};
  x.cons_paths = std::min<std::uint64_t>(o.paths, 128);
  x.start = "scenario (x0 = " + num(p.x0, 17) + ", y0 = " + num(p.y0, 17) + ")";
  return x;
}

double total_path_steps(const StochCtx& x) {
  const StochasticOptions& o = x.o;
  const std::int64_t steps = x.steps;
  const std::uint64_t stress_paths = x.stress_paths, cons_paths = x.cons_paths;
  const double L_max = x.L_max;
  const std::vector<double>& stress_dts = x.stress_dts;
  double total = static_cast<double>(o.eps.size() * o.paths) * static_cast<double>(steps);
  for (double dts : stress_dts) {
    total += 2.0 * static_cast<double>(o.eps.size() * stress_paths) *
             static_cast<double>(sde::steps_for(L_max, dts));
  }
  total += 3.0 * static_cast<double>(cons_paths) * static_cast<double>(steps);
  return total;
}

// The sharper bounds beside the paper's (hb, db), on the same counts.
void add_sharper_rows(StochCtx& x, double eps, double L, const CellCounts& k,
                      const std::optional<double>& hb, double db) {
  const StochasticOptions& o = x.o;
  const SmallNoiseConstants& snk = x.snk;
  const std::string& start = x.start;
  const double level = x.level;
  const double hx = exceedance_bound(snk, eps, L);
  Row hr = make_row(kHexp, "check", start, o.scheme, eps, L, o.dt, o.paths, k.nH, level, hx,
                    hx >= 1 ? "(vacuous: >= 1)" : "");
  hr.more["paper_bound"] = hb ? json(*hb) : json();
  x.rows.push_back(hr);
  const double dx = near_collision_bound(snk, x.r_D, eps, L, true);
  Row dr = make_row(kDstruct, "check", start, o.scheme, eps, L, o.dt, o.paths, k.nD, level, dx,
                    dx >= 1 ? "(vacuous: >= 1)" : "");
  dr.more["paper_bound"] = db;
  x.rows.push_back(dr);
  const double nx =
      std::min(near_collision_bound(snk, x.r_D, eps, L, false), std::min(1.0, dx + hx));
  Row nr = make_row(kNear, "check", start, o.scheme, eps, L, o.dt, o.paths, k.nDany, level, nx,
                    nx >= 1 ? "(vacuous: >= 1)" : "");
  nr.more["paper_bound"] = hb ? json(*hb + db) : json();
  x.rows.push_back(nr);
  if (o.r > 0) {
    const double rb = near_collision_bound(snk, Interval(o.r), eps, L, false);
    Row near = make_row("X<r", "check", start, o.scheme, eps, L, o.dt, o.paths, k.nR, level, rb,
                        rb >= 1 ? "(vacuous: >= 1)" : "(the structural bound (b))");
    near.more["r"] = o.r;
    x.rows.push_back(near);
  }
}

// The rows of one eps of the scenario-start simulation, for every L.
void add_cell_rows(StochCtx& x, const ScenarioCell& cell) {
  const StochasticOptions& o = x.o;
  const std::string& start = x.start;
  const double level = x.level, eps = cell.eps;
  for (std::size_t j = 0; j < x.L_sorted.size(); ++j) {
    const double L = x.L_sorted[j];
    const CellCounts& k = cell.counts[j];
    const std::optional<double> hb = x.hbound(eps, L);
    x.rows.push_back(
        make_row("T:Hbounded", "check", start, o.scheme, eps, L, o.dt, o.paths, k.nH, level, hb,
                 hb ? (*hb >= 1 ? "(vacuous: >= 1)" : "") : "(eps^2 L > 1: no bound)"));
    const double db = x.dbound(eps, L);
    x.rows.push_back(make_row("P:longcollision", "check", start, o.scheme, eps, L, o.dt, o.paths,
                              k.nD, level, db, db >= 1 ? "(vacuous: >= 1)" : ""));
    Row m = make_row("T:main", "check", start, o.scheme, eps, L, o.dt, o.paths, k.nC, level, 0.0,
                     "(exact: the structural identity)");
    m.more["paper_bound"] = hb ? json(*hb + db) : json();
    x.rows.push_back(m);
    add_sharper_rows(x, eps, L, k, hb, db);
  }
}

// The scenario start's simulation at eps: floor statistics and counts (no rows yet: their
// bounds need the barrier certificate's K).
void simulate_scenario_cell(const StochCtx& x, ScenarioCell& cell, int threads,
                            std::atomic<std::uint64_t>* done) {
  const StochasticOptions& o = x.o;
  const sde::Config c = base_config(x.p, o, o.scheme, cell.eps, o.dt, x.steps);
  const std::vector<sde::PathResult> res = sde::simulate(c, o.paths, threads, done);
  if (o.scheme == Scheme::xu) cell.floor.add(res, true);
  for (double L : x.L_sorted) cell.counts.push_back(count_before(res, sde::steps_for(L, o.dt)));
}

void scenario_rows(StochCtx& x) {
  for (const ScenarioCell& cell : x.cells) {
    x.floor.merge(cell.floor);
    add_cell_rows(x, cell);
  }
}

// Side by side: the default scheme's zero and the naive scheme's false collisions; the cells
// in the order of their rows.
std::vector<StressCell> stress_cells(const StochCtx& x) {
  std::vector<StressCell> cells;
  for (double dts : x.stress_dts) {
    for (Scheme sch : {Scheme::xu, Scheme::naive}) {
      for (double eps : x.eps_sorted) {
        StressCell c;
        c.dts = dts;
        c.steps = sde::steps_for(x.L_max, dts);
        c.scheme = sch;
        c.eps = eps;
        cells.push_back(c);
      }
    }
  }
  return cells;
}

void simulate_stress_cell(const StochCtx& x, StressCell& cell, int threads,
                          std::atomic<std::uint64_t>* done) {
  const sde::Config c = base_config(x.ps, x.o, cell.scheme, cell.eps, cell.dts, cell.steps);
  const std::vector<sde::PathResult> res = sde::simulate(c, x.stress_paths, threads, done);
  for (const sde::PathResult& r : res) {
    cell.collisions += r.n_collision >= 1;
    cell.bad_floor += !r.floor_ok;
  }
  cell.floor.add(res, false);
}

void stress_rows(StochCtx& x) {
  const std::string stress_start = "stress (x0 = 0.1, y0 = -10)";
  for (const StressCell& c : x.stress) {
    (c.scheme == Scheme::xu ? x.floor_stress : x.floor_naive).merge(c.floor);
    Row r = make_row("T:main", c.scheme == Scheme::xu ? "check" : "baseline", stress_start,
                     c.scheme, c.eps, static_cast<double>(c.steps) * c.dts, c.dts, x.stress_paths,
                     c.collisions, x.level, 0.0, "(exact: the structural identity)");
    r.more["floor_violations"] = c.bad_floor;
    x.stress_rows.push_back(r);
  }
}

// P:consistency on paths: B^(delta+) and B^(delta-) driven by the same noise agree (bit for
// bit) up to the discrete tau^{eps,delta+}; the default scheme agrees up to discretisation.
// The three configurations: B^(delta+), B^(delta-) and the default scheme.
std::array<sde::Config, 3> consistency_configs(StochCtx& x) {
  const StochasticOptions& o = x.o;
  x.eps_c = x.eps_sorted.front();
  x.dplus = delta_bar(x.p);
  x.dminus = x.dplus / 2.0;
  sde::Config cp = base_config(x.p, o, Scheme::regularised, x.eps_c, o.dt, x.steps);
  cp.delta = x.dplus;
  cp.levels.agree_delta = x.dplus;
  sde::Config cm = cp;
  cm.delta = x.dminus;
  cm.levels.agree_delta = x.dminus;
  sde::Config cx = base_config(x.p, o, Scheme::xu, x.eps_c, o.dt, x.steps);
  cx.levels.agree_delta = x.dplus;
  return {cp, cm, cx};
}

// B^(delta+) against B^(delta-) (bit for bit up to tau^{eps,delta+}) and against the default
// scheme, on one chunk of paths (a packet of the kernel: little memory at a time).
void check_consistency_chunk(const StochCtx& x, const std::array<sde::Config, 3>& cons,
                             ConsistencyChunk& ch) {
  const std::int64_t steps = x.steps;
  const std::vector<sde::Trajectory> tp = sde::trajectories(cons[0], ch.first, ch.count),
                                     tm = sde::trajectories(cons[1], ch.first, ch.count),
                                     tx = sde::trajectories(cons[2], ch.first, ch.count);
  for (std::uint64_t i = 0; i < ch.count; ++i) {
    const std::int64_t np = tp[i].result.n_agree, nm = tm[i].result.n_agree;
    const std::int64_t upto = np < 0 ? steps : np;
    ch.exits += np >= 1;
    for (std::int64_t n = 0; n <= upto; ++n) {
      ch.mismatch +=
          std::bit_cast<std::uint64_t>(tp[i].x[n]) != std::bit_cast<std::uint64_t>(tm[i].x[n]) ||
          std::bit_cast<std::uint64_t>(tp[i].y[n]) != std::bit_cast<std::uint64_t>(tm[i].y[n]);
    }
    if (np >= 1 && nm >= 1 && nm < np) ++ch.order_bad;
    if (np < 0 && nm >= 1) ++ch.order_bad;
    for (std::int64_t n = 0; n < upto; ++n) {
      ch.max_dev = std::max(
          ch.max_dev, std::fabs(tp[i].x[n] - tx[i].x[n]) + std::fabs(tp[i].y[n] - tx[i].y[n]));
    }
  }
}

std::vector<ConsistencyChunk> consistency_chunks(const StochCtx& x) {
  std::vector<ConsistencyChunk> chunks;
  for (std::uint64_t first = 0; first < x.cons_paths; first += simd::kLanes) {
    ConsistencyChunk ch;
    ch.first = first;
    ch.count = std::min<std::uint64_t>(simd::kLanes, x.cons_paths - first);
    chunks.push_back(ch);
  }
  return chunks;
}

void merge_consistency(StochCtx& x) {
  for (const ConsistencyChunk& ch : x.cons_chunks) {
    x.mismatch += ch.mismatch;
    x.order_bad += ch.order_bad;
    x.exits += ch.exits;
    x.max_dev = std::max(x.max_dev, ch.max_dev);
  }
}

// Up to this many paths a cell, the simulations run side by side, each on one thread (a
// cell's results, about 25 MB at most, in memory once per thread); beyond, where each cell
// keeps the threads busy by itself, and under a path share (whose collectives come in one
// order), one after another, each on o.threads threads. The results are the same.
constexpr std::uint64_t kSideBySidePaths = 250000;

// Every simulation of the part and the barrier certificate, as tasks (about the largest
// first): the scenario cells, the barrier, the stress cells, the consistency chunks.
void simulate_all(StochCtx& x) {
  const StochasticOptions& o = x.o;
  for (double eps : x.eps_sorted) x.cells.push_back(ScenarioCell{eps, {}, {}});
  x.stress = stress_cells(x);
  x.cons_chunks = consistency_chunks(x);
  const std::array<sde::Config, 3> cons = consistency_configs(x);
  const int n_cells = static_cast<int>(x.cells.size()),
            n_stress = static_cast<int>(x.stress.size());
  const int n = n_cells + 1 + n_stress + static_cast<int>(x.cons_chunks.size());
  std::vector<std::atomic<std::uint64_t>> done(static_cast<std::size_t>(n));
  std::vector<double> steps(static_cast<std::size_t>(n), static_cast<double>(x.steps));
  for (int i = 0; i < n_stress; ++i)
    steps[n_cells + 1 + i] = static_cast<double>(x.stress[i].steps);
  for (int i = n_cells + 1 + n_stress; i < n; ++i) steps[i] = 3.0 * static_cast<double>(x.steps);
  const bool side_by_side = sde::path_share() == nullptr && o.paths <= kSideBySidePaths;
  const int sim_threads = side_by_side ? 1 : o.threads;
  ProgressLine progress(o.progress, total_path_steps(x), done, steps);
  parallel_for(n, side_by_side ? o.threads : 1, [&](int i) {
    if (i < n_cells) return simulate_scenario_cell(x, x.cells[i], sim_threads, &done[i]);
    if (i == n_cells) return barrier_K(x);
    if (i < n_cells + 1 + n_stress) {
      return simulate_stress_cell(x, x.stress[i - n_cells - 1], sim_threads, &done[i]);
    }
    ConsistencyChunk& ch = x.cons_chunks[i - n_cells - 1 - n_stress];
    check_consistency_chunk(x, cons, ch);
    done[i] = ch.count;
  });
}

// The pathwise floor over the default scheme's paths of both starts.
void merge_floor(StochCtx& x) {
  const FloorStats& floor = x.floor;
  FloorStats all_floor = x.floor_stress;
  all_floor.paths += floor.paths;
  all_floor.violations += floor.violations;
  all_floor.min_slack = std::min(all_floor.min_slack, floor.min_slack);
  all_floor.min_x = std::min(all_floor.min_x, floor.min_x);
  x.all_floor = all_floor;
}

template <class Pred>
long count_rows(const StochCtx& x, const std::string& claim, Pred pred) {
  return std::count_if(x.rows.begin(), x.rows.end(),
                       [&](const Row& r) { return r.claim == claim && pred(r); });
}

std::string mc_method(const StochCtx& x) {
  const StochasticOptions& o = x.o;
  const double level = x.level;
  const std::string grid = std::to_string(o.eps.size()) + " x " + std::to_string(o.L.size()) +
                           " cells (eps, L), " + std::to_string(o.paths) +
                           " paths each, dt = " + num(o.dt) + ", scheme " +
                           sde::scheme_name(o.scheme);
  const std::string method = "Monte Carlo: " + grid + "; Philox streams keyed by (seed " +
                             std::to_string(o.seed) + ", path); " + num(level * 100, 3) +
                             "% Clopper-Pearson intervals; refuted only when the "
                             "interval lies wholly above the bound. Sampling never proves.";
  return method;
}

Claim claim_hbounded(StochCtx& x, const ClaimUses&) {
  const std::vector<Row>& rows = x.rows;
  const double ybar_hi = x.ybar_hi;
  auto count = [&](const std::string& id, auto pred) { return count_rows(x, id, pred); };
  Claim c;
  c.id = "T:Hbounded";
  const auto applicable = count("T:Hbounded", [](const Row& r) { return r.bound.has_value(); });
  const auto nonvacuous = count("T:Hbounded", [](const Row& r) { return r.bound && *r.bound < 1; });
  const auto seen = count("T:Hbounded", [](const Row& r) { return r.events > 0; });
  c.statement =
      "P(tau^H < L) <= 4 eps^2 ybar^2 L where eps^2 L <= 1 (ybar <= " + fmt_upper(ybar_hi) +
      "); the bound applies in " + std::to_string(applicable) + " cells (below 1 in " +
      std::to_string(nonvacuous) + "); events seen in " + std::to_string(seen) +
      " cells, elsewhere the interval is an upper confidence bound only";
  c.verdict = worst(rows, "T:Hbounded");
  c.method = mc_method(x) + " tau^H with the Brownian-bridge correction between grid points.";
  return c;
}

Claim claim_longcollision(StochCtx& x, const ClaimUses&) {
  const std::vector<Row>& rows = x.rows;
  const double C1 = x.C1, C2 = x.C2;
  const std::string& k_source = x.k_source;
  auto count = [&](const std::string& id, auto pred) { return count_rows(x, id, pred); };
  Claim c;
  c.id = "P:longcollision";
  const auto seen = count("P:longcollision", [](const Row& r) { return r.events > 0; });
  const auto nonvacuous = count("P:longcollision", [](const Row& r) { return *r.bound < 1; });
  c.statement =
      "P(tau^D < L ^ tau^H) <= (4/phi_lower^2)(C1 + C2) eps^2 L with C1 = x_dagger K_phi_2 = " +
      num(C1) + ", C2 = K_phi_1^2 = " + num(C2) + " (K: " + k_source +
      "; the derivation is in the report); the bound is below 1 in " + std::to_string(nonvacuous) +
      " cells; events seen in " + std::to_string(seen) +
      " cells (tau^D is too rare to see elsewhere: upper confidence bounds only)";
  c.verdict = worst(rows, "P:longcollision");
  c.method = mc_method(x);
  return c;
}

// The sharper bounds (small_noise.hpp), each checked against the same counts.
Claim bound_claim(const StochCtx& x, const std::string& id, const std::string& statement) {
  const std::vector<Row>& rows = x.rows;
  Claim c;
  c.id = id;
  const auto cells = count_rows(x, id, [](const Row&) { return true; });
  const auto nonvacuous = count_rows(x, id, [](const Row& r) { return r.bound && *r.bound < 1; });
  const auto seen = count_rows(x, id, [](const Row& r) { return r.events > 0; });
  c.statement = statement + "; the bound is below 1 in " + std::to_string(nonvacuous) + " of " +
                std::to_string(cells) + " cells; events seen in " + std::to_string(seen) + " cells";
  c.verdict = worst(rows, id);
  c.method = mc_method(x) +
             " The bound: outward-rounded interval arithmetic (hi ends; erfc from MPFR rounded "
             "up); its derivation is in the report (Small-noise bounds).";
  return c;
}

Claim claim_hbounded_exponential(StochCtx& x, const ClaimUses&) {
  return bound_claim(
      x, kHexp,
      "P(tau^H < L) <= exp(-(2 alpha/eps^2)(1 - eps^2 L/2)), sharpened for short L by "
      "the exponential martingale inequality with <M> <= eps^2 ybar^2 L (derivation (a))");
}

Claim claim_longcollision_structural(StochCtx& x, const ClaimUses&) {
  return bound_claim(
      x, kDstruct,
      "P(tau^D < L, tau^D <= tau^H) <= P(max_{t<=L} eps W_t + A_H t >= m), m = U0 - "
      "(alpha r - beta/r), r = phi_lower/2, A_H = P'(xbar) (derivation (b)), in place of "
      "the paper's (4/phi_lower^2)(C1 + C2) eps^2 L");
}

Claim claim_near_collision(StochCtx& x, const ClaimUses&) {
  return bound_claim(
      x, kNear,
      "P(min_{t<=L} X_t < phi_lower/2) <= min{(b) with A_+ = alpha (1 + tanh 2 - v0), "
      "(b) with A_H + (a)}, a non-asymptotic near-collision form of T:main");
}

Claim claim_below_r(StochCtx& x, const ClaimUses&) {
  return bound_claim(x, "X<r", "P(min_{t<=L} X_t < r) <= (b) with A_+ at r = " + num(x.o.r, 6));
}

Claim claim_main(StochCtx& x, const ClaimUses&) {
  const StochasticOptions& o = x.o;
  const std::vector<Row>& rows = x.rows;
  const std::vector<Row>& stress_rows = x.stress_rows;
  Claim c;
  c.id = "T:main";
  std::uint64_t col = 0, naive_col = 0, naive_paths = 0;
  for (const Row& r : rows) col += r.claim == "T:main" ? r.events : 0;
  for (const Row& r : stress_rows) {
    if (r.role == "check") col += r.events;
    if (r.role == "baseline") naive_col += r.events, naive_paths += r.paths;
  }
  c.statement =
      "P(tau^eps < L) -> 0; in fact P(tau^eps < L) = 0 (MATH.md's structural identity). "
      "Collisions with the " +
      sde::scheme_name(o.scheme) + " scheme: " + std::to_string(col) +
      " (scenario start and stress start x0 = 0.1, y0 = -10); "
      "the naive Euler-Maruyama baseline from the stress start: " +
      std::to_string(naive_col) + " false collisions in " + std::to_string(naive_paths) + " paths";
  Verdict v = worst(rows, "T:main");
  for (const Row& r : stress_rows) {
    if (r.role == "check" && r.verdict == Verdict::refuted) v = Verdict::refuted;
  }
  c.verdict = v;
  c.method =
      mc_method(x) + " Bound 0 from the structural identity; the paper's bound is in the rows.";
  return c;
}

Claim claim_consistency(StochCtx& x, const ClaimUses&) {
  const double dplus = x.dplus, eps_c = x.eps_c, max_dev = x.max_dev;
  const std::uint64_t cons_paths = x.cons_paths, mismatch = x.mismatch, order_bad = x.order_bad,
                      exits = x.exits;
  const FloorStats& floor = x.floor;
  Claim c;
  c.id = "P:consistency";
  c.statement =
      "B^(delta+) and B^(delta-) paths (delta+ = delta_bar = " + num(dplus) +
      ", delta- = delta+/2, eps = " + num(eps_c) + ", " + std::to_string(cons_paths) +
      " paths, same noise) agree up to the discrete tau^{eps,delta+}: " + std::to_string(mismatch) +
      " mismatching grid values, " + std::to_string(order_bad) +
      " paths with tau^{eps,delta-} < tau^{eps,delta+} (" + std::to_string(exits) +
      " paths left agree_delta+); E:finaleq tau^D ^ tau^H <= "
      "tau^{eps,delta_bar} failed on " +
      std::to_string(floor.finaleq_violations) + " paths; the default scheme stays within " +
      num(max_dev, 3) +
      " (|dX| + |dY|) of the B^(delta+) path before tau^{eps,delta+}. B^(delta+) and "
      "B^(delta-) coincide on agree_delta+ by construction (c_delta and max(x^2, delta^2) "
      "are the identity there), so this checks the implementation, not the proposition";
  c.verdict = (mismatch == 0 && order_bad == 0 && floor.finaleq_violations == 0)
                  ? Verdict::consistent
                  : Verdict::refuted;
  c.method =
      "Euler-Maruyama on B^(delta) (the model template) for both deltas with the same "
      "Philox increments; exact comparison of the grid values; E:finaleq on the main "
      "simulation's stopping times";
  c.details = {{"mismatches", mismatch},
               {"order_violations", order_bad},
               {"exits", exits},
               {"finaleq_violations", floor.finaleq_violations},
               {"max_deviation_default_vs_regularised", max_dev}};
  return c;
}

Claim claim_structural_identity(StochCtx& x, const ClaimUses&) {
  const StochasticOptions& o = x.o;
  const FloorStats &all_floor = x.all_floor, &floor_naive = x.floor_naive;
  Claim c;
  c.id = "structural-identity";
  c.statement =
      "every simulated path of the default scheme satisfies the pathwise floor "
      "min_{s<=t} X_s >= min{x0, r(max_{s<=t} -U_s)}: " +
      std::to_string(all_floor.paths - all_floor.violations) + " of " +
      std::to_string(all_floor.paths) + " paths (min slack " + num(all_floor.min_slack, 3) +
      " in U units, smallest gap " + num(all_floor.min_x, 4) + "); the naive scheme breaks it on " +
      std::to_string(floor_naive.violations) + " of " + std::to_string(floor_naive.paths) +
      " paths";
  c.verdict = all_floor.violations == 0 ? Verdict::consistent : Verdict::refuted;
  c.method = "checked at every new running minimum of X and at the end of each path";
  if (o.scheme != Scheme::xu) {
    c.statement = "(only the stress-start paths of the default scheme: --scheme is " +
                  sde::scheme_name(o.scheme) + ") " + c.statement;
  }
  return c;
}

// The claims in the order of the certificate, each with the claims it uses (claim_graph.hpp):
// uses are resolved among these, then among the barrier certificate's claims (the part runs
// it for its K), and E:digammaclaim (region) by certify-all.
std::vector<ClaimRule<StochCtx>> stochastic_rules(bool below_r) {
  std::vector<ClaimRule<StochCtx>> rules = {
      {{"T:Hbounded", {}, ""}, claim_hbounded},
      {{"P:longcollision", {"E:phibds", "L:phiprops", "E:digammaclaim"}, ""}, claim_longcollision},
      {{kHexp, {}, ""}, claim_hbounded_exponential},
      {{kDstruct, {}, ""}, claim_longcollision_structural},
      {{kNear, {}, ""}, claim_near_collision},
      {{"X<r", {}, ""}, claim_below_r},
      {{"T:main",
        {"T:Hbounded", "P:longcollision", "structural-identity"},
        "structural-identity: the bound 0 of the check is the structural identity's"},
       claim_main},
      {{"P:consistency", {}, ""}, claim_consistency},
      {{"structural-identity", {}, ""}, claim_structural_identity},
  };
  if (!below_r) std::erase_if(rules, [](const auto& r) { return r.decl.id == "X<r"; });
  return rules;
}

// The structural identity (MATH.md) and the pathwise floor of the default scheme.
std::string floor_finding(const StochCtx& x) {
  const FloorStats& all_floor = x.all_floor;
  return "Structural identity (MATH.md): -beta Y/X^2 dt = d(beta/X), so U = Y + alpha X - beta/X "
         "solves dU = -alpha (V(X/d) - v0) dt - eps dW, a bounded drift with additive noise, and "
         "dX/dt = U - alpha X + beta/X. Hence the unregularised SDE never collides: P(tau^eps < "
         "L) "
         "= 0 for every eps and L, which makes T:main true but far from sharp. Every simulated "
         "path "
         "of the default scheme satisfied the pathwise floor min X >= min{x0, r(max -U)}: " +
         std::to_string(all_floor.paths - all_floor.violations) + " of " +
         std::to_string(all_floor.paths) + " paths.";
}

// The naive Euler-Maruyama scheme's false collisions from the stress start.
std::string naive_finding(const StochCtx& x) {
  const FloorStats& floor_naive = x.floor_naive;
  return "The naive Euler-Maruyama scheme reports false collisions (impossible for the SDE) from "
         "the "
         "stress start x0 = 0.1, y0 = -10 at dt = " +
         num(x.stress_dts[1]) + ", and breaks the pathwise floor on " +
         std::to_string(floor_naive.violations) + " of " + std::to_string(floor_naive.paths) +
         " paths; the default (X, U) scheme has X > 0 by "
         "construction.";
}

// The K bounds of phi (P:longcollision) and their floating-point cross-check.
std::string k_finding(const StochCtx& x) {
  const BarrierK& K = x.K;
  return "The K bounds of phi used in the P:longcollision bound: " + x.k_source +
         ": K_phi_1 <= " + fmt_upper(x.K1) + ", K_phi_2 <= " + fmt_upper(x.K2) +
         ". A floating-point cross-check (the barrier model's phi in double, grid maxima refined "
         "by golden-section search) gives K_phi_0 = " +
         num(K.K0, 12) + ", K_phi_1 = " + num(K.K1, 12) + ", K_phi_2 = " + num(K.K2, 12) +
         ". K_phi_2 is large because varpi_dagger = " + num(varpi_dagger(x.p), 4) +
         " is small (rho''/varpi^2), which makes the P:longcollision bound vacuous except for "
         "tiny eps^2 L.";
}

std::vector<std::string> stochastic_findings(const StochCtx& x) {
  std::vector<std::string> findings = {floor_finding(x), naive_finding(x)};
  findings.push_back(
      "P:longcollision, erratum: in E:myito_A the argument of smooth^(-2) must be D, not Delta "
      "(smooth^(-2) -> (x^+)^2 already squares), and the phi'' term carries eps^2/2, not eps^2; "
      "in E:myito_B the (phi')^2 term carries eps^2, not eps^2/2. The paper's final bound "
      "K^2 eps^2 L for that term is nevertheless right. The Markov step should read "
      "Delta >= phi_lower^2/4 (not >).");
  findings.push_back(k_finding(x));
  if (x.s.is_box()) {
    findings.push_back(
        "The scenario is a parameter box: the simulation uses its centre; the bounds use the "
        "box's rigorous ends of ybar and phi_lower and the barrier certificate's K over the box "
        "(the floating-point cross-check of K is at the centre).");
  }
  if (x.o.scheme == Scheme::regularised) {
    findings.push_back("--scheme regularised simulates B^(delta) with delta = delta_bar/2 = " +
                       num(delta_bar(x.p) / 2) +
                       ", which agrees with the SDE only up to "
                       "tau^{eps,delta}.");
  }
  return findings;
}

std::string md_rows(const StochCtx& x) {
  const Scenario& s = x.s;
  const StochasticOptions& o = x.o;
  const double level = x.level;
  const std::string& start = x.start;
  const std::vector<Row>& rows = x.rows;
  const SmallNoiseConstants& snk = x.snk;
  const Interval& r_D = x.r_D;
  std::ostringstream md;
  md << "## Rows\n\nScenario start for the simulation: " << start
     << (s.is_box() ? " (box centre)" : "") << ". Each interval is a " << num(level * 100, 3)
     << "% Clopper-Pearson interval; where no event was seen the estimate is an upper "
        "confidence bound only (the event is too rare to see with this many paths).\n\n";
  for (const char* claim : {"T:Hbounded", "P:longcollision", "T:main"}) {
    md << "### " << claim << "\n\n" << kRowHeader;
    for (const Row& r : rows) {
      if (r.claim == claim) md << row_md(r);
    }
    md << "\n";
  }
  md << "### The sharper bounds beside the paper's\n\nThe same counts as above against the "
        "bounds derived below (Small-noise bounds); refuted only when the interval lies wholly "
        "above the sharper bound.\n\n";
  for (const char* claim : {kHexp, kDstruct, kNear, "X<r"}) {
    if (std::string(claim) == "X<r" && !(o.r > 0)) continue;
    md << "#### " << (std::string(claim) == "X<r" ? "First X < r = " + num(o.r, 6) : claim)
       << "\n\n"
       << "| eps | L | paths | events | estimate | 95% CI | sharper bound | paper's bound | "
          "verdict |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const Row& r : rows) {
      if (r.claim != claim) continue;
      const json pb = r.more.contains("paper_bound") ? r.more["paper_bound"] : json();
      md << "| " << num(r.eps) << " | " << num(r.L) << " | " << r.paths << " | " << r.events
         << " | " << num(static_cast<double>(r.events) / static_cast<double>(r.paths)) << " | ["
         << num(r.ci.lo, 3) << ", " << num(r.ci.hi, 3) << "] | " << num(*r.bound, 4) << " | "
         << (pb.is_number() ? num(pb.get<double>(), 4) : std::string("n/a")) << " | **"
         << to_string(r.verdict) << "** |\n";
    }
    md << "\n";
  }
  md << small_noise_derivations_md(snk, r_D);
  return md.str();
}

std::string md_stress(const StochCtx& x) {
  const std::vector<Row>& stress_rows = x.stress_rows;
  std::ostringstream md;
  md << "### T:main from the stress start: default scheme beside naive Euler-Maruyama\n\n"
        "Rows marked baseline test the naive scheme, not the theorem: a collision is impossible "
        "for the SDE, so every collision it reports is false.\n\n"
     << "| role | eps | L | dt | scheme | paths | collisions | 95% CI | floor violations | verdict "
        "|\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : stress_rows) {
    md << "| " << r.role << " | " << num(r.eps) << " | " << num(r.L) << " | " << num(r.dt) << " | "
       << r.scheme << " | " << r.paths << " | " << r.events << " | [" << num(r.ci.lo, 3) << ", "
       << num(r.ci.hi, 3) << "] | " << r.more["floor_violations"].dump() << " | "
       << (r.role == "baseline" ? (r.events > 0 ? "scheme wrong" : "no false collision seen")
                                : "**" + to_string(r.verdict) + "**")
       << " |\n";
  }
  return md.str();
}

// P:longcollision: the constants from Ito's formula, and where the paper's display differs.
std::string md_ito_derivation() {
  std::ostringstream md;
  md << "\n## P:longcollision: the constants from Ito's formula\n\n"
        "With D(x, y) = phi(y) - x and dX = Y dt, dY = B_2 dt - eps dW (Ito):\n\n"
        "    dD = (digamma + (eps^2/2) phi''(Y)) dt - eps phi'(Y) dW,   d<D> = eps^2 phi'(Y)^2 "
        "dt,\n"
        "    digamma = phi'(y) B_2(x, y) - y.\n\n"
        "For Delta = (D^+)^2 (C^1 with a bounded second derivative 2 1{D > 0}; the smoothing of "
        "the paper justifies Ito):\n\n"
        "    dDelta = 2 D^+ dD + 1{D > 0} d<D>\n"
        "           = [2 D^+ digamma + eps^2 D^+ phi'' + eps^2 1{D > 0} phi'^2] dt - 2 eps D^+ "
        "phi' dW.\n\n"
        "Up to tau^D ^ tau^H ^ L: digamma <= 0 where D >= 0 (E:digammaclaim), 0 <= D^+ <= phi(Y) "
        "<= phi(-ybar) = x_dagger, the dW integral has mean 0, and Delta(x0, y0) = 0 because "
        "phi(y0) <= phi(-ybar) = x_dagger <= x0. So\n\n"
        "    E[Delta(stopped)] <= (C1 + C2) eps^2 L,   C1 = x_dagger K_phi_2,   C2 = K_phi_1^2,\n\n"
        "and Markov at Delta >= phi_lower^2/4 (Lemma L:Danger) gives P(tau^D < L ^ tau^H) <= "
        "(4/phi_lower^2)(C1 + C2) eps^2 L.\n\n"
        "Where this differs from the paper's display: (1) E:myito_A applies smooth^(-2) to Delta; "
        "it "
        "must be applied to D (its limit is (D^+)^2 = Delta); (2) E:myito_A has eps^2 on the phi'' "
        "term where Ito gives eps^2/2 (the factor 2 of smooth^(-1) -> 2 D^+ then gives E:myito_B's "
        "eps^2, which is right); (3) E:myito_B has (1/2) eps^2 on the (phi')^2 term where the "
        "right "
        "coefficient is eps^2 (its own limit smooth -> 2 1{D >= 0} times 1/2); the paper's next "
        "line bounds it by K^2 eps^2 L, which is the right size; (4) the paper uses one K for all "
        "of "
        "sup|phi|, |phi'|, |phi''|: C1 = x_dagger K, C2 = K^2; here each has its own.\n\n";
  return md.str();
}

std::string md_longcollision_constants(const StochCtx& x) {
  const Params<double>& p = x.p;
  const BarrierK& K = x.K;
  const double ybar_hi = x.ybar_hi, phil_lo = x.phil_lo, xdag_hi = x.xdag_hi;
  const double K1 = x.K1, K2 = x.K2, C1 = x.C1, C2 = x.C2;
  const std::string& k_source = x.k_source;
  std::ostringstream md;
  md << "| constant | value | source |\n|---|---|---|\n"
     << "| ybar | <= " << num(ybar_hi, 17) << " | interval enclosure (hi end) |\n"
     << "| phi_lower | >= " << num(phil_lo, 17) << " | interval enclosure (lo end) |\n"
     << "| x_dagger | <= " << num(xdag_hi, 17) << " | interval enclosure (hi end) |\n"
     << "| varpi_dagger | " << num(varpi_dagger(p), 6) << " | double |\n"
     << "| K_phi_1 | <= " << num(K1, 17) << " | " << k_source << " |\n"
     << "| K_phi_2 | <= " << num(K2, 17) << " | " << k_source << " |\n"
     << "| K_phi_0, K_phi_1, K_phi_2 (cross-check) | " << num(K.K0, 12) << ", " << num(K.K1, 12)
     << ", " << num(K.K2, 12)
     << " | floating point: grid and golden-section maximum on [-ybar, ybar] |\n"
     << "| C1 = x_dagger K_phi_2 | " << num(C1, 6) << " | |\n"
     << "| C2 = K_phi_1^2 | " << num(C2, 6) << " | |\n"
     << "| 4 (C1 + C2) / phi_lower^2 | " << num(4 * (C1 + C2) / (phil_lo * phil_lo), 6)
     << " | the factor of eps^2 L |\n\n";
  return md.str();
}

std::string md_consistency_and_method(const StochCtx& x) {
  const Scenario& s = x.s;
  std::ostringstream md;
  md << "## What P:consistency checks\n\n"
        "B^(delta+) and B^(delta-) are equal on agree_delta+ = [2 delta+, inf) x [-1/(2 delta+), "
        "1/(2 delta+)] by construction: there |y| <= 1/(2 delta+) < 1/delta- so c_delta is the "
        "identity for both, and x^2 >= 4 delta+^2 > delta^2 so max(x^2, delta^2) = x^2. Two "
        "Euler-Maruyama paths driven by the same increments are therefore equal bit for bit up "
        "to the first grid exit. The check is a test of the implementation (the same noise, the "
        "same template, the exit time recorded), not evidence for P:consistency, which is a "
        "pathwise uniqueness statement about the SDEs and follows from it by the same "
        "argument.\n\n";
  md << "## Method\n\n"
        "- Default scheme: the structural identity's coordinates (X, U), U = Y + alpha X - beta/X: "
        "U_{n+1} = U_n - P'(X_n) dt - eps dW_n (explicit), then X_{n+1} the positive root of "
        "(1 + alpha dt) X^2 - (X_n + dt U_{n+1}) X - beta dt = 0 (implicit), Y_{n+1} = "
        "U_{n+1} - alpha X_{n+1} + beta/X_{n+1} = (X_{n+1} - X_n)/dt. The drift P' = "
        "alpha (V(x/d) - v0) and H are the model templates of model.hpp on double packets.\n"
        "- tau^H: grid check plus the Brownian-bridge crossing probability "
        "exp(-2 (c - H_n)(c - H_{n+1}) / (eps^2 Y_n^2 dt)) between grid points (H's diffusion "
        "coefficient is -eps Y). tau^D and the other thresholds of X are checked at grid points "
        "(X is differentiable in time). For P:longcollision a tau^D and a tau^H seen in the "
        "same step count as tau^D < tau^H (an over-count, so conservative for the check).\n"
        "- T:main from the stress start: the same (eps, L = max L) at dt and at 10 dt, "
        "min(paths, 1000) paths, default scheme and naive Euler-Maruyama driven by the same "
        "noise.\n"
        "- P:consistency: Euler-Maruyama on B^(delta) for delta_bar and delta_bar/2 (and the "
        "default scheme), min(paths, 128) paths at the largest eps.\n"
        "- Random numbers: Random123 Philox4x32-10 keyed by the seed, counter (block, tag, path); "
        "ziggurat normals (Marsaglia-Tsang). Identical results for any --threads.\n"
        "- The paper's bounds use the interval enclosures' ends of ybar and phi_lower; the "
        "simulation uses the parameter point "
     << (s.is_box() ? "at the box's centre" : "of the scenario") << ".\n\n";
  return md.str();
}

void add_extra(const StochCtx& x, Certificate& cert) {
  const StochasticOptions& o = x.o;
  const BarrierK& K = x.K;
  const double level = x.level, ybar_hi = x.ybar_hi, phil_lo = x.phil_lo, xdag_hi = x.xdag_hi;
  const double K1 = x.K1, K2 = x.K2, C1 = x.C1, C2 = x.C2;
  const bool k_certified = x.k_certified;
  const std::string& k_source = x.k_source;
  const FloorStats &all_floor = x.all_floor, &floor_naive = x.floor_naive;
  const std::vector<Row>&rows = x.rows, &stress_rows = x.stress_rows;
  json jrows = json::array();
  for (const Row& r : rows) jrows.push_back(row_json(r));
  for (const Row& r : stress_rows) jrows.push_back(row_json(r));
  cert.extra["rows"] = jrows;
  cert.extra["options"] = {{"eps", o.eps},
                           {"L", o.L},
                           {"paths", o.paths},
                           {"dt", o.dt},
                           {"scheme", sde::scheme_name(o.scheme)},
                           {"seed", o.seed},
                           {"threads", o.threads},
                           {"ci_level", level},
                           {"r", o.r}};
  cert.extra["longcollision_constants"] = {{"ybar_hi", ybar_hi},
                                           {"phi_lower_lo", phil_lo},
                                           {"x_dagger_hi", xdag_hi},
                                           {"K_phi_1", K1},
                                           {"K_phi_2", K2},
                                           {"K_certified", k_certified},
                                           {"K_source", k_source},
                                           {"K_float_estimates", {K.K0, K.K1, K.K2}},
                                           {"C1", C1},
                                           {"C2", C2}};
  cert.extra["pathwise_floor"] = {{"paths", all_floor.paths},
                                  {"violations", all_floor.violations},
                                  {"min_slack", all_floor.min_slack},
                                  {"naive_paths", floor_naive.paths},
                                  {"naive_violations", floor_naive.violations}};
}

}  // namespace

std::vector<ClaimDecl> stochastic_claim_decls() {
  return declarations(stochastic_rules(true));
}

Certificate check_stochastic(const Scenario& s, const StochasticOptions& o) {
  return check_stochastic_with_barrier(s, o).stochastic;
}

StochasticParts check_stochastic_with_barrier(const Scenario& s, const StochasticOptions& o) {
  validate_stochastic_options(o);
  StochCtx x = stochastic_context(s, o);
  simulate_all(x);
  scenario_rows(x);
  stress_rows(x);
  merge_consistency(x);
  merge_floor(x);
  Certificate cert;
  cert.proof = "stochastic";
  cert.scenario = s;
  cert.claims = run_claims(stochastic_rules(o.r > 0), x, x.barrier.claims);
  cert.findings = stochastic_findings(x);
  cert.markdown_extra = md_rows(x) + md_stress(x) + md_ito_derivation() +
                        md_longcollision_constants(x) + md_consistency_and_method(x);
  add_extra(x, cert);
  return {cert, x.barrier};
}

Certificate check_stochastic_default(const Scenario& s) {
  return check_stochastic(s, stochastic_options(s));
}

namespace {

// The figure's data, in gnuplot's indexed blocks: per claim, the estimates with their
// intervals, the upper ends where no event was seen, and the bounds, over eps^2 L.
std::string figure_data(const Certificate& c) {
  std::ostringstream d;
  for (const char* claim : {"T:Hbounded", "P:longcollision"}) {
    for (int block = 0; block < 3; ++block) {
      d << "# " << claim << " block " << block << "\n";
      bool any = false;
      for (const json& r : c.extra["rows"]) {
        if (r["claim"] != claim || r["role"] != "check") continue;
        const double x = r["eps"].get<double>() * r["eps"].get<double>() * r["L"].get<double>();
        const double est = r["estimate"].get<double>();
        if (block == 0 && est > 0) {
          d << x << " " << est << " " << r["ci"][0].get<double>() << " " << r["ci"][1].get<double>()
            << "\n";
          any = true;
        } else if (block == 1 && est == 0) {
          d << x << " " << r["ci"][1].get<double>() << "\n";
          any = true;
        } else if (block == 2 && r["bound"].is_number()) {
          d << x << " " << r["bound"].get<double>() << "\n";
          any = true;
        }
      }
      if (!any) d << "nan nan nan nan\n";
      d << "\n\n";
    }
  }
  return d.str();
}

// The figure: estimates with intervals (and upper bounds where no event was seen) against the
// bounds, over eps^2 L on log axes: stochastic.dat and stochastic.gp, then gnuplot.
FigureOutcome draw_figure(const Certificate& c, const std::filesystem::path& dir) {
  write_file_atomic(dir / "stochastic.dat", figure_data(c));
  std::ostringstream g;
  g << "set terminal pngcairo size 900,650\n"
    << "set output 'stochastic.png'\n"
    << "set logscale xy\nset format y '10^{%L}'\nset format x '10^{%L}'\n"
    << "set xlabel 'eps^2 L'\nset ylabel 'probability'\nset key left top inside font ',9'\n"
    << "set title 'check-stochastic: estimates with 95% intervals against the bounds'\n"
    << "plot 'stochastic.dat' index 0 with yerrorbars pt 7 lc 1 title 'T:Hbounded estimate',"
    << " '' index 1 with points pt 11 lc 1 title 'T:Hbounded upper CI (no event)',"
    << " '' index 2 with points pt 2 lc 1 title 'T:Hbounded bound 4 eps^2 ybar^2 L',"
    << " '' index 3 with yerrorbars pt 7 lc 2 title 'P:longcollision estimate',"
    << " '' index 4 with points pt 11 lc 2 title 'P:longcollision upper CI (no event)',"
    << " '' index 5 with points pt 2 lc 2 title 'P:longcollision bound',"
    << " 1 with lines dt 2 lc 0 title 'probability 1'\n";
  write_file_atomic(dir / "stochastic.gp", g.str());
  return run_gnuplot(dir, "stochastic.gp", "stochastic.png");
}

}  // namespace

void write_stochastic(const Certificate& c, const std::filesystem::path& dir) {
  Certificate out = c;
  const FigureOutcome fig = draw_figure(c, dir);
  if (fig.drawn) {
    out.extra["figure"] = "stochastic.png";
    out.markdown_extra =
        "## Figure\n\n![estimates with 95% intervals against the bounds, log "
        "axes](stochastic.png)\n\n" +
        out.markdown_extra;
  } else {
    out.extra["figure"] = nullptr;
    out.markdown_extra = "## Figure\n\nNot drawn: " + fig.note + "\n\n" + out.markdown_extra;
  }
  write_certificate(out, dir);
}

}  // namespace ovm
