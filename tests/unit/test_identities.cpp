// Item 13 of issue 11: the identities behind P and phi_dagger are checked on a whole cover of
// their domain, and a cover refuses to accept a residual that is not identically zero.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/certificates/identities.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"

namespace {

ovm::Params<ovm::Interval> default_params() {
  return ovm::default_scenario().enclosure();
}

// d/dx P_formula(p) - P'(q): zero when p == q.
auto potential_residual(const ovm::Params<ovm::Interval>& p, const ovm::Params<ovm::Interval>& q) {
  return [p, q](const ovm::Interval& X) {
    using J = ovm::Jet<ovm::Interval>;
    const J P3 = ovm::potential(p, J::variable(X, 3));
    const J Q2 = ovm::potential_prime(q, J::variable(X, 2));
    return ovm::ResidualDerivs{P3[1] - Q2[0], 2.0 * P3[2] - Q2[1], 6.0 * P3[3] - 2.0 * Q2[2]};
  };
}

}  // namespace

TEST(Identities, TheCoverAcceptsTheTrueIdentityOfP) {
  const auto p = default_params();
  const ovm::CoverResult r = ovm::cover_residual(potential_residual(p, p), 0.0, 4.0, 1e-6);
  EXPECT_TRUE(r.complete);
  EXPECT_GT(r.boxes, 1);
  EXPECT_LE(r.worst, 1e-6);
}

TEST(Identities, TheCoverRefusesAWrongFormula) {
  const auto p = default_params();
  auto q = p;
  q.v0 = q.v0 + ovm::Interval(1e-4);  // P' off by alpha 1e-4 everywhere
  const ovm::CoverResult r = ovm::cover_residual(potential_residual(p, q), 0.0, 4.0, 1e-6);
  EXPECT_FALSE(r.complete);
  EXPECT_LT(r.undecided_lo, r.undecided_hi);
  // A residual wrong only on a small part of the domain is caught there too.
  auto bump = [](const ovm::Interval& X) {
    using J = ovm::Jet<ovm::Interval>;
    const J x = J::variable(X, 2);
    const J g = ovm::exp(-1.0 * ovm::sqr(x - 3.0) * 1e4) * 1e-3;  // 1e-3 near x = 3 only
    return ovm::ResidualDerivs{g[0], g[1], 2.0 * g[2]};
  };
  const ovm::CoverResult rb = ovm::cover_residual(bump, 0.0, 4.0, 1e-6);
  EXPECT_FALSE(rb.complete);
  // g > 1e-6 only where |x - 3| < sqrt(log(1000)/1e4) < 0.027, so the box meets that set.
  EXPECT_LE(rb.undecided_lo, 3.027);
  EXPECT_GE(rb.undecided_hi, 2.973);
}

TEST(Identities, ClaimsOfTheDefaultScenarioAreProved) {
  const auto p = default_params();
  const ovm::Claim dp = ovm::claim_potential_derivative(p, 3.7);
  EXPECT_EQ(dp.verdict, ovm::Verdict::proved) << dp.details.dump();
  const ovm::Claim bc = ovm::claim_barrier_closed_form(p);
  EXPECT_EQ(bc.verdict, ovm::Verdict::proved) << bc.details.dump();
  EXPECT_EQ(ovm::claim_potential_derivative(p, std::numeric_limits<double>::infinity()).verdict,
            ovm::Verdict::inconclusive);
}

// The 2-D covers: E:energyLevel and the structural identity on (0, xbar] x [-ybar, ybar],
// E:barrierderivatives on the transition; each refuses a formula that is wrong somewhere.
namespace {
using J2 = ovm::Jet2<ovm::Interval>;
using CJ = ovm::CoverJet2;  // the covers' jets
}  // namespace

TEST(Identities, BivariateJetsGiveMixedDerivatives) {
  // f = x^2 y^3 at (2, -1): f_xy = 6 x y^2 = 12, f_xxyy = 12 y = -12, so c[2][2] = -12/4.
  const J2 x = ovm::jet2_x(ovm::Interval(2.0), 3, 3), y = ovm::jet2_y(ovm::Interval(-1.0), 3, 3);
  const J2 f = ovm::sqr(x) * y * y * y;
  EXPECT_TRUE(f[1][1].contains(12.0));
  EXPECT_TRUE(f[2][2].contains(-3.0));
  EXPECT_TRUE(f[0][3].contains(4.0));  // x^2 = 4, y^3 coefficient 1
  const J2 fx = ovm::d_dx(f, 2, 3);    // 2 x y^3
  EXPECT_TRUE(fx[0][0].contains(-4.0));
  const J2 fy = ovm::d_dy(f, 3, 2);  // 3 x^2 y^2
  EXPECT_TRUE(fy[0][0].contains(12.0));
  EXPECT_TRUE(fy[1][1].contains(-24.0));  // d_x d_y (3 x^2 y^2) = 12 x y
}

TEST(Identities, EnergyLevelAndStructuralIdentityAreProvedOnTheDefault) {
  const auto p = default_params();
  const ovm::Claim e = ovm::claim_energy_level(p, 3.7, 2.0);
  EXPECT_EQ(e.verdict, ovm::Verdict::proved) << e.details.dump();
  const ovm::Claim s = ovm::claim_structural_identity(p, 3.7, 2.0);
  EXPECT_EQ(s.verdict, ovm::Verdict::proved) << s.details.dump();
  EXPECT_EQ(ovm::claim_energy_level(p, std::numeric_limits<double>::infinity(), 2.0).verdict,
            ovm::Verdict::inconclusive);
}

TEST(Identities, TheTwoDimensionalCoversRefuseWrongFormulas) {
  const auto p = default_params();
  const ovm::Interval X(0.01, 3.7), Y(-2.0, 2.0);
  const auto right = [&](const CJ& x, const CJ& y) { return ovm::dH_dt(p, x, y); };
  EXPECT_TRUE(ovm::energy_level_cover(p, X, Y, right, 1e-8).complete);
  // The damping's power of x wrong: -(alpha + beta/x) y^2 (equal at x = 1 only).
  const auto wrong_power = [&](const CJ& x, const CJ& y) {
    return -1.0 * (p.alpha + p.beta / x) * ovm::sqr(y);
  };
  EXPECT_FALSE(ovm::energy_level_cover(p, X, Y, wrong_power, 1e-8).complete);
  // Off by 1e-6 relative: still refused.
  const auto slightly = [&](const CJ& x, const CJ& y) {
    return ovm::dH_dt(p, x, y) * (1.0 + 1e-6);
  };
  EXPECT_FALSE(ovm::energy_level_cover(p, X, Y, slightly, 1e-8).complete);
  // The structural drift with the wrong sign, and with v0 shifted by 1e-6.
  const auto sign = [&](const CJ& x, const CJ&) { return ovm::potential_prime(p, x); };
  EXPECT_FALSE(ovm::structural_cover(p, X, Y, sign, 1e-8).complete);
  auto q = p;
  q.v0 = q.v0 + ovm::Interval(1e-6);
  const auto shifted = [&](const CJ& x, const CJ&) { return -1.0 * ovm::potential_prime(q, x); };
  const ovm::CoverResult2d r = ovm::structural_cover(p, X, Y, shifted, 1e-8);
  EXPECT_FALSE(r.complete);
  EXPECT_LT(r.undecided_x.lo(), r.undecided_x.hi());
}

TEST(Identities, BarrierDerivativesAreProvedAndAWrongFactorIsRefused) {
  const auto p = default_params();
  const ovm::Claim c = ovm::claim_barrier_derivatives(p);
  EXPECT_EQ(c.verdict, ovm::Verdict::proved) << c.details.dump();
  // 1/varpi where the paper has 2/varpi in the second line.
  const ovm::BarrierFormula wrong2 = [](const ovm::BarrierTerms& b) {
    return b.rho * b.pd2 + b.drho * b.pd1 / b.varpi +
           b.d2rho * (b.pd - b.phi_varpi) / ovm::sqr(b.varpi);
  };
  EXPECT_FALSE(ovm::barrier_derivatives_cover(p, 2, wrong2).complete);
  // The first line without its 1/varpi (a chain-rule slip).
  const ovm::BarrierFormula wrong1 = [](const ovm::BarrierTerms& b) {
    return b.rho * b.pd1 + b.drho * (b.pd - b.phi_varpi);
  };
  EXPECT_FALSE(ovm::barrier_derivatives_cover(p, 1, wrong1).complete);
  // The true first line is accepted by itself.
  EXPECT_TRUE(ovm::barrier_derivatives_cover(p, 1, ovm::barrier_derivative_formula(1)).complete);
}

// The domain a 2-D identity statement prints lies inside the one that was covered (printed
// inward), whatever the digits: x_hi and y_hi chosen so that rounding to nearest goes outward.
TEST(Identities, ThePrintedDomainLiesInTheCoveredOne) {
  const auto p = default_params();
  const double x_hi = 3.0965793443873806, y_hi = 2.0000051;
  const ovm::Claim e = ovm::claim_energy_level(p, x_hi, y_hi);
  const std::string& st = e.statement;
  const std::size_t at = st.find("cover of [");
  ASSERT_NE(at, std::string::npos) << st;
  double a = 0, b = 0, c1 = 0, c2 = 0;
  ASSERT_EQ(std::sscanf(st.c_str() + at, "cover of [%lf, %lf] x [%lf, %lf]", &a, &b, &c1, &c2), 4)
      << st;
  EXPECT_GE(a, x_hi * 0x1p-20) << st;
  EXPECT_LE(b, x_hi) << st;
  EXPECT_GE(c1, -y_hi) << st;
  EXPECT_LE(c2, y_hi) << st;
  EXPECT_NE(st.find("1e-9 (alpha xbar^2 + beta)"), std::string::npos) << st;  // relative
}
