// The small-noise bounds (small_noise.hpp): each interval evaluation contains, and is tight
// around, an independent 256-bit MPFR evaluation of the derived formula; the first-passage law
// agrees with a quadrature of the inverse-Gaussian density; a confidence interval above a
// bound refutes it.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>

#include "mpfr_ref.hpp"
#include "ovm/certificates/small_noise.hpp"
#include "ovm/io/scenario.hpp"

namespace {

using ref::Big;

ovm::Params<ovm::Interval> default_enclosure() {
  auto I = [](const char* t) { return ovm::Interval::from_decimal(t); };
  return ovm::make_params(I("1"), I("1"), I("1"), I("1"), I("1"), I("-1"));
}

const ref::Model& model() {
  static const ref::Model m("1", "1", "1", "1", "1", "-1");
  return m;
}

Big phibar(const Big& z) {  // erfc(z/sqrt 2)/2 at 256 bits
  Big r = z / sqrt(Big(2.0));
  mpfr_erfc(r.get(), r.get(), MPFR_RNDN);
  return r / Big(2.0);
}

// P(max_{t<=L} (sigma W + mu t) >= m) at 256 bits.
Big passage(const Big& m, const Big& mu, double sigma, double L) {
  const Big s = Big(sigma) * sqrt(Big(L));
  return phibar((m - mu * Big(L)) / s) +
         exp(Big(2.0) * mu * m / (Big(sigma) * Big(sigma))) * phibar((m + mu * Big(L)) / s);
}

// The exceedance bound of derivation (a) at 256 bits: the smaller of the two cases.
Big exceedance(double eps, double L) {
  const Big e2 = Big(eps) * Big(eps), a = Big(1.0) - e2 * Big(L) / Big(2.0);
  const Big alpha = model().alpha, yb = model().ybar();
  Big best = exp(-(Big(2.0) * alpha / e2) * a);
  const Big c = yb * yb * Big(L);
  if (alpha * c < a) {
    const Big t = a + alpha * c;
    best = min(best, exp(-(t * t) / (Big(2.0) * e2 * c)));
  }
  return best;
}

// hi is a valid and tight upper end for the exact value x.
void expect_tight_upper(double hi, const Big& x, double rel) {
  EXPECT_FALSE(Big(hi) < x) << "bound " << hi << " below the reference " << ref::str(x);
  const double xd = x.to_double();
  EXPECT_LE(hi, xd * (1.0 + rel) + 1e-300) << "bound " << hi << " not tight around " << xd;
}

TEST(SmallNoise, ExceedanceBoundContainsTheReference) {
  const ovm::SmallNoiseConstants k = ovm::small_noise_constants(default_enclosure());
  // Long horizons (theta = 2 alpha/eps^2) and short ones (the optimal larger theta).
  for (double eps : {2.0, 1.0, 0.5, 0.3, 0.1}) {
    for (double L : {0.0025, 0.025, 0.25, 2.5}) {
      if (eps * eps * L >= 2) continue;
      SCOPED_TRACE("eps " + std::to_string(eps) + " L " + std::to_string(L));
      expect_tight_upper(ovm::exceedance_bound(k, eps, L), exceedance(eps, L), 1e-9);
    }
  }
  EXPECT_EQ(ovm::exceedance_bound(k, 1.0, 2.0), 1.0);  // eps^2 L = 2: vacuous
  // Short horizons are in the second case: strictly below the first case's value.
  EXPECT_LT(ovm::exceedance_bound(k, 1.0, 0.025), std::exp(-2.0 * (1 - 0.025 / 2)) / 10);
}

TEST(SmallNoise, NearCollisionBoundContainsTheReference) {
  const ovm::SmallNoiseConstants k = ovm::small_noise_constants(default_enclosure());
  ASSERT_TRUE(k.drift_sup_H.has_value());
  const Big U0 = model().y0 + model().alpha * model().x0 - model().beta / model().x0;
  const Big A_plus = model().alpha * (Big(1.0) + model().tanh2() - model().v0);
  const Big A_H = model().alpha * (model().V(model().xbar() / model().d) - model().v0);
  EXPECT_TRUE(ref::inside(A_H, *k.drift_sup_H));
  for (double r : {0.1, 0.3, 0.7}) {
    const Big m = U0 - (model().alpha * Big(r) - model().beta / Big(r));
    for (double eps : {2.0, 0.8, 0.3}) {
      for (double L : {0.25, 2.5, 10.0}) {
        SCOPED_TRACE("r " + std::to_string(r) + " eps " + std::to_string(eps) + " L " +
                     std::to_string(L));
        const Big plus = min(passage(m, A_plus, eps, L), Big(1.0));
        const Big before = min(passage(m, A_H, eps, L), Big(1.0));
        const ovm::Interval ri(r);
        expect_tight_upper(ovm::near_collision_bound(k, ri, eps, L, false), plus, 1e-9);
        expect_tight_upper(ovm::near_collision_bound(k, ri, eps, L, true), before, 1e-9);
      }
    }
  }
  // r at or above x0: no bound.
  EXPECT_EQ(ovm::near_collision_bound(k, ovm::Interval(1.0), 0.5, 1.0, false), 1.0);
}

// The closed form of the first-passage law against Simpson's rule on the inverse-Gaussian
// density m/(sigma sqrt(2 pi t^3)) exp(-(m - mu t)^2/(2 sigma^2 t)) of the passage time.
TEST(SmallNoise, FirstPassageLawMatchesTheDensity) {
  for (const auto& [m, mu, sigma, L] :
       {std::array<double, 4>{1.0, 0.5, 1.0, 2.0}, std::array<double, 4>{3.0, 1.2, 0.7, 1.5},
        std::array<double, 4>{0.4, 0.0, 0.3, 1.0}, std::array<double, 4>{2.0, -0.5, 1.0, 3.0}}) {
    const int n = 200000;
    const double h = L / n;
    auto dens = [&](double t) {
      if (t <= 0) return 0.0;
      return m / (sigma * std::sqrt(2 * M_PI * t * t * t)) *
             std::exp(-(m - mu * t) * (m - mu * t) / (2 * sigma * sigma * t));
    };
    double s = dens(0) + dens(L);
    for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * dens(i * h);
    const double quad = s * h / 3;
    const double closed = ovm::drifted_passage_upper(m, mu, sigma, L);
    EXPECT_NEAR(closed, quad, 1e-7 * std::max(1.0, quad)) << m << " " << mu;
    EXPECT_GE(closed, quad * (1 - 1e-7));
  }
  EXPECT_EQ(ovm::drifted_passage_upper(0.0, 1.0, 1.0, 1.0), 1.0);
  EXPECT_EQ(ovm::drifted_passage_upper(-1.0, 1.0, 1.0, 1.0), 1.0);
}

TEST(SmallNoise, BoxBoundsCoverTheirPoints) {
  auto I = [](const char* t) { return ovm::Interval::from_decimal(t); };
  const ovm::Params<ovm::Interval> box = ovm::make_params(ovm::Interval::hull(I("0.9"), I("1.1")),
                                                          I("1"), I("1"), I("1"), I("1"), I("-1"));
  const ovm::SmallNoiseConstants kb = ovm::small_noise_constants(box);
  for (const char* a : {"0.9", "1", "1.1"}) {
    const ovm::SmallNoiseConstants kp =
        ovm::small_noise_constants(ovm::make_params(I(a), I("1"), I("1"), I("1"), I("1"), I("-1")));
    for (double eps : {1.0, 0.4}) {
      for (double L : {0.025, 2.5}) {
        EXPECT_GE(ovm::exceedance_bound(kb, eps, L), ovm::exceedance_bound(kp, eps, L));
        EXPECT_GE(ovm::near_collision_bound(kb, ovm::Interval(0.2), eps, L, true),
                  ovm::near_collision_bound(kp, ovm::Interval(0.2), eps, L, true));
      }
    }
  }
}

// A fabricated estimate whose interval lies above a bound refutes it; one that reaches below
// it does not.
TEST(SmallNoise, AnIntervalAboveTheBoundRefutesIt) {
  const ovm::SmallNoiseConstants k = ovm::small_noise_constants(default_enclosure());
  const double bh = ovm::exceedance_bound(k, 0.5, 0.25);
  const double bd = ovm::near_collision_bound(k, ovm::Interval(0.1), 1.0, 2.5, true);
  ASSERT_LT(bh, 1e-3);
  ASSERT_LT(bd, 1e-3);
  for (double b : {bh, bd}) {
    const ovm::BinomialInterval above = ovm::clopper_pearson(40, 10000);  // lo ~ 0.0029
    EXPECT_EQ(ovm::bound_verdict(above, b), ovm::Verdict::refuted);
    const ovm::BinomialInterval none = ovm::clopper_pearson(0, 10000);
    EXPECT_EQ(ovm::bound_verdict(none, b), ovm::Verdict::consistent);
    // An interval that reaches below the bound, though its estimate is above: consistent.
    const std::uint64_t n = 2000000;
    const std::uint64_t e = static_cast<std::uint64_t>(std::ceil(b * n * 1.02)) + 1;
    const ovm::BinomialInterval straddle = ovm::clopper_pearson(e, n);
    ASSERT_LT(straddle.lo, b);
    EXPECT_EQ(ovm::bound_verdict(straddle, b), ovm::Verdict::consistent);
  }
}

}  // namespace
