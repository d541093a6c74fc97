// The flow certificate (flow.hpp): a floating-point reference trajectory (Boost.Odeint,
// Runge-Kutta-Fehlberg 7(8) at tolerance 1e-15, on the model's B instantiated on double) lies
// inside the enclosures; min_gap encloses the reference's minimum; wrong capture sets and wrong
// gaps are refused; a box of initial data covers its corner and centre trajectories, in both
// covers (the box's boundary, where the centre is checked against the reported min_gap and
// capture set with a 256-bit reference, and the whole box); the hard box proves; bad options
// exit 2 with nothing written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mpfr_flow_ref.hpp"
#include "ovm/certificates/flow.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/odeint_reference.hpp"
#include "ovm/provers/prover.hpp"
#include "run_command.hpp"

namespace {

using ovm::Interval;
namespace ode = ovm::ode;
namespace fs = std::filesystem;

ovm::Params<Interval> point(double x0, double y0) {
  return ovm::make_params<Interval>(1.0, 1.0, 1.0, 1.0, x0, y0);
}

using Ref = std::vector<ode::ReferencePoint<2>>;

Ref reference(double x0, double y0, const std::array<double, 2>& u, double t0,
              const std::vector<double>& times) {
  const ovm::Params<double> pd = ovm::make_params(1.0, 1.0, 1.0, 1.0, x0, y0);
  return ode::odeint_reference<2>([&](const auto& v) { return ovm::B(pd, v[0], v[1]); }, u, t0,
                                  times);
}

// The reference from (x0, y0) at three times of every Taylor step of `pc`, checked against the
// step's (x, y) enclosure, and at the step end against the end box (up to the reference's own
// error). Across a trapping band it is sampled densely: every sample with x in a slab lies in
// that slab's box, and where it crosses the band's exit x (by interpolation between fine
// samples) its time lies in the band's exit time and its y in the exit box; the steps after the
// band are checked against the reference restarted there, on their own clock. Returns the
// smallest x the reference visits.
double check_reference(const ovm::FlowPiece& pc, double x0, double y0, double end_tol) {
  std::array<double, 2> u{x0, y0};
  double t_start = 0, min_x = x0;
  std::size_t j = 0;
  for (std::size_t k = 0; k <= pc.bands.size(); ++k) {
    const std::size_t stop = k < pc.bands.size() ? pc.bands[k].first : pc.steps.size();
    std::vector<double> times;
    for (std::size_t i = j; i < stop; ++i) {
      const double a = pc.steps[i].t.lo(), b = pc.steps[i].t.hi();
      for (double f : {0.25, 0.5, 0.75, 1.0}) times.push_back(a + f * (b - a));
    }
    const Ref ref = reference(x0, y0, u, t_start, times);
    for (std::size_t i = j; i < stop; ++i) {
      const ode::Box<2> over = pc.xy(pc.steps[i].enclosure);
      const ode::Box<2> end = pc.xy(pc.steps[i].end);
      for (std::size_t f = 0; f < 4; ++f) {
        const auto& x = ref[4 * (i - j) + f].x;
        min_x = std::fmin(min_x, x[0]);
        EXPECT_TRUE(over[0].contains(x[0]) && over[1].contains(x[1]))
            << "step " << i << " at t = " << ref[4 * (i - j) + f].t << ": (" << x[0] << ", " << x[1]
            << ") outside " << ode::format_box<2>(over);
      }
      const auto& x = ref[4 * (i - j) + 3].x;
      EXPECT_TRUE((end[0] + Interval(-end_tol, end_tol)).contains(x[0]) &&
                  (end[1] + Interval(-end_tol, end_tol)).contains(x[1]))
          << "step " << i << " end: (" << x[0] << ", " << x[1] << ") vs "
          << ode::format_box<2>(end);
    }
    if (k == pc.bands.size()) break;
    // The band.
    const ovm::FlowPiece::Band& band = pc.bands[k];
    EXPECT_GT(stop, j);
    const std::array<double, 2> in = stop > j ? ref.back().x : u;
    const double t_in = stop > j ? ref.back().t : t_start;
    const double c = pc.xy(pc.steps[stop + band.count - 1].end)[0].mid();
    std::vector<double> dense;
    const double span = band.exit_time.hi() - t_in;
    for (int i = 1; i <= 20000; ++i) dense.push_back(t_in + 1.05 * span * i / 20000.0);
    const Ref coarse = reference(x0, y0, in, t_in, dense);
    std::size_t hit = coarse.size();
    for (std::size_t i = 0; i < coarse.size() && hit == coarse.size(); ++i) {
      const auto& x = coarse[i].x;
      if (x[0] >= c) {
        hit = i;
        break;
      }
      for (std::size_t s = stop; s < stop + band.count; ++s) {
        const ode::Box<2> over = pc.xy(pc.steps[s].enclosure);
        if (!over[0].contains(x[0])) continue;
        EXPECT_TRUE(over[1].contains(x[1]))
            << "band slab " << s - stop << " at t = " << coarse[i].t << ": (" << x[0] << ", "
            << x[1] << ") outside " << ode::format_box<2>(over);
      }
    }
    EXPECT_LT(hit, coarse.size()) << "the reference does not leave the band by its exit time";
    EXPECT_GT(hit, 0u);
    if (hit == 0 || hit == coarse.size()) return min_x;
    // Between the two samples around the crossing: fine samples, then linear interpolation.
    std::vector<double> fine;
    const double ta = coarse[hit - 1].t, tb = coarse[hit].t;
    for (int i = 1; i <= 1000; ++i) fine.push_back(ta + (tb - ta) * i / 1000.0);
    const Ref f = reference(x0, y0, coarse[hit - 1].x, ta, fine);
    std::size_t m = 0;
    while (f[m].x[0] < c) ++m;
    const auto& a = m == 0 ? coarse[hit - 1] : f[m - 1];
    const double w = (c - a.x[0]) / (f[m].x[0] - a.x[0]);
    const double t_c = a.t + w * (f[m].t - a.t), y_c = a.x[1] + w * (f[m].x[1] - a.x[1]);
    const ode::Box<2> exit = pc.xy(pc.steps[stop + band.count - 1].end);
    EXPECT_TRUE((band.exit_time + Interval(-end_tol, end_tol)).contains(t_c))
        << "band exit at t = " << t_c << " outside [" << band.exit_time.lo() << ", "
        << band.exit_time.hi() << "]";
    EXPECT_TRUE((exit[1] + Interval(-end_tol, end_tol)).contains(y_c))
        << "band exit y = " << y_c << " outside " << ode::format_box<2>(exit);
    u = {c, y_c};
    t_start = band.exit_time.lo();
    j = stop + band.count;
  }
  return min_x;
}

struct Start {
  double x0, y0, end_tol;
  ovm::FlowCoordinates coordinates;
};

TEST(Flow, ReferenceTrajectoryInsideEnclosuresAndMinGap) {
  // The default start, one entering the boundary region x < x_-/2, and a near collision in
  // both coordinates.
  for (const Start& s : {Start{1.0, -1.0, 1e-11, ovm::FlowCoordinates::xy},
                         Start{1.0, -3.0, 1e-11, ovm::FlowCoordinates::xy},
                         Start{0.1, -10.0, 1e-9, ovm::FlowCoordinates::xy},
                         Start{0.1, -10.0, 1e-9, ovm::FlowCoordinates::xU},
                         Start{0.01, -3.0, 1e-9, ovm::FlowCoordinates::xy},
                         Start{0.01, -3.0, 1e-9, ovm::FlowCoordinates::xU}}) {
    const auto p = point(s.x0, s.y0);
    ovm::FlowOptions o;
    o.coordinates = s.coordinates;
    const ovm::FlowEnclosure e = ovm::enclose_flow(p, o);
    ASSERT_TRUE(e.captured) << e.diagnostic;
    ASSERT_EQ(e.pieces.size(), 1u);
    const ovm::FlowPiece& pc = e.pieces.front();
    EXPECT_EQ(pc.coordinates, s.coordinates);
    const double ref_min = check_reference(pc, s.x0, s.y0, s.end_tol);
    const ovm::MinGap g = ovm::certify_min_gap(e, o);
    // The reference samples the trajectory: its minimum is above the proved lower bound and,
    // sampled near the minimiser, close to the attained upper bound.
    EXPECT_GE(ref_min + s.end_tol, g.value.lo()) << s.x0 << " " << s.y0;
    EXPECT_LT(g.value.width(), 1e-9);
    EXPECT_GT(g.value.lo(), 0.0);
    EXPECT_TRUE(g.t_range.contains(g.t_at));
    // The end of the enclosure lies in the proved capture set.
    const ode::Box<2> end = pc.xy(pc.steps.back().end);
    EXPECT_TRUE(pc.capture.contains(p, end[0], end[1]));
  }
}

// Each step's Taylor form (the basis of min_gap and of the entry velocity) contains the
// reference trajectory. Low order and a loose tolerance make the remainder term large, so a
// remainder with the wrong power of s cannot hide below the reference's error.
TEST(Flow, StepTaylorFormsContainTheReference) {
  ovm::FlowOptions o;
  o.ode.order = 4;
  o.ode.tol = 1e-7;
  const ovm::FlowEnclosure e = ovm::enclose_flow(point(1.0, -1.0), o);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  const ovm::FlowPiece& pc = e.pieces.front();
  const ovm::Params<double> pd = ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  const std::size_t steps = std::min<std::size_t>(pc.steps.size(), 40);
  std::vector<double> times;
  for (std::size_t j = 0; j < steps; ++j) {
    const double a = pc.steps[j].t.lo(), b = pc.steps[j].t.hi();
    for (double f : {0.3, 0.6, 0.9}) times.push_back(a + f * (b - a));
  }
  const auto ref = ode::odeint_reference<2>([&](const auto& u) { return ovm::B(pd, u[0], u[1]); },
                                            {1.0, -1.0}, 0.0, times);
  double largest_remainder = 0;
  for (std::size_t j = 0; j < steps; ++j) {
    const ovm::StepTaylorForm f = ovm::step_taylor_form(pc, j, o);
    for (int k = 0; k < 3; ++k) {
      const auto& r = ref[3 * j + k];
      const Interval s = Interval(r.t) - Interval(f.t0);
      const ode::Box<2> z = pc.xy(f.at(s));
      EXPECT_TRUE(z[0].contains(r.x[0]) && z[1].contains(r.x[1]))
          << "step " << j << " at t = " << r.t << ": (" << r.x[0] << ", " << r.x[1] << ") outside "
          << ode::format_box<2>(z);
      EXPECT_LE(f.lower(0, s), r.x[0]) << "step " << j;
      largest_remainder = std::fmax(largest_remainder, (f.r[0] * s).mag());
    }
  }
  EXPECT_GT(largest_remainder, 1e-9);  // the test is sensitive to the remainder term
}

TEST(Flow, MinGapAgreesWithADenseReference) {
  const auto p = point(1.0, -1.0);
  const ovm::FlowEnclosure e = ovm::enclose_flow(p);
  ASSERT_TRUE(e.captured);
  const ovm::MinGap g = ovm::certify_min_gap(e);
  const ovm::Params<double> pd = ovm::midpoint(p);
  std::vector<double> times;
  for (int i = 0; i <= 4000; ++i) times.push_back(g.t_range.lo() - 0.01 + 0.02 * i / 4000.0);
  const auto ref = ode::odeint_reference<2>([&](const auto& u) { return ovm::B(pd, u[0], u[1]); },
                                            {1.0, -1.0}, 0.0, times);
  double m = 1.0;
  for (const auto& r : ref) m = std::fmin(m, r.x[0]);
  EXPECT_GE(m, g.value.lo() - 1e-12);
  EXPECT_LE(m, g.value.hi() + 1e-12);
  // A claimed gap above the certified one is refused; one below it is proved.
  EXPECT_EQ(ovm::verdict_le(Interval(g.value.hi() + 1e-9), g.value), ovm::Verdict::refuted);
  EXPECT_EQ(ovm::verdict_le(Interval(g.value.lo() - 1e-9), g.value), ovm::Verdict::proved);
}

TEST(Flow, CaptureSetProofRefusesSetsThatAreNotInvariant) {
  const auto p = point(1.0, -1.0);
  const ovm::CaptureSet S = ovm::capture_set(p);
  ASSERT_TRUE(S.proved) << S.why;
  EXPECT_TRUE(ovm::verify_capture_set(p, S.kappa, S.xa, S.xb, S.level).proved);
  // A level above the sides' minimum of W: the sublevel set leaks through the side.
  const double side = ovm::lyapunov_W_min_over_y(p, S.kappa, Interval(S.xa)).hi();
  EXPECT_FALSE(ovm::verify_capture_set(p, S.kappa, S.xa, S.xb, side * 1.01).proved);
  // A cross term too strong: -dW/dt is indefinite at the equilibrium.
  EXPECT_FALSE(ovm::verify_capture_set(p, 2.0, S.xa, S.xb, S.level * 1e-3).proved);
  // A strip reaching to tiny x, where beta/x^2 makes the form indefinite.
  const Interval xi = ovm::x_inf(p);
  EXPECT_FALSE(ovm::verify_capture_set(p, S.kappa, 0.01, S.xb, 1e-3).proved);
  EXPECT_FALSE(ovm::verify_capture_set(p, S.kappa, xi.hi() + 0.1, S.xb, S.level).proved);
  // Along the flow W really decreases on the proved set: dW/dt = grad W . B < 0 at points.
  const ovm::Params<double> pd = ovm::midpoint(p);
  for (double x : {S.x_range.lo() + 0.01, xi.mid() + 0.3, S.x_range.hi() - 0.01}) {
    for (double y : {-0.5, 0.3}) {
      using J = ovm::Jet<double>;
      const auto b = ovm::B(pd, x, y);
      const double wx = ovm::lyapunov_W(pd, S.kappa, J::variable(x, 1), J(y))[1];
      const double wy = ovm::lyapunov_W(pd, S.kappa, J(x), J::variable(y, 1))[1];
      EXPECT_LT(wx * b[0] + wy * b[1], 0.0) << x << " " << y;
    }
  }
}

// The 256-bit reference (mpfr_flow_ref.hpp, alpha = beta = d = v0 = 1) from (x0, y0): its
// smallest x over samples of [0, t_end] (dense in the first 64th, where near-collision minima
// are), and its state at t_end.
struct RefRun {
  double min_x, x_end, y_end;
};
RefRun mpfr_run(double x0, double y0, double t_end) {
  std::vector<ref::Big> times;
  for (int i = 1; i <= 2000; ++i) times.push_back(ref::Big(t_end / 64 * i / 2000.0));
  for (int i = 1; i < 2000; ++i) {
    times.push_back(ref::Big(t_end / 64 + t_end * 63 / 64 * i / 2000.0));
  }
  times.push_back(ref::Big(t_end));
  const auto r = ref::flow_reference(ref::Big(x0), ref::Big(y0), ref::Big(0.0), times);
  RefRun out{x0, 0, 0};
  for (const auto& pt : r) out.min_x = std::fmin(out.min_x, pt.x.to_double());
  out.x_end = r.back().x.to_double();
  out.y_end = r.back().y.to_double();
  return out;
}

// The pieces on the edge of the box (p.x0, p.y0) where component `fixed` is at its lower (hi =
// false) or upper end cover that edge without a gap.
void expect_edge_covered(const ovm::FlowEnclosure& e, const ovm::Params<Interval>& p, int fixed,
                         bool hi) {
  const Interval side = fixed == 0 ? p.x0 : p.y0, along = fixed == 0 ? p.y0 : p.x0;
  std::vector<std::pair<double, double>> spans;
  for (const ovm::FlowPiece& pc : e.pieces) {
    const Interval f = fixed == 0 ? pc.p.x0 : pc.p.y0, a = fixed == 0 ? pc.p.y0 : pc.p.x0;
    if (f.is_point() && f.lo() == (hi ? side.hi() : side.lo())) spans.push_back({a.lo(), a.hi()});
  }
  std::sort(spans.begin(), spans.end());
  double reached = along.lo();
  for (const auto& [lo, up] : spans) {
    EXPECT_LE(lo, reached) << "a gap on the edge at " << reached;
    reached = std::fmax(reached, up);
  }
  EXPECT_EQ(reached, along.hi()) << "edge " << fixed << (hi ? " hi" : " lo");
}

// The corners of the box lie in pieces whose enclosures contain their reference trajectories
// (either cover, after min_gap's refinement). The centre lies in a piece of the whole cover; in the
// boundary cover it lies in none (the four edges are covered instead), and its 256-bit reference
// stays above the reported min_gap and lies in the capture set at the latest capture time.
void check_box(const ovm::Params<Interval>& p, ovm::BoxCover cover, double end_tol) {
  ovm::FlowOptions o;
  o.box_cover = cover;
  ovm::FlowEnclosure e = ovm::enclose_flow(p, o);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  EXPECT_EQ(e.boundary, cover == ovm::BoxCover::boundary);
  // refine_min_gap bisects pieces: what follows checks the cover it leaves.
  const ovm::MinGap g0 = ovm::certify_min_gap(e, o);
  const ovm::MinGap g = ovm::refine_min_gap(e, o);
  EXPECT_GE(g.value.lo(), g0.value.lo());
  EXPECT_LE(g.value.hi(), g0.value.hi());
  EXPECT_GT(g.bisections, 0);
  double t_cap = 0;
  for (const ovm::FlowPiece& pc : e.pieces) t_cap = std::fmax(t_cap, pc.capture_time);
  for (int i = 0; i < 5; ++i) {
    const double x0 = i == 4 ? p.x0.mid() : (i & 1 ? p.x0.hi() : p.x0.lo());
    const double y0 = i == 4 ? p.y0.mid() : (i & 2 ? p.y0.hi() : p.y0.lo());
    int covering = 0;
    for (const ovm::FlowPiece& pc : e.pieces) {
      if (!(pc.p.x0.contains(x0) && pc.p.y0.contains(y0))) continue;
      ++covering;
      EXPECT_GE(check_reference(pc, x0, y0, end_tol), g.value.lo());
    }
    const bool inside = i == 4 && e.boundary;
    EXPECT_EQ(covering == 0, inside) << x0 << " " << y0 << ": " << covering << " pieces";
    if (!inside) continue;
    const RefRun r = mpfr_run(x0, y0, t_cap);
    EXPECT_GE(r.min_x, g.value.lo()) << "centre below min_gap";
    EXPECT_TRUE(e.pieces.front().capture.contains(p, Interval(r.x_end), Interval(r.y_end)))
        << "centre at t = " << t_cap << ": (" << r.x_end << ", " << r.y_end << ")";
  }
  if (!e.boundary) return;
  for (int fixed : {0, 1}) {
    for (bool hi : {false, true}) expect_edge_covered(e, p, fixed, hi);
  }
}

TEST(Flow, BoxOfInitialDataContainsCornerAndCentreTrajectories) {
  auto p = point(1.0, -1.0);
  p.x0 = Interval(0.9, 1.0);
  p.y0 = Interval(-1.1, -1.0);
  EXPECT_TRUE(ovm::boundary_cover(p));  // the default for a box
  check_box(p, ovm::BoxCover::boundary, 0.0);
  check_box(p, ovm::BoxCover::whole, 0.0);
}

// A segment of initial data has no interior: it is covered by pieces of itself whatever the
// option says.
TEST(Flow, ASegmentOfInitialDataIsCoveredWhole) {
  auto p = point(1.0, -1.0);
  p.y0 = Interval(-1.5, -1.0);
  EXPECT_FALSE(ovm::boundary_cover(p));
  const ovm::FlowEnclosure e = ovm::enclose_flow(p);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  EXPECT_FALSE(e.boundary);
  expect_edge_covered(e, p, 0, false);
}

// Near collision the stiff phase is crossed by proved trapping bands (flow_band.hpp): few
// steps, and the same min_gap as the integrator alone.
TEST(Flow, NearCollisionCrossesAProvedTrappingBand) {
  const ovm::FlowEnclosure e = ovm::enclose_flow(point(0.01, -3.0));
  ASSERT_TRUE(e.captured) << e.diagnostic;
  const ovm::FlowPiece& pc = e.pieces.front();
  ASSERT_FALSE(pc.bands.empty());
  EXPECT_LT(pc.steps.size(), 2000u);  // about 10^5 without the band
  for (const auto& b : pc.bands) {
    for (std::size_t s = b.first; s < b.first + b.count; ++s) {
      EXPECT_TRUE(pc.in_band(s));
      EXPECT_GT(pc.steps[s].enclosure[1].lo(), 0.0);
      if (s + 1 < b.first + b.count) {
        EXPECT_EQ(pc.steps[s].end[0].hi(), pc.steps[s + 1].enclosure[0].lo());
      }
    }
    EXPECT_GT(pc.slack(b.first + b.count), 0.0);
    EXPECT_FALSE(pc.in_band(b.first + b.count));
  }
  // (0.1, -10): with and without bands (1211 steps), the enclosures of min_gap agree.
  ovm::FlowOptions plain;
  plain.bands = false;
  const ovm::FlowEnclosure with = ovm::enclose_flow(point(0.1, -10.0));
  const ovm::FlowEnclosure without = ovm::enclose_flow(point(0.1, -10.0), plain);
  ASSERT_TRUE(with.captured && without.captured);
  EXPECT_FALSE(with.pieces.front().bands.empty());
  EXPECT_TRUE(without.pieces.front().bands.empty());
  EXPECT_LT(with.pieces.front().steps.size(), without.pieces.front().steps.size() / 3);
  const ovm::MinGap g1 = ovm::certify_min_gap(with), g2 = ovm::certify_min_gap(without, plain);
  EXPECT_TRUE(g1.value.overlaps(g2.value)) << g1.value.lo() << " " << g2.value.lo();
  EXPECT_LT(g1.value.width(), 1e-9);
}

// The band is refused where its premises fail: y <= 0, an entry box far from the nullcline,
// a flow that is not stiff, or a band narrower than the inequality allows.
TEST(Flow, TrappingBandRefusesWhatItCannotProve) {
  const auto p = point(0.01, -3.0);
  const Interval x(0.01);
  const Interval n = ovm::y_nullcline(p, x);
  EXPECT_GT(n.lo(), 0.0);
  EXPECT_FALSE(ovm::trapping_band(p, {x, n * 1.001}).slabs.empty());
  EXPECT_TRUE(ovm::trapping_band(p, {x, -n}).slabs.empty());
  EXPECT_TRUE(ovm::trapping_band(p, {x, n * 2.0}).slabs.empty());
  EXPECT_TRUE(
      ovm::trapping_band(p, {Interval(1.0), ovm::y_nullcline(p, Interval(1.0))}).slabs.empty());
  ovm::BandOptions narrow;
  narrow.eps_max = 1e-9;  // below 4 |n'| / b at x = 0.01
  EXPECT_TRUE(ovm::trapping_band(p, {x, n * (1.0 + 1e-12)}, narrow).slabs.empty());
}

// A wide entry box (a box of initial data) lies in the band it is given at every one of its
// points: eps(x) runs linearly on the first slab, so the box's far end sees a narrower band
// than its near end (a review found entry boxes 0.31 from the nullcline where the band was
// 0.18 wide).
TEST(Flow, AWideEntryBoxLiesInItsBandAtEveryPoint) {
  const auto p = point(0.01, -3.0);
  int banded = 0;
  for (double width : {1e-6, 1e-5, 5e-5, 1e-4, 1.5e-4}) {
    for (double spread : {1e-3, 0.05, 0.15, 0.25}) {
      const Interval X(0.0096, 0.0096 + width);
      const Interval Y = ovm::y_nullcline(p, X) * (1.0 + Interval(-spread, spread));
      const ovm::TrappingBand band = ovm::trapping_band(p, {X, Y});
      if (band.slabs.empty()) continue;
      ++banded;
      const ovm::BandSlab& s = band.slabs.front();
      for (int i = 0; i <= 8; ++i) {
        const Interval x(X.lo() + (X.hi() - X.lo()) * i / 8.0);
        const Interval along = (x - s.x.lo()) / (Interval(s.x.hi()) - s.x.lo());
        const double eps_x = (band.eps_entry + (Interval(s.eps) - band.eps_entry) * along).lo();
        const Interval n = ovm::y_nullcline(p, x);
        for (double y : {Y.lo(), Y.hi()}) {
          EXPECT_LE((Interval(y) / n - 1.0).mag(), eps_x)
              << "width " << width << " spread " << spread << " x " << x.lo() << " y " << y;
        }
      }
    }
  }
  EXPECT_GT(banded, 4);
}

// A box of near-collision starts: every corner and the centre stay in the enclosures (or, in
// the boundary cover, the centre above min_gap and in the capture set), bands included.
TEST(Flow, NearCollisionBoxContainsCornerAndCentreTrajectories) {
  auto p = point(0.05, -5.0);
  p.x0 = Interval(0.05, 0.0505);
  p.y0 = Interval(-5.0, -4.95);
  const ovm::FlowEnclosure e = ovm::enclose_flow(p);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  bool banded = false;
  for (const ovm::FlowPiece& pc : e.pieces) banded = banded || !pc.bands.empty();
  EXPECT_TRUE(banded);
  check_box(p, ovm::BoxCover::boundary, 1e-9);
  check_box(p, ovm::BoxCover::whole, 1e-9);
}

// The hard box of issue 8 (scenarios/box-near-collision.json: gap in [0.05, 0.2], closing
// speed in [1, 5]) proves through its boundary, every claim with it; its corner and centre
// trajectories (256-bit references) stay above the reported min_gap and lie in the reported
// capture set at the reported capture time; min_gap.hi is attained (a claimed gap above the
// smallest corner minimum is refuted).
TEST(Flow, HardBoxProvesThroughItsBoundary) {
  const ovm::Scenario s =
      ovm::load_scenario(fs::path(OVM_SOURCE_DIR) / "scenarios" / "box-near-collision.json");
  const ovm::Certificate c = ovm::certify_flow(s);
  EXPECT_EQ(c.verdict(), ovm::Verdict::proved);
  for (const auto& cl : c.claims) EXPECT_EQ(cl.verdict, ovm::Verdict::proved) << cl.id;
  const nlohmann::json& d = c.claims.front().details;
  EXPECT_EQ(d["cover"], "boundary");
  EXPECT_LT(d["pieces"].get<int>(), 1024);
  EXPECT_NE(c.claims.front().statement.find("Jordan curve"), std::string::npos);
  EXPECT_NE(c.claims.front().statement.find(std::to_string(d["pieces"].get<int>()) + " pieces"),
            std::string::npos);
  const ovm::Params<Interval> p = s.enclosure();
  const Interval gap = c.constant("min_gap")->value;
  const double t_cap = c.constant("capture_time")->value.hi();
  const nlohmann::json& set = c.extra["capture_set"];
  const ovm::CaptureSet S =
      ovm::verify_capture_set(p, set["kappa"], set["xa"], set["xb"], set["level"]);
  ASSERT_TRUE(S.proved) << S.why;
  double smallest = 1;
  for (const auto& [x0, y0] : std::vector<std::pair<double, double>>{
           {0.05, -5.0}, {0.2, -5.0}, {0.05, -1.0}, {0.2, -1.0}, {0.125, -3.0}}) {
    const RefRun r = mpfr_run(x0, y0, t_cap);
    smallest = std::fmin(smallest, r.min_x);
    EXPECT_GE(r.min_x, gap.lo()) << x0 << " " << y0;
    EXPECT_TRUE(S.contains(p, Interval(r.x_end), Interval(r.y_end)))
        << x0 << " " << y0 << " at t = " << t_cap << ": (" << r.x_end << ", " << r.y_end << ")";
  }
  EXPECT_EQ(ovm::verdict_le(Interval(smallest + 1e-6), gap), ovm::Verdict::refuted)
      << "min_gap " << gap.lo() << " " << gap.hi() << ", corner minimum " << smallest;
  EXPECT_EQ(ovm::verdict_le(Interval(gap.lo() - 1e-9), gap), ovm::Verdict::proved);
}

// --max-seconds is one deadline for the whole run: min_gap's refinements share the enclosure's
// and stop once it has passed, keeping a wider, still sound min_gap (a review found every
// bisection given a fresh budget: the hard box in (x, U) ran over 250 s under 200).
TEST(Flow, MinGapRefinementStopsAtTheRunsDeadline) {
  using std::chrono::steady_clock;
  auto p = point(1.0, -1.0);
  p.x0 = Interval(0.9, 1.0);
  p.y0 = Interval(-1.1, -1.0);
  ovm::FlowOptions o;
  o.max_seconds = 100;
  const auto before = steady_clock::now();
  ovm::FlowEnclosure e = ovm::enclose_flow(p, o);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  EXPECT_GE(e.deadline, before + std::chrono::seconds(100));
  EXPECT_LE(e.deadline, steady_clock::now() + std::chrono::seconds(100));
  ovm::FlowEnclosure spent = e;
  spent.deadline = steady_clock::now();
  const ovm::MinGap cut = ovm::refine_min_gap(spent, o);
  EXPECT_EQ(cut.bisections, 0);
  EXPECT_TRUE(cut.out_of_time);
  EXPECT_FALSE(cut.point_run);  // the point runs are skipped too
  EXPECT_EQ(spent.pieces.size(), e.pieces.size());
  const ovm::MinGap full = ovm::refine_min_gap(e, o);
  EXPECT_GT(full.bisections, 0);
  EXPECT_FALSE(full.out_of_time);
  EXPECT_LE(cut.value.lo(), full.value.lo());
  EXPECT_GE(cut.value.hi(), full.value.hi());
}

// The whole run returns within the budget on a box that needs far longer (in (x, U) the hard
// box's enclosure alone takes more than 20 s; the refinement's share of the deadline is
// checked deterministically above).
TEST(Flow, MaxSecondsBoundsTheWholeRun) {
  const ovm::Scenario s =
      ovm::load_scenario(fs::path(OVM_SOURCE_DIR) / "scenarios" / "box-near-collision.json");
  ovm::FlowOptions o;
  o.coordinates = ovm::FlowCoordinates::xU;
  o.max_seconds = 6;
  const auto before = std::chrono::steady_clock::now();
  const ovm::Certificate c = ovm::certify_flow(s, o);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
  EXPECT_LT(took, 3 * o.max_seconds + 2) << c.claims.front().statement;
  EXPECT_NE(c.verdict(), ovm::Verdict::refuted);
}

// min_gap's upper end is attained by a point of the decimal box of initial data: the ends of
// the enclosure of 0.05 lie outside [0.05, 0.0505], so the corner runs start one ulp inward.
TEST(Flow, MinGapIsAttainedInsideTheDecimalBox) {
  const Interval x0 =
      Interval::hull(Interval::from_decimal("0.05"), Interval::from_decimal("0.0505"));
  const Interval y0 = Interval::hull(Interval::from_decimal("-5"), Interval::from_decimal("-4.95"));
  ASSERT_LT(x0.lo(), Interval::from_decimal("0.05").hi());  // 0.05 is not a double
  auto p = point(0.05, -5.0);
  p.x0 = x0;
  p.y0 = y0;
  const ovm::FlowEnclosure e = ovm::enclose_flow(p);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  const ovm::MinGap g = ovm::certify_min_gap(e);
  ASSERT_TRUE(g.point_run);
  EXPECT_TRUE(g.point[0].is_point() && g.point[1].is_point());
  // Inside the decimals: x0 >= 0.05 (the enclosure's upper end is the first double above),
  // x0 <= 0.0505, y0 in [-5, -4.95].
  EXPECT_GE(g.point[0].lo(), Interval::from_decimal("0.05").hi());
  EXPECT_LE(g.point[0].hi(), Interval::from_decimal("0.0505").lo());
  EXPECT_GE(g.point[1].lo(), -5.0);
  EXPECT_LE(g.point[1].hi(), Interval::from_decimal("-4.95").lo());
}

// A claim's statement cites only the claims it declares it uses (the claim graph shows every
// citation, and a citation of a claim that uses it would be a hidden cycle): L:collision and
// L:bottombox cited T:absorbing, which uses both.
TEST(Flow, StatementsCiteOnlyDeclaredUses) {
  const auto decls = ovm::flow_claim_decls();
  const auto id_char = [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '/' || ch == ':' ||
           ch == '-';
  };
  ovm::Scenario box = ovm::default_scenario();
  box.x0 = {"0.9", "1"};
  box.y0 = {"-1.1", "-1"};
  for (const ovm::Scenario& s : {ovm::default_scenario(), box}) {
    const ovm::Certificate c = ovm::certify_flow(s);
    for (const auto& cl : c.claims) {
      const auto self =
          std::find_if(decls.begin(), decls.end(), [&](const auto& d) { return d.id == cl.id; });
      ASSERT_NE(self, decls.end()) << cl.id;
      for (const auto& d : decls) {
        if (d.id == cl.id) continue;
        bool cited = false;
        for (std::size_t at = cl.statement.find(d.id); at != std::string::npos;
             at = cl.statement.find(d.id, at + 1)) {
          const std::size_t end = at + d.id.size();
          cited = cited || end == cl.statement.size() || !id_char(cl.statement[end]);
        }
        const bool declared =
            std::find(self->uses.begin(), self->uses.end(), d.id) != self->uses.end();
        EXPECT_TRUE(!cited || declared) << cl.id << " cites " << d.id << ": " << cl.statement;
      }
    }
  }
}

// Where the parameter box is split into several roots, each has its own capture set, proved
// for its own parameters: the statement says so, and flow.json lists each set with its box
// (a review found the first root's S printed as the scenario's).
TEST(Flow, SeveralParameterBoxesHaveTheirOwnCaptureSets) {
  ovm::Scenario s = ovm::default_scenario();
  s.alpha = {"1", "1.05"};
  const ovm::Certificate c = ovm::certify_flow(s);
  const ovm::Claim& cl = c.claims.front();
  ASSERT_EQ(cl.id, "T:absorbing");
  ASSERT_GT(cl.details["parameter_boxes"].get<int>(), 1) << cl.statement;
  EXPECT_EQ(cl.verdict, ovm::Verdict::proved) << cl.statement;
  EXPECT_EQ(cl.statement.find("the capture set S = {"), std::string::npos) << cl.statement;
  EXPECT_NE(cl.statement.find("S_k"), std::string::npos) << cl.statement;
  EXPECT_FALSE(c.extra.contains("capture_set"));
  const nlohmann::json& sets = c.extra["capture_sets"];
  ASSERT_GT(sets.size(), 1u);
  EXPECT_LE(sets.size(), cl.details["parameter_boxes"].get<std::size_t>());
  const ovm::Params<Interval> whole = s.enclosure();
  Interval covered;
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const nlohmann::json& set = sets[k];
    ovm::Params<Interval> q = whole;
    const auto box = [&](const char* key) {
      return Interval(set["parameters"][key][0].get<double>(),
                      set["parameters"][key][1].get<double>());
    };
    q.alpha = box("alpha");
    q.beta = box("beta");
    q.d = box("d");
    q.v0 = box("v0");
    EXPECT_TRUE(whole.alpha.contains(q.alpha.lo()) && whole.alpha.contains(q.alpha.hi()));
    covered = k == 0 ? q.alpha : Interval::hull(covered, q.alpha);
    const ovm::CaptureSet S =
        ovm::verify_capture_set(q, set["kappa"], set["xa"], set["xb"], set["level"]);
    EXPECT_TRUE(S.proved) << k << ": " << S.why;
  }
  EXPECT_EQ(covered.lo(), whole.alpha.lo());
  EXPECT_EQ(covered.hi(), whole.alpha.hi());
}

TEST(Flow, CertificateProvesTheDefaultScenario) {
  const ovm::Certificate c = ovm::certify_flow(ovm::default_scenario());
  EXPECT_EQ(c.verdict(), ovm::Verdict::proved);
  for (const char* id : {"T:absorbing", "P:decreasing", "L:collision", "L:upperinvariant",
                         "L:upperdriftright", "L:bottombox", "L:yinc", "L:collision_avoid"}) {
    bool found = false;
    for (const auto& cl : c.claims) found = found || cl.id == id;
    EXPECT_TRUE(found) << id;
  }
  ASSERT_NE(c.constant("min_gap"), nullptr);
  ASSERT_NE(c.constant("pathwise_floor"), nullptr);
  EXPECT_LE(c.constant("pathwise_floor")->value.hi(), c.constant("min_gap")->value.lo());
}

TEST(Flow, BoundaryRegionLemmaIsQuantifiedWhereTheTrajectoryEntersIt) {
  ovm::Scenario s = ovm::default_scenario();
  s.y0 = {"-3", "-3"};
  const ovm::Certificate c = ovm::certify_flow(s);
  const ovm::Constant* bound = c.constant("collision_avoid_bound");
  const ovm::Constant* gap = c.constant("min_gap");
  ASSERT_NE(bound, nullptr);
  ASSERT_NE(gap, nullptr);
  EXPECT_GT(bound->value.lo(), 0.0);
  EXPECT_LT(bound->value.hi(), gap->value.lo());  // the paper's bound holds, loosely
  EXPECT_LT(gap->value.lo(), 0.5);                // it does enter x < x_-/2 = 0.5
}

// --------------------------------------------------------------------- the executable
class FlowCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-flow-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string exe() const { return (fs::path(OVM_BINARY_DIR) / "certify-flow").string(); }
  std::string scenario(const nlohmann::json& j) const {
    const fs::path f = dir_ / "s.json";
    std::ofstream(f) << j.dump();
    return f.string();
  }
  fs::path dir_;
};

TEST_F(FlowCli, BadOptionsAndBoxesExitTwoWithNothingWritten) {
  const nlohmann::json ok = {{"name", "t"}, {"alpha", "1"}, {"beta", "1"}, {"d", "1"},
                             {"v0", "1"},   {"x0", "1"},    {"y0", "-1"}};
  const std::string good = scenario(ok);
  const fs::path out = dir_ / "out";
  for (const std::string& args : {std::string("--coordinates polar"), std::string("--t-max -1"),
                                  std::string("--max-pieces 0"), std::string("--order 99"),
                                  std::string("--tol 0"), std::string("--max-seconds 0"),
                                  std::string("--bands maybe"), std::string("--box-cover edges")}) {
    const auto r =
        testing_support::run(exe() + " --scenario " + good + " --out " + out.string() + " " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"x0", {"-0.1", "1"}}, {"x0", {"1", "0.5"}}, {"y0", {"-1", "x"}}, {"x0", {"0", "1"}}}) {
    nlohmann::json j = ok;
    j[key] = value;
    const auto r =
        testing_support::run(exe() + " --scenario " + scenario(j) + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << j.dump() << "\n" << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << j.dump();
  }
}

TEST_F(FlowCli, WritesTheCertificateAndItsFigureData) {
  const fs::path out = dir_ / "out";
  const auto r = testing_support::run(exe() + " --scenario " + OVM_SOURCE_DIR +
                                      "/scenarios/default.json --out " + out.string() + " -q");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* f : {"flow.json", "flow.md", "flow.gp", "flow-enclosures.dat"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(out / "flow.json"));
  EXPECT_EQ(j["verdict"], "proved");
  EXPECT_FALSE(j["extra"].contains("figure"));
}

}  // namespace

namespace {

// A valid input that cannot be decided in the budget ends inconclusive with its reason.
TEST(Flow, SpentTimeBudgetIsInconclusiveWithAReason) {
  ovm::Scenario s = ovm::default_scenario();
  s.x0 = {"0.01", "0.01"};
  s.y0 = {"-3", "-3"};
  ovm::FlowOptions o;
  o.max_seconds = 0.05;
  o.bands = false;  // the integrator alone needs about 10^5 steps there
  const ovm::Certificate c = ovm::certify_flow(s, o);
  EXPECT_EQ(c.verdict(), ovm::Verdict::inconclusive);
  EXPECT_EQ(c.claims.front().verdict, ovm::Verdict::inconclusive);
  EXPECT_NE(c.claims.front().statement.find("time budget"), std::string::npos)
      << c.claims.front().statement;
  // Nothing of a capture that did not happen is stated.
  EXPECT_EQ(c.claims.front().statement.find("enters the capture set"), std::string::npos)
      << c.claims.front().statement;
}

}  // namespace
