// Item 13 of issue 11: the identities behind P and phi_dagger are checked on a whole cover of
// their domain, and a cover refuses to accept a residual that is not identically zero.
#include <gtest/gtest.h>

#include <limits>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/certificates/identities.hpp"
#include "ovm/io/scenario.hpp"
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
