// E:digammaclaim: the branch and bound encloses sup digamma over the danger region.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "ovm/model/barrier_model.hpp"
#include "ovm/provers/prover.hpp"
#include "ovm/provers/region.hpp"

namespace {

// One branch and bound for the tests below (it takes about a second).
const ovm::Region2dMaximum& default_max() {
  static const ovm::Region2dMaximum m =
      ovm::certify_digamma_max(ovm::default_scenario().enclosure(), 20000);
  return m;
}

TEST(Region, DefaultScenarioDigammaIsNegativeAndTheSupIsEnclosed) {
  const auto pi = ovm::default_scenario().enclosure();
  const ovm::Region2dMaximum& m = default_max();
  EXPECT_LT(m.value.hi(), 0.0) << ovm::fmt_interval(m.value);
  // Floating-point samples of digamma over the region never exceed the proved bound.
  const auto p = ovm::midpoint(pi);
  const auto b = ovm::barrier_constants(p);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double best = -1e300;
  for (int i = 0; i < 200000; ++i) {
    const double y = -b.ybar + 2 * b.ybar * u(rng);
    const double x_hi = ovm::phi(p, b, y);
    const double x = b.phi_lower / 2 + (x_hi - b.phi_lower / 2) * u(rng);
    const double g = ovm::digamma(p, b, x, y);
    EXPECT_LE(g, m.value.hi() + 1e-12) << "x = " << x << ", y = " << y;
    best = std::max(best, g);
  }
  EXPECT_LE(best, m.value.hi());
  // The lower end is the value at a point of the region.
  const double at = ovm::digamma(p, b, m.argmax_x, m.argmax_y);
  EXPECT_NEAR(at, m.value.lo(), 1e-12);
  EXPECT_LE(m.argmax_x, ovm::phi(p, b, m.argmax_y));
  EXPECT_GE(m.argmax_x, b.phi_lower / 2);
}

// The bound without search (structural_digamma_max) against the search and against digamma
// sampled in double over the region, at random parameters of issue 9's box: never below either
// (a wrong sign or factor in one of its three margins would put it below the sup), within 15%
// of the search's sup, and below 0 for the whole box at once.
TEST(Region, StructuralBoundHoldsAtEveryPointAndForTheWholeBox) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo[6] = {0.5, 0.5, 0.5, 0.5, 0.5, -2}, hi[6] = {2, 2, 2, 1.5, 2, 0};
  for (int k = 0; k < 12; ++k) {
    double v[6];
    for (int i = 0; i < 6; ++i) v[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
    const auto pi = ovm::make_params(ovm::Interval(v[0]), ovm::Interval(v[1]), ovm::Interval(v[2]),
                                     ovm::Interval(v[3]), ovm::Interval(v[4]), ovm::Interval(v[5]));
    const ovm::Region2dMaximum s = ovm::structural_digamma_max(pi);
    const ovm::Region2dMaximum m = ovm::certify_digamma_max(pi, 3000, 1);
    EXPECT_LT(s.value.hi(), 0.0);
    EXPECT_GE(s.value.hi(), m.value.lo()) << k;
    EXPECT_LE(s.value.hi(), 0.85 * m.value.hi()) << k;
    const auto p = ovm::midpoint(pi);
    const auto b = ovm::barrier_constants(p);
    for (int i = 0; i < 20000; ++i) {
      const double y = -b.ybar + 2 * b.ybar * u(rng);
      const double x = b.phi_lower / 2 + (ovm::phi(p, b, y) - b.phi_lower / 2) * u(rng);
      EXPECT_LE(ovm::digamma(p, b, x, y), s.value.hi()) << "x = " << x << ", y = " << y;
    }
  }
  const auto box =
      ovm::make_params(ovm::Interval(0.5, 2), ovm::Interval(0.5, 2), ovm::Interval(0.5, 2),
                       ovm::Interval(0.5, 1.5), ovm::Interval(0.5, 2), ovm::Interval(-2, 0));
  EXPECT_LT(ovm::structural_digamma_max(box).value.hi(), 0.0);
}

// structural_digamma_max's three margins, each checked on its own part of the danger region
// (the whole bound hides a wrong one behind the least of the three), at the midpoints of
// random small boxes (1/1000 of each side) in issue 9's box. min_minus_digamma samples
// -digamma on the part y_lo <= y <= y_hi on a grid of ny x nx points, all in the region
// (y = y_hi and x = phi(y) included), so it is >= the true min there; a margin above it is
// false.
ovm::Params<ovm::Interval> random_box(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo[6] = {0.5, 0.5, 0.5, 0.5, 0.5, -2}, hi[6] = {2, 2, 2, 1.5, 2, 0};
  ovm::Interval v[6];
  for (int i = 0; i < 6; ++i) {
    const double c = lo[i] + (hi[i] - lo[i]) * u(rng), w = 5e-4 * (hi[i] - lo[i]);
    v[i] = ovm::Interval(c - w, c + w);
  }
  return ovm::make_params(v[0], v[1], v[2], v[3], v[4], v[5]);
}
double min_minus_digamma(const ovm::Params<double>& p, const ovm::BarrierConstants<double>& b,
                         double y_lo, double y_hi, int ny, int nx) {
  double out = 1e300;
  for (int i = 0; i <= ny; ++i) {
    const double y = y_lo + (y_hi - y_lo) * (static_cast<double>(i) / ny);
    const double x_hi = ovm::phi(p, b, y);
    for (int j = 0; j <= nx; ++j) {
      const double x = j == nx ? x_hi : b.phi_lower / 2 + (x_hi - b.phi_lower / 2) * j / nx;
      out = std::min(out, -ovm::digamma(p, b, x, y));
    }
  }
  return out;
}
// min over t in [0, 1] of rho(t) (1 - t) + t, sampled (about 0.72, at t near 0.61).
double least_rho_step() {
  double out = 1e300;
  for (int i = 0; i <= 1 << 16; ++i) {
    const double t = i / 65536.0;
    out = std::min(out, ovm::rho(t) * (1 - t) + t);
  }
  return out;
}

// Each margin at most the sampled min of -digamma on its part (sound), and within a factor
// derived for it at a point: left >= min/2, as the min is at most -digamma(phi_dagger(0), 0)
// = alpha (v0 - V(phi_dagger(0)/d))/(alpha + beta/phi_dagger(0)^2) < 2 left; transition >=
// (c - 2^-10) min with c = min_t rho(t) (1 - t) + t, as K >= varpi (phi_varpi >= phi_lower/2)
// and the min is at most -digamma = varpi at y = varpi; flat = varpi, attained at y = varpi.
// The margins of the box, which hold for each of its points, are checked against the midpoint.
TEST(Region, StructuralMarginsBoundMinusDigammaOnTheirParts) {
  std::mt19937_64 rng(5);
  const double c = least_rho_step();
  for (int k = 0; k < 12; ++k) {
    const auto box = random_box(rng);
    const auto p = ovm::midpoint(box);
    const auto b = ovm::barrier_constants(p);
    const double left = min_minus_digamma(p, b, -b.ybar, 0.0, 2000, 100);
    const double transition = min_minus_digamma(p, b, 0.0, b.varpi, 2000, 100);
    const double flat = min_minus_digamma(p, b, b.varpi, b.ybar, 200, 20);
    const ovm::StructuralMargins at = ovm::structural_margins(
        ovm::make_params(ovm::Interval(p.alpha), ovm::Interval(p.beta), ovm::Interval(p.d),
                         ovm::Interval(p.v0), ovm::Interval(p.x0), ovm::Interval(p.y0)));
    for (const ovm::StructuralMargins& s : {ovm::structural_margins(box), at}) {
      EXPECT_LE(s.left, left * (1 + 1e-12)) << k;
      EXPECT_LE(s.transition, transition * (1 + 1e-12)) << k;
      EXPECT_LE(s.flat, flat * (1 + 1e-12)) << k;
    }
    EXPECT_GE(at.left, left / 2 * (1 - 1e-12)) << k;
    EXPECT_GE(at.transition, (c - 0x1p-10) * transition * (1 - 1e-9)) << k;
    EXPECT_GE(at.flat, flat * (1 - 1e-12)) << k;
  }
}

// The inequality that the transition margin is the least of, at every point of the strip:
// -digamma(x, varpi t) >= K rho(t) (1 - t) + varpi t for phi_lower/2 <= x <= phi(varpi t).
TEST(Region, StructuralTransitionBoundHoldsAtEveryPointOfTheStrip) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 12; ++k) {
    const auto pi = random_box(rng);
    const double K = ovm::structural_margins(pi).K.lo();
    const auto p = ovm::midpoint(pi);
    const auto b = ovm::barrier_constants(p);
    double least = 1e300, x_at = 0, t_at = 0;  // the least ratio of -digamma to the bound
    for (int i = 0; i < 20000; ++i) {
      const double t = i < 1000 ? u(rng) / 100 : u(rng);  // and near t = 0, where rho = 1
      const double y = b.varpi * t;
      // x at either end of the section for one sample in four each, else inside it.
      const double s = i % 4 == 0 ? 0.0 : i % 4 == 1 ? 1.0 : u(rng);
      const double x = i % 4 == 1 ? ovm::phi(p, b, y)
                                  : b.phi_lower / 2 + (ovm::phi(p, b, y) - b.phi_lower / 2) * s;
      const double ratio = -ovm::digamma(p, b, x, y) / (K * ovm::rho(t) * (1 - t) + b.varpi * t);
      if (ratio < least) std::tie(least, x_at, t_at) = std::tuple(ratio, x, t);
    }
    EXPECT_GE(least, 1 - 1e-12) << k << ": x = " << x_at << ", t = " << t_at;
  }
}

// The transition margin is the least of that bound over t: at most its sampled min, and at
// least that less varpi/1024 (on a piece, K rho (1 - t) is taken at the upper end, one of the
// samples, and varpi t at the lower); t_at, the piece where it is least.
TEST(Region, StructuralTransitionMarginIsTheLeastOfItsBound) {
  std::mt19937_64 rng(9);
  for (int k = 0; k < 12; ++k) {
    const auto pi = random_box(rng);
    const ovm::StructuralMargins s = ovm::structural_margins(pi);
    const double K = s.K.lo(), varpi = ovm::barrier_constants(pi).varpi.lo();
    double least = 1e300;
    for (int i = 0; i <= 1 << 20; ++i) {
      const double t = i / 1048576.0;
      least = std::min(least, K * ovm::rho(t) * (1 - t) + varpi * t);
    }
    EXPECT_LE(s.transition, least * (1 + 1e-13)) << k;
    EXPECT_GE(s.transition, least - varpi / 1024 * (1 + 1e-9)) << k;
    const double t_hi = s.t_at + 0x1p-10;
    EXPECT_NEAR(K * ovm::rho(t_hi) * (1 - t_hi) + varpi * s.t_at, s.transition, 1e-12 * K) << k;
  }
}

TEST(Region, FalseBoundsAreNotProved) {
  const ovm::Region2dMaximum& m = default_max();
  // digamma at a point of the region is a lower bound of the sup: a bound below it is false.
  const auto p = ovm::midpoint(ovm::default_scenario().enclosure());
  const auto b = ovm::barrier_constants(p);
  const double at = ovm::digamma(p, b, m.argmax_x, m.argmax_y);
  EXPECT_EQ(ovm::verdict_le(m.value, ovm::Interval(-0.0047)), ovm::Verdict::refuted);
  EXPECT_NE(ovm::verdict_le(m.value, ovm::Interval(at - 1e-9)), ovm::Verdict::proved);
}

TEST(Region, CertificateHasTheClaimAndTheConstant) {
  const ovm::Certificate c = ovm::certify_region(ovm::default_scenario());
  ASSERT_EQ(c.claims.size(), 1u);
  EXPECT_EQ(c.claims[0].id, "E:digammaclaim");
  EXPECT_EQ(c.claims[0].verdict, ovm::Verdict::proved);
  ASSERT_NE(c.constant("digamma_max"), nullptr);
}

}  // namespace
