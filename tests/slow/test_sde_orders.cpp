// Convergence of the SDE module: strong order on a linear case, and the Brownian-bridge
// correction of tau^H against a fine grid driven by the same Brownian paths.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ovm/model/model.hpp"
#include "ovm/simulation/sde.hpp"

namespace {

using ovm::sde::Config;
using ovm::sde::Scheme;

// Linear case: beta = 0 and d huge make P'(x) = -alpha v0 (constant), so the default scheme
// integrates dU = alpha v0 dt - eps dW (exactly) and dX = (U - alpha X) dt (implicit Euler):
// strong order 1 in X, measured against dt_ref = dt/64 on the same Brownian path.
TEST(StrongOrder, DefaultSchemeOnALinearCaseIsOrderOne) {
  const ovm::Params<double> p = ovm::make_params(1.0, 0.0, 1e12, 0.5, 5.0, 1.0);
  const double T = 1.0, h = 0.05;
  const int paths = 400;
  auto run = [&](double dt, int refine) {
    Config c;
    c.p = p;
    c.scheme = Scheme::xu;
    c.eps = 1.0;
    c.dt = dt;
    c.steps = static_cast<std::int64_t>(std::lround(T / dt));
    c.refine = refine;
    c.seed = 11;
    c.levels.h_exceed = std::numeric_limits<double>::infinity();
    return ovm::sde::simulate(c, paths, 2);
  };
  const auto ref = run(h / 64, 1);
  std::vector<double> err;
  for (int k : {1, 2, 4}) {
    const auto r = run(h / k, 64 / k);
    double e = 0;
    for (int i = 0; i < paths; ++i) e += std::fabs(r[i].x_end - ref[i].x_end);
    err.push_back(e / paths);
  }
  const double order = std::log2(err[0] / err[2]) / 2;
  EXPECT_NEAR(order, 1.0, 0.15) << order << ": " << err[0] << " " << err[1] << " " << err[2];
  EXPECT_LT(err[1], err[0]);
  EXPECT_LT(err[2], err[1]);
}

// Without the bridge, checking H only at grid points misses crossings between them and
// underestimates P(tau^H < L); the bridge restores most of the difference to a fine grid.
TEST(BrownianBridge, CorrectsTheGridUnderestimateOfTauH) {
  const ovm::Params<double> p = ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  const double L = 0.25;
  const int paths = 6000;
  auto count = [&](double dt, int refine, bool bridge) {
    Config c;
    c.p = p;
    c.eps = 2.0;
    c.dt = dt;
    c.steps = static_cast<std::int64_t>(std::lround(L / dt));
    c.refine = refine;
    c.bridge = bridge;
    c.seed = 3;
    c.levels = ovm::sde::default_levels(p);
    int n = 0;
    for (const auto& r : ovm::sde::simulate(c, paths, 2)) n += r.n_H >= 1;
    return n;
  };
  const int fine = count(2.5e-4, 1, true);
  const int grid = count(1e-2, 40, false);
  const int bridged = count(1e-2, 40, true);
  EXPECT_LT(grid, fine) << fine << " " << grid << " " << bridged;
  EXPECT_GE(bridged, grid);
  EXPECT_LT(std::abs(bridged - fine), std::abs(grid - fine));
  EXPECT_LT(std::abs(bridged - fine), 0.05 * fine + 30) << fine << " " << grid << " " << bridged;
}

}  // namespace
