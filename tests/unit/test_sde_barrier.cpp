// The floating-point flattened barrier phi of check-stochastic (for the K estimates of
// P:longcollision): the barrier ODE, the boundary value, the flat part, and its derivatives
// against central differences.
#include <gtest/gtest.h>

#include <cmath>

#include "ovm/certificates/stochastic.hpp"
#include "ovm/model/model.hpp"

namespace {

TEST(BarrierPhi, SolvesTheBarrierOdeAndIsFlatBeyondVarpi) {
  for (double x0 : {1.0, 0.4}) {
    const ovm::Params<double> p = ovm::make_params(1.0, 1.0, 1.0, 1.0, x0, -1.0);
    const double yb = ovm::ybar(p), varpi = ovm::varpi_dagger(p);
    // E:stochasticbarrier: phi_dagger(-ybar) = x_dagger, phi' = f(phi) on [-ybar, 0].
    EXPECT_NEAR(ovm::barrier_phi(p, -yb).phi, ovm::x_dagger(p), 1e-14);
    for (double y : {-yb, -1.0, -0.3, 0.0}) {
      const ovm::BarrierPoint b = ovm::barrier_phi(p, y);
      EXPECT_NEAR(b.dphi, ovm::f(p, b.phi), 1e-14);
      // E:phibarder: phi' = -1/(alpha + beta/phi^2) there.
      EXPECT_NEAR(b.dphi, -1.0 / (p.alpha + p.beta / (b.phi * b.phi)), 1e-14);
      EXPECT_GE(b.phi, ovm::phi_lower(p));  // E:philowerbound
    }
    const ovm::BarrierPoint flat = ovm::barrier_phi(p, 0.5 * (varpi + yb));
    EXPECT_EQ(flat.dphi, 0.0);
    EXPECT_EQ(flat.d2phi, 0.0);
    EXPECT_NEAR(flat.phi, ovm::barrier_phi(p, varpi).phi, 1e-15);
    // Derivatives against central differences, also inside the transition (0, varpi).
    for (double y : {-1.2, -0.1, 0.3 * varpi, 0.5 * varpi, 0.8 * varpi}) {
      const double h = 1e-4 * varpi;
      const ovm::BarrierPoint b = ovm::barrier_phi(p, y);
      const double d1 = (ovm::barrier_phi(p, y + h).phi - ovm::barrier_phi(p, y - h).phi) / (2 * h);
      const double d2 =
          (ovm::barrier_phi(p, y + h).dphi - ovm::barrier_phi(p, y - h).dphi) / (2 * h);
      EXPECT_NEAR(b.dphi, d1, 1e-6 * (1 + std::fabs(d1))) << y;
      EXPECT_NEAR(b.d2phi, d2, 1e-5 * (1 + std::fabs(d2))) << y;
    }
    // The estimates bound the sampled values, and phi is decreasing (K_phi_0 = x_dagger).
    const ovm::BarrierK k = ovm::barrier_K_estimates(p);
    EXPECT_NEAR(k.K0, ovm::x_dagger(p), 1e-14);
    for (int i = 0; i <= 1000; ++i) {
      const double y = -yb + 2 * yb * i / 1000;
      const ovm::BarrierPoint b = ovm::barrier_phi(p, y);
      EXPECT_LE(std::fabs(b.dphi), k.K1);
      EXPECT_LE(std::fabs(b.d2phi), k.K2);
      EXPECT_LE(b.dphi, 0.0);
    }
  }
}

}  // namespace
