#include "ovm/certificates/flow.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <queue>
#include <sstream>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"

namespace ovm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The parameters as constants of a recorded vector field.
Params<ode::Var> tape_params(const ode::Var& like, const Params<Interval>& p) {
  auto c = [&](const Interval& v) { return ode::constant(like, v); };
  return Params<ode::Var>{c(p.alpha), c(p.beta), c(p.d), c(p.v0), c(p.x0), c(p.y0), c(p.tanh2)};
}

// A side of the initial data wider than the enclosure of a decimal point (a few ulps): such
// sides make a box (a lower Taylor order, a boundary cover, point runs for min_gap).
bool wide(const Interval& v) {
  return v.width() > 1e-10 * v.mag();
}

// Over a box of initial data the Taylor coefficients of high order are overestimated (their
// enclosures over the box grow with the order), which feeds Lohner's wrapping: boxes get a low
// order, and a local error against the width of FlowOptions::box_width_tol.
ode::Integrator<2> make_integrator(const Params<Interval>& p, FlowCoordinates coords,
                                   const FlowOptions& options) {
  ode::Options opt = options.ode;
  const bool box = wide(p.x0) || wide(p.y0);
  if (box && opt.order == 0) {
    opt.order = options.box_order;
    opt.width_tol = std::fmin(opt.width_tol, options.box_width_tol);
  }
  opt.positive = {0};
  opt.max_steps = options.max_steps;
  if (coords == FlowCoordinates::xU) {
    opt.names = {"x", "U"};
    return ode::Integrator<2>([&](const auto& u) { return B_xU(tape_params(u[0], p), u[0], u[1]); },
                              opt);
  }
  opt.names = {"x", "y"};
  return ode::Integrator<2>([&](const auto& u) { return B(tape_params(u[0], p), u[0], u[1]); },
                            opt);
}

// The definiteness of -dW/dt on the strip X (flow_model.hpp, lyapunov_W): with
// g in P''(hull(X, x_inf)), b = alpha + beta/x^2, a = b - kappa: g > 0, a > 0, 4 a g > kappa b^2.
bool definite_on(const Params<Interval>& p, double kappa, const Interval& X, const Interval& xi) {
  const Interval g = potential_second(p, Interval::hull(X, xi));
  const Interval b = p.alpha + p.beta / sqr(X);
  const Interval a = b - kappa;
  return g.lo() > 0 && a.lo() > 0 && (4.0 * a * g - kappa * sqr(b)).lo() > 0;
}

bool definite_on_strip(const Params<Interval>& p, double kappa, double xa, double xb,
                       const Interval& xi, long& boxes) {
  std::vector<Interval> stack{Interval(xa, xb)};
  while (!stack.empty()) {
    const Interval X = stack.back();
    stack.pop_back();
    if (++boxes > 20000) return false;
    if (definite_on(p, kappa, X, xi)) continue;
    const double m = X.mid();
    if (!(m > X.lo() && m < X.hi()) || X.width() < 1e-9 * std::fmax(1.0, X.mag())) return false;
    stack.emplace_back(X.lo(), m);
    stack.emplace_back(m, X.hi());
  }
  return true;
}

// The lowest (or highest) x of [a, b] that the predicate `excluded(X)` cannot rule out, found
// by bisection from that end: every x beyond the returned bound is excluded.
template <class Excluded>
double first_not_excluded(Excluded&& excluded, double a, double b, bool from_low) {
  double lo = a, hi = b;
  // Invariant: [a, lo] (from_low) or [hi, b] (from the top) is excluded.
  for (int it = 0; it < 40; ++it) {
    const double m = 0.5 * (lo + hi);
    if (!(m > lo && m < hi)) break;
    if (from_low ? excluded(Interval(a, m)) : excluded(Interval(m, b))) {
      (from_low ? lo : hi) = m;
    } else {
      (from_low ? hi : lo) = m;
    }
  }
  return from_low ? lo : hi;
}

}  // namespace

bool CaptureSet::contains(const Params<Interval>& p, const Interval& x, const Interval& y) const {
  return contains(p, x, y, level);
}
bool CaptureSet::contains(const Params<Interval>& p, const Interval& x, const Interval& y,
                          double w) const {
  if (!proved || !(w <= level) || !(x.lo() >= xa && x.hi() <= xb)) return false;
  // S_w lies in the box x_range x y_range: a test without elementary functions first.
  if (!(x_range.contains(x) && y_range.contains(y))) return false;
  try {
    return lyapunov_W(p, kappa, x, y).hi() <= w;
  } catch (const DomainError&) {
    return false;
  }
}

Interval CaptureSet::x_range_at(const Params<Interval>& p, double w) const {
  const Interval xi = x_inf(p);
  // Where min_y W = P - kappa^2 u^2/2 > w, x is outside S_w.
  auto excluded = [&](const Interval& X) { return lyapunov_W_min_over_y(p, kappa, X).lo() > w; };
  return Interval(first_not_excluded(excluded, xa, xi.lo(), true),
                  first_not_excluded(excluded, xi.hi(), xb, false));
}

Interval CaptureSet::y_range_at(const Params<Interval>& p, double w,
                                const Interval& x_range) const {
  // (y + kappa u)^2 <= 2 (w - P) + kappa^2 u^2 <= 2 w + kappa^2 u^2 (P >= 0).
  const Interval xi = x_inf(p);
  const Interval u(std::fmax((xi - x_range.lo()).hi(), (x_range.hi() - xi).hi()));
  const Interval ymax = kappa * u + sqrt(2.0 * Interval(w) + kappa * kappa * sqr(u));
  return Interval(-ymax.hi(), ymax.hi());
}

CaptureSet verify_capture_set(const Params<Interval>& p, double kappa, double xa, double xb,
                              double level) {
  CaptureSet s;
  s.kappa = kappa;
  s.level = level;
  s.xa = xa;
  s.xb = xb;
  try {
    const Interval xi = x_inf(p);
    if (!(kappa > 0 && xa > 0 && xa < xi.lo() && xi.hi() < xb && level > 0)) {
      s.why = "needs kappa > 0, 0 < xa < x_inf < xb and level > 0";
      return s;
    }
    const double side = std::fmin(lyapunov_W_min_over_y(p, kappa, Interval(xa)).lo(),
                                  lyapunov_W_min_over_y(p, kappa, Interval(xb)).lo());
    if (!(side > level)) {
      s.why = "min_y W on a side of the strip is not above the level (" + fmt_short(side) + ")";
      return s;
    }
    if (!definite_on_strip(p, kappa, xa, xb, xi, s.boxes)) {
      s.why = "-dW/dt is not proved definite on the strip";
      return s;
    }
    s.x_range = s.x_range_at(p, level);
    s.y_range = s.y_range_at(p, level, s.x_range);
    s.proved = true;  // last: a DomainError above leaves the set unproved
  } catch (const DomainError& e) {
    s.why = std::string("capture set: ") + e.what();
  }
  return s;
}

CaptureSet capture_set(const Params<Interval>& p) {
  CaptureSet s;
  long boxes = 0;
  try {
    const Interval xi = x_inf(p);
    const Interval k = potential_second(p, xi);
    const Interval b = p.alpha + p.beta / sqr(xi);
    // kappa from the linearisation: -dW/dt is definite at the equilibrium iff
    // kappa < 4 b k / (b^2 + 4 k); the strip is then as wide as the definiteness allows.
    const double kappa_lin = (2.0 * b * k / (sqr(b) + 4.0 * k)).mid();
    for (double frac : {0.9, 0.75, 0.6, 0.5, 0.4, 0.3, 0.22, 0.15, 0.1, 0.06, 0.03, 0.015}) {
      for (double scale : {1.0, 0.5, 0.25}) {
        const double kappa = kappa_lin * scale;
        const double w = frac * xi.lo();
        const double xa = (xi - w).lo(), xb = (xi + w).hi();
        if (!(xa > 0)) continue;
        const double level = 0.95 * std::fmin(lyapunov_W_min_over_y(p, kappa, Interval(xa)).lo(),
                                              lyapunov_W_min_over_y(p, kappa, Interval(xb)).lo());
        s = verify_capture_set(p, kappa, xa, xb, level);
        boxes += s.boxes;
        s.boxes = boxes;
        if (s.proved) return s;
      }
    }
    s.why = "no strip around x_inf on which -dW/dt is proved definite";
  } catch (const DomainError& e) {
    s.why = std::string("capture set: ") + e.what();
  }
  return s;
}

ode::Box<2> FlowPiece::xy(const ode::Box<2>& u) const {
  if (coordinates == FlowCoordinates::xU) return {u[0], y_of_U(p, u[0], u[1])};
  return u;
}

bool FlowPiece::in_band(std::size_t j) const {
  for (const Band& b : bands) {
    if (j >= b.first && j < b.first + b.count) return true;
  }
  return false;
}

double FlowPiece::slack(std::size_t j) const {
  double s = 0;
  for (const Band& b : bands) {
    if (j >= b.first + b.count) s = (b.exit_time - Interval(b.exit_time.lo())).hi();
  }
  return s;
}

Interval FlowPiece::duration(std::size_t j) const {
  for (const Band& b : bands) {
    if (j >= b.first && j < b.first + b.count) return b.durations[j - b.first];
  }
  return Interval(steps[j].t.hi()) - Interval(steps[j].t.lo());
}

namespace {

// One piece: from the box `start` at t = 0 until capture (and the sublevel set that does not
// loosen min_gap), or until the enclosure is too wide (the caller splits the start box: the
// Lohner set keeps the thin image of a small box, a box restarted from a hull would not), or
// failure.
using Clock = std::chrono::steady_clock;

bool past(Clock::time_point deadline) {
  return Clock::now() > deadline;
}

// The (x, y) box of a band in the piece's coordinates.
ode::Box<2> to_coordinates(const Params<Interval>& p, FlowCoordinates coords,
                           const ode::Box<2>& z) {
  if (coords == FlowCoordinates::xU) return {z[0], U_of(p, z[0], z[1])};
  return z;
}

// The sublevel sets S_w that end the pieces, on a geometric grid of levels w = level 2^(-k/16)
// so that the pieces of one parameter box share them: x_range_at (a bisection of 80
// evaluations of P) is computed once per grid level, not once per piece. S_w for the grid level
// at or above W(end box) contains the end box and is forward invariant like every S_w.
class SublevelGrid {
 public:
  explicit SublevelGrid(const CaptureSet& S) : S_(S) {}
  // The smallest grid level >= w (the lowest one for w below it); w <= level.
  double level_above(double w) const {
    int k = w > 0 ? static_cast<int>(std::floor(-16.0 * std::log2(w / S_.level))) : kLowest;
    k = std::clamp(k, 0, kLowest);
    while (k > 0 && !(at(k) >= w)) --k;
    return at(k);
  }
  // x_range_at(p, w) for a grid level w; p differs from the capture set's only in (x0, y0).
  const Interval& x_range(const Params<Interval>& p, double w) {
    auto it = ranges_.find(w);
    if (it == ranges_.end()) it = ranges_.emplace(w, S_.x_range_at(p, w)).first;
    return it->second;
  }

 private:
  static constexpr int kLowest = 640;  // level 2^-40
  double at(int k) const { return k == 0 ? S_.level : S_.level * std::exp2(-k / 16.0); }
  const CaptureSet& S_;
  std::map<double, Interval> ranges_;
};

// The integration of one piece in segments: from `from` at time t0 (true times up to `slack`
// later) until capture, failure, or a band entry; a band's exit starts the next segment.
struct PieceRun {
  const Params<Interval>& p;
  const CaptureSet& S;
  const FlowOptions& o;
  Clock::time_point deadline;
  bool& out_of_time;
  FlowPiece& piece;
  SublevelGrid& grid;
  bool captured = false, done = false, wide = false;
  double seen = 0;  // an upper bound of the gaps seen so far
  long count = 0;
  ode::Box<2> from;
  double t0 = 0, slack = 0;
  ode::Result<2> r;
  bool bands = false;
  double band_below = 0, b_stop = 0;
  BandOptions first_slab;
  double too_wide = 0;  // of the current segment
  bool band_next = false;

  PieceRun(const Params<Interval>& p_, const CaptureSet& S_, const FlowOptions& o_,
           Clock::time_point deadline_, bool& out_of_time_, FlowPiece& piece_, SublevelGrid& grid_)
      : p(p_),
        S(S_),
        o(o_),
        deadline(deadline_),
        out_of_time(out_of_time_),
        piece(piece_),
        grid(grid_) {
    seen = p.x0.hi();
    from = piece.start;
    bands = o.bands;
    const Interval xi = x_inf(p);
    band_below = xi.lo() / 2;
    b_stop = o.band.stiff * (p.alpha + p.beta / sqr(xi)).hi();
    first_slab = o.band;
    first_slab.max_slabs = 1;
  }

  // After capture: the smallest sublevel set holding the end box; done when it lies right of
  // the gaps seen (or after a long time).
  bool settled(const ode::Step<2>& st, const ode::Box<2>& z) {
    const double w = grid.level_above(lyapunov_W(p, S.kappa, z[0], z[1]).hi());
    const bool late = st.t.hi() > piece.capture_time + 1000.0;
    if (!S.contains(p, z[0], z[1], w) ||
        !(lyapunov_W_min_over_y(p, S.kappa, Interval(seen)).lo() > w || late)) {
      return false;
    }
    const Interval xr = grid.x_range(p, w);
    if (!(xr.lo() > seen || late)) return false;
    piece.final_time = st.t.hi() + slack;
    piece.final_level = w;
    piece.final_x_range = xr;
    piece.final_y_range = S.y_range_at(p, w, xr);
    return done = true;
  }

  // A band is tried left of where the last one ended (the cheap tests first).
  bool band_ahead(const ode::Box<2>& z) const {
    return bands && z[1].lo() > 0 && z[0].hi() < band_below &&
           (p.alpha + p.beta / sqr(z[0])).lo() > b_stop && band_worthwhile(p, z, o.band) &&
           !trapping_band(p, z, first_slab).slabs.empty();
  }

  // The integrator's stop test after each step.
  bool stop_after(const ode::Step<2>& st) {
    if (++count % 256 == 0 && past(deadline)) return out_of_time = true;
    const ode::Box<2> z = piece.xy(st.end);
    seen = std::fmin(seen, z[0].hi());
    if (!captured && S.contains(p, z[0], z[1])) {
      captured = true;
      piece.capture_time = st.t.hi() + slack;
      piece.capture_width = std::fmax(st.end[0].width(), st.end[1].width());
    }
    if (captured) return settled(st, z);
    if (band_ahead(z)) return band_next = true;
    return wide = std::fmax(st.end[0].width(), st.end[1].width()) > too_wide;
  }

  // One segment; whether a band follows it.
  bool segment(const ode::Integrator<2>& integ) {
    const double from_width = std::fmax(from[0].width(), from[1].width());
    too_wide = std::fmax(o.split_growth * from_width, 1e-3 * S.x_range.width());
    band_next = false;
    r = integ.integrate(from, t0, o.t_max, [&](const ode::Step<2>& st) { return stop_after(st); });
    piece.steps.insert(piece.steps.end(), r.steps.begin(), r.steps.end());
    return band_next;
  }

  // The band entered at the end of the segment, as steps; whether to integrate on.
  bool cross_band(FlowCoordinates coords) {
    const TrappingBand band = trapping_band(p, piece.xy(r.end), o.band);
    if (band.slabs.empty()) {
      // (Not expected: its first slab was proved.) Go on integrating without bands.
      bands = false;
      from = r.end;
      t0 = r.t_reached;
      return true;
    }
    FlowPiece::Band b;
    b.first = piece.steps.size();
    b.count = band.slabs.size();
    // The entry time is r.t_reached + [0, slack].
    Interval t_in = Interval(r.t_reached) + Interval(0.0, slack);
    for (const BandSlab& sl : band.slabs) {
      ode::Step<2> st;
      const Interval t_out = t_in + sl.duration;
      st.t = Interval(t_in.lo(), t_out.hi());
      st.enclosure = to_coordinates(p, coords, sl.over);
      st.end = to_coordinates(p, coords, sl.exit);
      st.order = 0;
      piece.steps.push_back(st);
      b.durations.push_back(sl.duration);
      seen = std::fmin(seen, sl.exit[0].hi());
      t_in = t_out;
    }
    b.exit_time = t_in;
    band_below = std::fmin(band_below, band.slabs.front().x.lo());
    piece.bands.push_back(b);
    from = piece.steps.back().end;
    t0 = t_in.lo();
    slack = (t_in - t0).hi();
    return t0 < o.t_max;
  }

  // The end of the piece: captured, or why not.
  void finish() {
    if (captured && !done && r.ok) {
      // t_max reached after capture: the capture set itself.
      piece.final_time = r.t_reached + slack;
      piece.final_level = S.level;
      piece.final_x_range = S.x_range;
      piece.final_y_range = S.y_range;
      done = true;
    }
    if (done) {
      piece.captured = true;
    } else if (out_of_time) {
      piece.diagnostic = "the time budget of " + fmt_short(o.max_seconds) +
                         " s (--max-seconds) was spent at t = " + fmt_short(r.t_reached);
    } else if (wide) {
      piece.diagnostic =
          "the enclosure grew wider than " + fmt_short(o.split_growth) +
          " times its start (or 1e-3 of the capture set) at t = " + fmt_short(r.t_reached) +
          " before capture";
    } else if (!r.ok) {
      piece.diagnostic = r.diagnostic;
    } else {
      piece.diagnostic = "not captured by t_max = " + fmt_short(o.t_max);
    }
  }
};

FlowPiece enclose_piece(const Params<Interval>& p, const CaptureSet& S, FlowCoordinates coords,
                        const ode::Box<2>& start, const FlowOptions& o, Clock::time_point deadline,
                        SublevelGrid& grid, bool& out_of_time) {
  FlowPiece piece;
  piece.p = p;
  piece.capture = S;
  piece.coordinates = coords;
  piece.start = start;
  if (!S.proved) {
    piece.diagnostic = S.why;
    return piece;
  }
  try {
    const ode::Integrator<2> integ = make_integrator(p, coords, o);
    PieceRun run(p, S, o, deadline, out_of_time, piece, grid);
    while (run.segment(integ) && run.cross_band(coords)) {
    }
    run.finish();
  } catch (const DomainError& e) {
    piece.diagnostic = e.what();
  }
  return piece;
}

// Bisects a box of initial data across its relatively widest component.
bool split_box(const ode::Box<2>& z, ode::Box<2>& a, ode::Box<2>& b) {
  const double rx = z[0].width() / z[0].mag(), ry = z[1].width() / std::fmax(z[1].mag(), 1.0);
  const int i = rx >= ry ? 0 : 1;
  const double m = z[i].mid();
  if (!(m > z[i].lo() && m < z[i].hi())) return false;
  a = z;
  b = z;
  a[i] = Interval(z[i].lo(), m);
  b[i] = Interval(m, z[i].hi());
  return true;
}

// The boxes the pieces of one parameter box start from: the box of initial data, or its four
// edges (BoxCover::boundary; the corners are shared, which is harmless).
std::vector<ode::Box<2>> initial_boxes(const Params<Interval>& p, const FlowOptions& o) {
  if (!boundary_cover(p, o)) return {{p.x0, p.y0}};
  const Interval xl(p.x0.lo()), xh(p.x0.hi()), yl(p.y0.lo()), yh(p.y0.hi());
  return {{p.x0, yh}, {p.x0, yl}, {xh, p.y0}, {xl, p.y0}};
}

// The whole flow for one parameter box: the box of initial data (or each of its edges) split
// where a piece fails. `leaves` counts the pieces of all parameter boxes together.
bool enclose_root(const Params<Interval>& p, const CaptureSet& S, const FlowOptions& o,
                  std::vector<FlowPiece>& out, std::string& why, int& leaves,
                  Clock::time_point deadline) {
  const FlowCoordinates coords = o.coordinates;
  SublevelGrid grid(S);
  std::vector<ode::Box<2>> work = initial_boxes(p, o);
  leaves += static_cast<int>(work.size()) - 1;
  if (leaves > o.max_pieces) {
    why = "the boundary cover needs its 4 edges (more than " + std::to_string(o.max_pieces) +
          " pieces)";
    return false;
  }
  while (!work.empty()) {
    const ode::Box<2> z = work.back();
    work.pop_back();
    Params<Interval> q = p;
    q.x0 = z[0];
    q.y0 = z[1];
    const ode::Box<2> start =
        coords == FlowCoordinates::xU ? ode::Box<2>{q.x0, U_of(q, q.x0, q.y0)} : z;
    bool out_of_time = false;
    FlowPiece piece = enclose_piece(q, S, coords, start, o, deadline, grid, out_of_time);
    if (piece.captured) {
      out.push_back(std::move(piece));
      continue;
    }
    ode::Box<2> a, b;
    if (out_of_time || leaves + 1 > o.max_pieces || !split_box(z, a, b)) {
      why = piece.diagnostic + (leaves + 1 > o.max_pieces
                                    ? " (more than " + std::to_string(o.max_pieces) + " pieces)"
                                    : "");
      return false;
    }
    ++leaves;
    work.push_back(b);
    work.push_back(a);
  }
  return true;
}

bool model_is_point(const Params<Interval>& q) {
  return q.alpha.is_point() && q.beta.is_point() && q.d.is_point() && q.v0.is_point();
}

}  // namespace

bool boundary_cover(const Params<Interval>& p, const FlowOptions& o) {
  return o.box_cover == BoxCover::boundary && wide(p.x0) && wide(p.y0);
}

namespace {

Clock::time_point deadline_after(Clock::time_point start, double seconds) {
  return start +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// enclose_flow with the deadline given (the run's own, for min_gap's point runs).
FlowEnclosure enclose_until(const Params<Interval>& p, const FlowOptions& o,
                            Clock::time_point deadline) {
  const auto start = Clock::now();
  FlowEnclosure e;
  e.captured = true;
  e.boundary = boundary_cover(p, o);
  e.initial = {p.x0, p.y0};
  e.deadline = deadline;
  // Parameter boxes are split (from t = 0) only where a whole run fails.
  std::deque<Params<Interval>> queue{p};
  int roots = 1, leaves = 0;
  while (!queue.empty()) {
    const Params<Interval> q = queue.front();
    queue.pop_front();
    const CaptureSet S = capture_set(q);
    std::vector<FlowPiece> pieces;
    std::string why;
    ++leaves;
    const bool ok = enclose_root(q, S, o, pieces, why, leaves, deadline);
    Params<Interval> a, b;
    if (!ok && !model_is_point(q) && leaves + 2 <= o.max_pieces && !past(deadline) &&
        bisect_widest(q, a, b)) {
      queue.push_back(a);
      queue.push_back(b);
      ++roots;
      continue;
    }
    if (!ok && e.captured) {
      e.captured = false;
      e.diagnostic = why;
    }
    for (auto& pc : pieces) e.pieces.push_back(std::move(pc));
  }
  e.roots = roots;
  e.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return e;
}

}  // namespace

FlowEnclosure enclose_flow(const Params<Interval>& p, const FlowOptions& o) {
  return enclose_until(p, o, deadline_after(Clock::now(), o.max_seconds));
}

ode::Box<2> StepTaylorForm::at(const Interval& s) const {
  ode::Box<2> v;
  Interval sp(1.0);
  for (int k = 0; k <= n; ++k) sp = sp * s;  // s^{n+1}
  for (int i = 0; i < 2; ++i) {
    Interval acc = c[n][i];
    for (int k = n - 1; k >= 0; --k) acc = acc * s + c[k][i];
    v[i] = acc + r[i] * sp;
  }
  return v;
}

double StepTaylorForm::lower(int i, const Interval& S) const {
  const double m = S.mid();
  Interval q = c[n][i], dq = n * c[n][i];
  for (int k = n - 1; k >= 0; --k) q = q * m + c[k][i];
  for (int k = n - 1; k >= 1; --k) dq = dq * S + k * c[k][i];
  Interval sp(1.0);
  for (int k = 0; k <= n; ++k) sp = sp * S;
  const double mv = (q + dq * (S - m) + r[i] * sp).lo();
  return std::fmax(mv, at(S)[i].lo());
}

namespace {

StepTaylorForm taylor_form(const ode::Integrator<2>& integ, const ode::Box<2>& start,
                           const ode::Step<2>& st) {
  StepTaylorForm f;
  f.n = st.order;
  f.c = integ.taylor(start, f.n);
  f.r = integ.taylor(st.enclosure, f.n + 1)[f.n + 1];
  f.t0 = st.t.lo();
  f.h = (Interval(st.t.hi()) - Interval(st.t.lo())).hi();
  return f;
}

}  // namespace

StepTaylorForm step_taylor_form(const FlowPiece& pc, std::size_t j, const FlowOptions& o) {
  return taylor_form(make_integrator(pc.p, pc.coordinates, o),
                     j == 0 ? pc.start : pc.steps[j - 1].end, pc.steps[j]);
}

EntryVelocity entry_velocity(const FlowPiece& pc, const Interval& level, const FlowOptions& o) {
  EntryVelocity r;
  const ode::Integrator<2> integ = make_integrator(pc.p, pc.coordinates, o);
  for (std::size_t j = 0; j < pc.steps.size(); ++j) {
    const ode::Step<2>& st = pc.steps[j];
    const ode::Box<2> over = pc.xy(st.enclosure);
    if (over[0].lo() > level.hi() || over[0].hi() < level.lo() || over[1].lo() >= 0) continue;
    if (pc.in_band(j)) {  // (y > 0 in a band, so not reached; the box itself otherwise)
      const Interval y(over[1].lo(), std::fmin(over[1].hi(), 0.0));
      r.y = r.entered ? Interval::hull(r.y, y) : y;
      r.entered = true;
      continue;
    }
    const StepTaylorForm f = taylor_form(integ, j == 0 ? pc.start : pc.steps[j - 1].end, st);
    // Bisection in time: keep the parts where x can equal the level with y < 0.
    std::vector<std::pair<Interval, int>> stack{{Interval(0.0, f.h), 0}};
    while (!stack.empty()) {
      const auto [S, depth] = stack.back();
      stack.pop_back();
      ode::Box<2> z = pc.xy(f.at(S));
      z[0] = intersect(z[0], over[0]);
      z[1] = intersect(z[1], over[1]);
      if (z[0].lo() > level.hi() || z[0].hi() < level.lo() || z[1].lo() >= 0) continue;
      const double m = S.mid();
      if (depth >= 40 || !(m > S.lo() && m < S.hi())) {
        const Interval y(z[1].lo(), std::fmin(z[1].hi(), 0.0));
        r.y = r.entered ? Interval::hull(r.y, y) : y;
        r.entered = true;
        continue;
      }
      stack.push_back({Interval(S.lo(), m), depth + 1});
      stack.push_back({Interval(m, S.hi()), depth + 1});
    }
  }
  return r;
}

namespace {

// The branch and bound of the minimum gap: a queue of (piece, step, time interval) by lower
// bound of x, and the smallest x attained so far (ub, at g.t_at).
struct GapEntry {
  double lower;
  int piece, step;  // step -1: the capture set after capture
  Interval S;
  bool operator<(const GapEntry& other) const { return lower > other.lower; }
};

struct GapSearch {
  const FlowEnclosure& e;
  MinGap g;
  std::priority_queue<GapEntry> queue;
  double ub = kInf;
  std::vector<ode::Integrator<2>> integs;
  std::map<std::pair<int, int>, StepTaylorForm> forms;

  void attained(double x, double t) {
    if (x < ub) {
      ub = x;
      g.t_at = t;
    }
  }
  const StepTaylorForm& form(int piece, int step) {
    const auto key = std::make_pair(piece, step);
    auto it = forms.find(key);
    if (it == forms.end()) {
      const FlowPiece& pc = e.pieces[piece];
      const ode::Box<2> start = step == 0 ? pc.start : pc.steps[step - 1].end;
      it = forms.emplace(key, taylor_form(integs[piece], start, pc.steps[step])).first;
    }
    return it->second;
  }
};

// Every step of every piece (and the capture set) in the queue, the ends of the steps as the
// first values attained.
void seed_gap_search(GapSearch& gs, const FlowOptions& o) {
  for (int i = 0; i < static_cast<int>(gs.e.pieces.size()); ++i) {
    const FlowPiece& pc = gs.e.pieces[i];
    gs.integs.push_back(make_integrator(pc.p, pc.coordinates, o));
    gs.attained(pc.p.x0.hi(), 0);
    for (int j = 0; j < static_cast<int>(pc.steps.size()); ++j) {
      const ode::Step<2>& st = pc.steps[j];
      gs.queue.push({st.enclosure[0].lo(), i, j, Interval(0.0, kInf)});
      gs.attained(st.end[0].hi(), st.t.hi());
    }
    if (pc.captured) gs.queue.push({pc.final_x_range.lo(), i, -1, Interval(0.0)});
  }
}

// Splits the entry with the smallest lower bound in time; false when the search stops.
bool refine_gap(GapSearch& gs, long& pops) {
  const GapEntry top = gs.queue.top();
  if (top.step < 0) return false;
  // Tight to the rounding, or to the width of the enclosure (a box of initial data).
  const FlowPiece& pc = gs.e.pieces[top.piece];
  const ode::Box<2>& end = pc.steps[top.step].end;
  const double tol = 1e-14 * std::fabs(gs.ub) + std::fmax(end[0].width(), end[1].width());
  if (gs.ub - top.lower <= tol || ++pops > 40000) return false;
  if (pc.in_band(top.step)) return false;  // a band's slab: its lower bound cannot be refined
  gs.queue.pop();
  const StepTaylorForm& f = gs.form(top.piece, top.step);
  const Interval S = top.S.hi() == kInf ? Interval(0.0, f.h) : top.S;
  const double m = S.mid();
  if (!(m > S.lo() && m < S.hi())) {
    gs.queue.push({std::fmax(top.lower, f.lower(0, S)), top.piece, top.step, S});
    return false;  // cannot split further
  }
  for (const Interval& half : {Interval(S.lo(), m), Interval(m, S.hi())}) {
    gs.attained(f.at(Interval(half.mid()))[0].hi(), f.t0 + half.mid());
    gs.queue.push({std::fmax(top.lower, f.lower(0, half)), top.piece, top.step, half});
  }
  return true;
}

// The times where x can still be below ub (the entries left in the queue).
Interval gap_times(GapSearch& gs) {
  double t_lo = kInf, t_hi = -kInf;
  while (!gs.queue.empty()) {
    const GapEntry en = gs.queue.top();
    gs.queue.pop();
    if (en.lower > gs.ub) break;
    const FlowPiece& pc = gs.e.pieces[en.piece];
    if (en.step < 0) {
      t_lo = std::fmin(t_lo, pc.final_time);
      t_hi = kInf;
      continue;
    }
    const ode::Step<2>& st = pc.steps[en.step];
    // Times after a band are known up to its slack.
    const double slack = pc.slack(en.step);
    if (en.S.hi() == kInf) {
      t_lo = std::fmin(t_lo, st.t.lo());
      t_hi = std::fmax(t_hi, (Interval(st.t.hi()) + slack).hi());
    } else {
      t_lo = std::fmin(t_lo, (st.t.lo() + en.S).lo());
      t_hi =
          std::fmax(t_hi, (std::fmin((st.t.lo() + en.S).hi(), st.t.hi()) + Interval(slack)).hi());
    }
  }
  return t_lo <= t_hi ? Interval(t_lo, t_hi) : Interval(gs.g.t_at);
}

}  // namespace

namespace {

// The branch and bound alone, with an attained value `ub` (at t_at) known beforehand.
MinGap search_gap(const FlowEnclosure& e, const FlowOptions& o, double ub, double t_at) {
  GapSearch gs{e, {}, {}, kInf, {}, {}};
  seed_gap_search(gs, o);
  gs.attained(ub, t_at);
  long pops = 0;
  while (!gs.queue.empty() && refine_gap(gs, pops)) {
  }
  gs.g.boxes = pops;
  const double lb = gs.queue.empty() ? gs.ub : gs.queue.top().lower;
  gs.g.piece = gs.queue.empty() ? -1 : gs.queue.top().piece;
  gs.g.value = Interval(std::fmin(lb, gs.ub), gs.ub);
  gs.g.t_range = gap_times(gs);
  return gs.g;
}

// Side v of a piece at k (0: its lower end, 1: its middle, 2: its upper end) as initial data
// inside the box side `of`: a double strictly inside a wide side's enclosure (whose ends may
// lie outside the decimals they enclose), or the side itself when it is a decimal point's
// enclosure.
Interval inward_point(const Interval& v, const Interval& of, int k) {
  if (!wide(of)) return of;
  const double lo = std::nextafter(of.lo(), kInf), hi = std::nextafter(of.hi(), -kInf);
  const double at = k == 0 ? v.lo() : k == 1 ? v.mid() : v.hi();
  return Interval(std::fmin(std::fmax(at, lo), hi));
}

// The trajectories from the ends of the diagonal and the centre of `pc`, enclosed as points
// (inward_point), attain min gaps of their own: the smallest of their attained values, when
// below value.hi, replaces it (t_range, for the larger value.hi, still contains every time
// where x can be below it).
void tighten_attained(const FlowPiece& pc, const FlowEnclosure& e, const FlowOptions& o,
                      MinGap& g) {
  const Params<Interval>& p = pc.p;
  if (!wide(e.initial[0]) && !wide(e.initial[1])) return;
  for (int k = 0; k < 3; ++k) {
    if (past(e.deadline)) {
      g.out_of_time = true;
      return;
    }
    Params<Interval> q = p;
    q.x0 = inward_point(p.x0, e.initial[0], k);
    q.y0 = inward_point(p.y0, e.initial[1], k);
    const FlowEnclosure point = enclose_until(q, o, e.deadline);
    if (!point.captured) continue;
    const MinGap own = search_gap(point, o, kInf, 0);
    if (own.value.hi() < g.value.hi()) {
      g.value = Interval(std::fmin(g.value.lo(), own.value.hi()), own.value.hi());
      g.t_at = own.t_at;
      g.point_run = true;
      g.point = {q.x0, q.y0};
    }
  }
}

// Piece i replaced by the two halves of its initial data, each enclosed again with the piece's
// capture set; false (e unchanged) when it cannot be split or a half is not captured (as when
// e.deadline passes).
bool bisect_piece(FlowEnclosure& e, int i, const FlowOptions& o) {
  const FlowPiece& pc = e.pieces[i];
  ode::Box<2> halves[2];
  if (!split_box({pc.p.x0, pc.p.y0}, halves[0], halves[1])) return false;
  SublevelGrid grid(pc.capture);
  std::vector<FlowPiece> out;
  for (const ode::Box<2>& z : halves) {
    Params<Interval> q = pc.p;
    q.x0 = z[0];
    q.y0 = z[1];
    const ode::Box<2> start =
        pc.coordinates == FlowCoordinates::xU ? ode::Box<2>{q.x0, U_of(q, q.x0, q.y0)} : z;
    bool out_of_time = false;
    out.push_back(
        enclose_piece(q, pc.capture, pc.coordinates, start, o, e.deadline, grid, out_of_time));
    if (!out.back().captured) return false;
  }
  e.pieces[i] = std::move(out[0]);
  e.pieces.push_back(std::move(out[1]));
  return true;
}

}  // namespace

MinGap certify_min_gap(const FlowEnclosure& e, const FlowOptions& o) {
  MinGap g = search_gap(e, o, kInf, 0);
  if (g.piece >= 0) tighten_attained(e.pieces[g.piece], e, o, g);
  return g;
}

MinGap refine_min_gap(FlowEnclosure& e, const FlowOptions& o) {
  MinGap g = certify_min_gap(e, o);
  int bisections = 0, stalled = 0;
  while (bisections < o.gap_refinements && stalled < 3 && g.piece >= 0 &&
         g.value.width() > o.gap_rel_tol * g.value.hi()) {
    if (past(e.deadline) || !bisect_piece(e, g.piece, o)) {
      g.out_of_time = g.out_of_time || past(e.deadline);
      break;
    }
    ++bisections;
    MinGap next = search_gap(e, o, g.value.hi(), g.t_at);
    stalled = next.value.lo() > g.value.lo() ? 0 : stalled + 1;
    next.point_run = g.point_run;
    next.point = g.point;
    next.out_of_time = g.out_of_time;
    g = next;
  }
  g.bisections = bisections;
  return g;
}

}  // namespace ovm
