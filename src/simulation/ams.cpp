#include "ovm/simulation/ams.hpp"

#include <algorithm>
#include <atomic>
#include <boost/math/distributions/students_t.hpp>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <thread>

#include "ovm/arithmetic/simd_scalar.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/cost_to_go.hpp"
#include "ovm/simulation/normals.hpp"
#include "ovm/simulation/rng.hpp"
#include "ovm/simulation/sde.hpp"

namespace ovm::ams {

std::string event_name(Event e) {
  return e == Event::exceedance ? "exceedance" : "near-collision";
}

Event parse_event(const std::string& s) {
  if (s == "exceedance" || s == "H") return Event::exceedance;
  if (s == "near-collision" || s == "near" || s == "X") return Event::near_collision;
  throw BadInput("--event " + s + ": expected exceedance or near-collision");
}

void validate(const Config& c) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(c.eps)) throw BadInput("--eps: expected numbers > 0");
  if (!positive(c.dt) || c.dt > 1) throw BadInput("--dt: expected a number in (0, 1]");
  if (c.steps < 1 || c.steps > 100000000) throw BadInput("--L: expected 1 .. 1e8 steps of --dt");
  if (!(c.time_weight >= 0) || !std::isfinite(c.time_weight)) {
    throw BadInput("--time-weight: expected a number >= 0");
  }
  if (c.particles < 2 || c.particles > 1000000) throw BadInput("--particles: expected 2 .. 1e6");
  if (c.replicas < 2 || c.replicas > 1000000) throw BadInput("--replicas: expected 2 .. 1e6");
  if (c.event == Event::near_collision && !(c.r > 0 && c.r < c.p.x0)) {
    throw BadInput("--r: expected a number in (0, x0) for the near-collision event");
  }
  if (c.cost_to_go && !c.cost_to_go->serves(c)) {
    throw BadInput("the cost to go was built for another event, threshold, horizon or model");
  }
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using simd::Scalar;

// Bit 62 marks the survivor draws of a replica.
std::uint64_t selection_id(std::uint64_t replica) {
  return (std::uint64_t{3} << 62) | (replica << 32);
}

// A grid point of a particle where its score rose: the state to branch from.
struct Record {
  std::int64_t n;  // step index
  double x, u, y;  // the state (Y = U - alpha X + beta/X)
  double pp, h;    // P'(X) for the next step; H (exceedance only)
  double score;    // the running maximum of xi up to n (+inf: the event)
};

struct Particle {
  std::vector<Record> records;  // increasing score; the last one holds the score
  double score() const { return records.back().score; }
};

class Simulator {
 public:
  explicit Simulator(const Config& c)
      : c_(c),
        zig_(Ziggurat::instance()),
        sdw_(std::sqrt(c.dt)),
        qa_(1.0 + c.p.alpha * c.dt),
        inv_2qa_(1.0 / (2.0 * qa_)),
        bridge_scale_(2.0 / (c.eps * c.eps * c.dt)),
        u_star_(c.r > 0 ? c.p.beta / c.r - c.p.alpha * c.r : 0.0) {}

  Record start() const {
    const Params<double>& p = c_.p;
    const Scalar x0(p.x0), y0(p.y0);
    Record r{0, p.x0, sde::U_of(p, x0, y0).v, p.y0, potential_prime(p, x0).v, H(p, x0, y0).v, 0.0};
    // The start is below every level (-inf): scores are maxima over the grid points n >= 1,
    // which carry noise, so that the start's value does not tie the whole population.
    r.score = -kInf;
    return r;
  }

  // Continues `out` from its last record with the segment stream `id` up to the horizon or the
  // event; `trace` (optional) gets every grid point. Returns the steps simulated.
  std::uint64_t run(Particle& out, std::uint64_t id, std::vector<Record>* trace = nullptr) const {
    Record cur = out.records.back();
    if (cur.score == kInf) return 0;  // a copy cut at the event itself
    const PhiloxStream s(c_.seed, id);
    const std::int64_t n0 = cur.n;
    std::array<std::uint32_t, 4> blk{};
    std::int64_t n = n0;
    while (n < c_.steps) {
      // z_n from words (0, 1) or (2, 3) of block n/2 of the normal stream, as in sde.cpp.
      if (n % 2 == 0 || n == n0) {
        blk = s.block(StreamTag::normal, static_cast<std::uint64_t>(n / 2));
      }
      const std::uint64_t w =
          n % 2 == 0 ? PhiloxStream::join(blk[0], blk[1]) : PhiloxStream::join(blk[2], blk[3]);
      Record nx = step(cur, n, sdw_ * zig_.sample(w, s, static_cast<std::uint64_t>(n)));
      const bool hit = event_in_step(s, n, cur, nx);
      ++n;
      const double prev = out.records.back().score;
      nx.score = hit ? kInf : std::max(prev, xi(nx));
      if (nx.score > prev) out.records.push_back(nx);
      if (trace) trace->push_back(nx);
      if (hit) break;
      cur = nx;
    }
    return static_cast<std::uint64_t>(n - n0);
  }

  // Grid point n + 1 from cur, at n, with the increment dW: the (X, U) step of sde.hpp, explicit
  // in U, X the positive root of the quadratic, with the packet kernel's operations in its order
  // (the same bits as its lane of this path); H for the exceedance event only.
  Record step(const Record& cur, std::int64_t n, double dW) const {
    const Params<double>& p = c_.p;
    const double eps = c_.eps, dt = c_.dt;
    const double un = cur.u - dt * cur.pp - eps * dW;
    const double b = cur.x + dt * un;
    const double sq = std::sqrt(b * b + 4.0 * qa_ * p.beta * dt);
    const double xn = b < 0 ? 2.0 * p.beta * dt / (sq - b) : (b + sq) * inv_2qa_;
    const Scalar x(xn);
    Record nx{n + 1, xn, un, un - sde::U_of(p, x, Scalar(0.0)).v, potential_prime(p, x).v,
              0.0,   0.0};
    if (c_.event == Event::exceedance) nx.h = H(p, x, Scalar(nx.y)).v;
    return nx;
  }

  // Whether the event happens in step n, from cur to nx: X < r at nx, or H > h_exceed at nx or,
  // with the bridge, in between (the Brownian-bridge crossing of sde.cpp, H's diffusion
  // coefficient being -eps Y), by the uniform of the segment stream s for step n.
  bool event_in_step(const PhiloxStream& s, std::int64_t n, const Record& cur,
                     const Record& nx) const {
    if (c_.event != Event::exceedance) return nx.x < c_.r;
    if (nx.h > c_.h_exceed) return true;
    if (!c_.bridge) return false;
    const double arg =
        bridge_scale_ * (c_.h_exceed - cur.h) * (c_.h_exceed - nx.h) / (cur.y * cur.y);
    if (!(arg < 40.0)) return false;
    const auto u = s.uniforms(StreamTag::bridge, static_cast<std::uint64_t>(n / 2));
    return u[n % 2] < simd::exp_lanes(-arg);
  }

  // The reaction coordinate: -V of the cost to go (cost_to_go.hpp) with the simple coordinate
  // as a tie-breaker where V is flat, or the simple coordinate alone.
  double xi(const Record& r) const {
    if (!c_.cost_to_go) return simple_xi(r);
    return -c_.cost_to_go->value(static_cast<double>(r.n) * c_.dt, r.x, r.y) + 1e-9 * simple_xi(r);
  }

  // The simple coordinates. Exceedance: H + kappa t (kappa = time_weight): the same energy
  // later is worth more, the flow dissipating what is gained early (kappa = 0.3 was about 8
  // times as efficient as H alone at eps = 0.5 on the default scenario). Near collision, time-aware
  // because the horizon is fixed: with g = -U and g* = beta/r - alpha r (X reaches r only when U <=
  // alpha r - beta/r), xi = -(g* - g)|g* - g| / (L - t + dt), the exponent of a Brownian
  // large-deviation estimate of reaching g* in the time left (a monotone stand-in for the
  // log-committor; U is a Brownian motion with a bounded drift, where the smooth -X would tie
  // copies at its turning points and a time-blind -U would crowd the population at the end).
  double simple_xi(const Record& r) const {
    if (c_.event == Event::exceedance)
      return r.h + c_.time_weight * static_cast<double>(r.n) * c_.dt;
    const double gap = u_star_ + r.u;
    return -gap * std::fabs(gap) / (static_cast<double>(c_.steps - r.n) * c_.dt + c_.dt);
  }

 private:
  const Config& c_;
  const Ziggurat& zig_;
  double sdw_, qa_, inv_2qa_, bridge_scale_;
  double u_star_;  // beta/r - alpha r: -U must reach it before X reaches r
};

}  // namespace

std::uint64_t segment_id(std::uint64_t replica, std::uint64_t branch) {
  return (std::uint64_t{1} << 63) | (replica << 32) | branch;
}

std::vector<GridPoint> segment_path(const Config& c, std::uint64_t id) {
  validate(c);
  const Simulator sim(c);
  Particle q;
  q.records.assign(1, sim.start());
  std::vector<Record> trace(1, q.records[0]);
  sim.run(q, id, &trace);
  std::vector<GridPoint> out;
  for (const Record& r : trace) out.push_back({r.n, r.x, r.y});
  return out;
}

namespace {

double lowest_score(const std::vector<Particle>& ps) {
  double level = kInf;
  for (const Particle& q : ps) level = std::min(level, q.score());
  return level;
}

// The particles at or below the level (killed) and above it (survivors), in order.
void split_at(const std::vector<Particle>& ps, double level, std::vector<std::size_t>& killed,
              std::vector<std::size_t>& survivors) {
  killed.clear();
  survivors.clear();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    (ps[i].score() <= level ? killed : survivors).push_back(i);
  }
}

// A survivor of this iteration, uniformly by the uniform u; its first record above the level.
// The copy keeps the cut record only: the levels only rise, so a later cut of the copy is at
// this record or after it, and the records below it are never looked at again.
const Record& survivor_cut(const std::vector<Particle>& ps,
                           const std::vector<std::size_t>& survivors, double level, double u) {
  const std::size_t k = std::min(
      survivors.size() - 1, static_cast<std::size_t>(u * static_cast<double>(survivors.size())));
  const std::vector<Record>& rec = ps[survivors[k]].records;
  return *std::upper_bound(rec.begin(), rec.end(), level,
                           [](double l, const Record& r) { return l < r.score; });
}

}  // namespace

Replica run_replica(const Config& c, std::uint64_t replica) {
  const Simulator sim(c);
  Replica out;
  std::vector<Particle> ps(static_cast<std::size_t>(c.particles));
  const Record s0 = sim.start();
  std::uint64_t branch = 0;
  for (Particle& q : ps) {
    q.records.assign(1, s0);
    out.path_steps += sim.run(q, segment_id(replica, branch++));
  }
  const PhiloxStream draws(c.seed, selection_id(replica));
  std::uint64_t draw = 0;
  double log_w = 0;
  std::vector<std::size_t> killed, survivors;
  for (;;) {
    const double level = lowest_score(ps);
    if (level == kInf) break;  // every particle has seen the event
    if (out.iterations >= c.max_iterations) {
      out.capped = true;
      break;
    }
    split_at(ps, level, killed, survivors);
    if (branch + killed.size() >= (std::uint64_t{1} << 32)) {  // the segment ids' range
      out.capped = true;
      break;
    }
    if (survivors.empty()) {
      out.extinct = true;
      break;
    }
    log_w += std::log1p(-static_cast<double>(killed.size()) / c.particles);
    for (std::size_t i : killed) {
      const double u = draws.uniforms(StreamTag::normal, draw++)[0];
      ps[i].records.assign(1, survivor_cut(ps, survivors, level, u));
      out.path_steps += sim.run(ps[i], segment_id(replica, branch++));
    }
    ++out.iterations;
  }
  out.estimate = out.extinct || out.capped ? 0.0 : std::exp(log_w);
  return out;
}

namespace {

// The mean and a Student t interval over the replicas (in replica order: the same sums for any
// thread count).
void summarize(Estimate& e, double level) {
  const double R = static_cast<double>(e.replicas.size());
  double sum = 0, largest = 0;
  for (const Replica& r : e.replicas) {
    sum += r.estimate;
    largest = std::max(largest, r.estimate);
    e.path_steps += r.path_steps;
    e.capped += r.capped;
  }
  e.lower_only = e.capped > 0;
  e.largest_share = sum > 0 ? largest / sum : 0.0;
  e.mean = sum / R;
  double ss = 0;
  for (const Replica& r : e.replicas) ss += (r.estimate - e.mean) * (r.estimate - e.mean);
  e.sd = std::sqrt(ss / (R - 1));
  const boost::math::students_t dist(R - 1);
  const double q = boost::math::quantile(dist, 1.0 - (1.0 - level) / 2.0);
  const double half = q * e.sd / std::sqrt(R);
  e.all_extinct =
      std::all_of(e.replicas.begin(), e.replicas.end(), [](const Replica& r) { return r.extinct; });
  e.lo = std::max(0.0, e.mean - half);
  e.hi = e.lower_only || e.all_extinct ? kInf : e.mean + half;
  e.rel_halfwidth = e.mean > 0 && !e.lower_only ? half / e.mean : kInf;
}

}  // namespace

Estimate estimate(const Config& c, int threads, double level) {
  validate(c);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  Estimate e;
  e.level = level;
  e.replicas.resize(static_cast<std::size_t>(c.replicas));
  std::atomic<int> next{0};
  auto work = [&] {
    for (int k = next++; k < c.replicas; k = next++) {
      e.replicas[static_cast<std::size_t>(k)] = run_replica(c, static_cast<std::uint64_t>(k));
    }
  };
  const int t = std::max(1, std::min(threads, c.replicas));
  std::vector<std::thread> pool;
  for (int i = 1; i < t; ++i) pool.emplace_back(work);
  work();
  for (std::thread& th : pool) th.join();

  summarize(e, level);
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  e.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return e;
}

}  // namespace ovm::ams
