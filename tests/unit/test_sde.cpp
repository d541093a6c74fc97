// The pathwise SDE module: reproducible streams, the structural identity's floor on every path,
// P:consistency, and a known-answer Ornstein-Uhlenbeck case.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "ovm/io/scenario.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/rng.hpp"
#include "ovm/simulation/sde.hpp"
#include "sde_config.hpp"

namespace {

using ovm::sde::Config;
using ovm::sde::PathResult;
using ovm::sde::Scheme;

ovm::Params<double> default_params() {
  return ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
}

Config config(const ovm::Params<double>& p, Scheme s, double eps, double dt, std::int64_t steps) {
  return ovm::test::sde_config(p, s, eps, dt, steps, 7);
}

bool same(const PathResult& a, const PathResult& b) {
  using ovm::test::bits;
  return a.n_H == b.n_H && a.n_D == b.n_D && a.n_r == b.n_r && a.n_agree == b.n_agree &&
         a.n_collision == b.n_collision && bits(a.x_min) == bits(b.x_min) &&
         bits(a.m_max) == bits(b.m_max) && bits(a.x_end) == bits(b.x_end) &&
         bits(a.y_end) == bits(b.y_end) && bits(a.u_end) == bits(b.u_end) &&
         bits(a.floor_slack) == bits(b.floor_slack) && a.floor_ok == b.floor_ok;
}

TEST(Philox, StreamsDependOnSeedPathTagAndBlockOnly) {
  const ovm::PhiloxStream a(1, 2), b(1, 2), c(1, 3), d(2, 2);
  EXPECT_EQ(a.block(ovm::StreamTag::normal, 5), b.block(ovm::StreamTag::normal, 5));
  EXPECT_NE(a.block(ovm::StreamTag::normal, 5), c.block(ovm::StreamTag::normal, 5));
  EXPECT_NE(a.block(ovm::StreamTag::normal, 5), d.block(ovm::StreamTag::normal, 5));
  EXPECT_NE(a.block(ovm::StreamTag::normal, 5), a.block(ovm::StreamTag::bridge, 5));
  EXPECT_NE(a.block(ovm::StreamTag::normal, 5), a.block(ovm::StreamTag::normal, 6));
  EXPECT_GT(ovm::PhiloxStream::to_open_unit(0, 0), 0.0);
  EXPECT_LT(ovm::PhiloxStream::to_open_unit(0xffffffffu, 0xffffffffu), 1.0);
}

// Random123's known-answer vector for Philox4x32-10 (counter 0, key 0), through the stream's
// counter layout; and the vectorised blocks_across() (SSE2, AVX2 and AVX-512, where the CPU has
// them) equal block() of each path everywhere, also where word 0 of the block or of the path
// wraps.
TEST(Philox, KnownAnswerAndVectorisedBlocks) {
  const std::array<std::uint32_t, 4> kat = {0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u};
  EXPECT_EQ(ovm::PhiloxStream(0, 0).block(ovm::StreamTag::normal, 0), kat);
  constexpr int kAcross = ovm::PhiloxStream::kAcross;
  const std::uint64_t seed = 0x1234567890abcdefull;
  using ovm::simd::Isa;
  for (Isa isa : {Isa::generic, Isa::avx2, Isa::avx512, Isa::automatic}) {
    for (std::uint64_t path : {0ull, 0xfffffff8ull, 0xfedcba0987654321ull}) {
      const ovm::PhiloxStream s(seed, path);
      for (std::uint64_t first : {0ull, 0xfffffffdull, 0x123456789ull}) {
        constexpr int kCount = 7;
        std::uint64_t w[2 * kCount][kAcross];
        s.blocks_across(ovm::StreamTag::bridge, first, kCount, w, isa);
        for (int l = 0; l < kAcross; ++l) {
          const ovm::PhiloxStream t(seed, path + static_cast<std::uint64_t>(l));
          for (int i = 0; i < kCount; ++i) {
            const auto b = t.block(ovm::StreamTag::bridge, first + static_cast<std::uint64_t>(i));
            EXPECT_EQ(w[2 * i][l], (std::uint64_t{b[1]} << 32) | b[0]);
            EXPECT_EQ(w[2 * i + 1][l], (std::uint64_t{b[3]} << 32) | b[2]);
          }
        }
      }
    }
  }
}

// The increments are standard normal one by one (not only on average): with d huge the U step
// is U_n - U_{n-1} = alpha v0 dt - eps sqrt(dt) z_{n-1} exactly in law. Checks the variance and
// the two-sided 2-sigma tail of z_0 and of z_1 (from words 0, 1 and words 2, 3 of a Philox
// block) separately.
TEST(Normals, EachIncrementIsStandardNormal) {
  const ovm::Params<double> p = ovm::make_params(1.0, 1.0, 1e12, 0.5, 3.0, 1.0);
  const int paths = 40000;
  std::vector<double> u1, u2;
  for (std::int64_t steps : {1, 2}) {
    Config c = config(p, Scheme::xu, 1.0, 1.0, steps);
    c.levels = ovm::sde::Levels{};
    c.levels.h_exceed = std::numeric_limits<double>::infinity();
    for (const PathResult& r : ovm::sde::simulate(c, paths, 2)) {
      (steps == 1 ? u1 : u2).push_back(r.u_end);
    }
  }
  const double u0 = ovm::sde::U_of(p, p.x0, p.y0), drift = p.alpha * p.v0;
  for (int which : {0, 1}) {
    double s2 = 0, tail = 0;
    for (int i = 0; i < paths; ++i) {
      const double z = which == 0 ? -(u1[i] - u0 - drift) : -(u2[i] - u1[i] - drift);
      s2 += z * z;
      tail += std::fabs(z) > 2.0;
    }
    EXPECT_NEAR(s2 / paths, 1.0, 5 * std::sqrt(2.0 / paths)) << which;
    EXPECT_NEAR(tail / paths, 0.0455003, 5 * std::sqrt(0.0455 / paths)) << which;
  }
}

// Screening H with the convex bound of P changes nothing: bitwise the same results as
// evaluating H on every step. At eps = 0.8 a crossing before t = 1.5 is rare (about 0.2% of
// paths), so the crossings that make the comparison non-vacuous are required at 1.2 and 4.
TEST(Simulate, ScreeningOfHIsExact) {
  for (double eps : {0.8, 1.2, 4.0}) {
    Config c = config(default_params(), Scheme::xu, eps, 5e-4, 3000);
    Config e = c;
    e.screen_H = false;
    const auto a = ovm::sde::simulate(c, 96, 2), b = ovm::sde::simulate(e, 96, 2);
    int crossings = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_TRUE(same(a[i], b[i])) << i;
      crossings += a[i].n_H >= 1;
    }
    if (eps > 1.0) {
      EXPECT_GT(crossings, 0) << eps;
    }
  }
}

TEST(Simulate, BitwiseIdenticalForAnyThreadCountAndPacket) {
  const Config c = config(default_params(), Scheme::xu, 2.0, 1e-3, 1500);
  const auto one = ovm::sde::simulate(c, 77, 1);
  for (int threads : {2, 3}) {
    const auto many = ovm::sde::simulate(c, 77, threads);
    ASSERT_EQ(many.size(), one.size());
    for (std::size_t i = 0; i < one.size(); ++i) EXPECT_TRUE(same(one[i], many[i])) << i;
  }
  // A path's result depends on (seed, index) alone, not on the packet or lane it runs in.
  for (std::uint64_t i : {0u, 5u, 40u, 76u}) {
    const auto alone = ovm::sde::trajectories(c, i, 1);
    ASSERT_EQ(alone.size(), 1u);
    EXPECT_TRUE(same(alone[0].result, one[i])) << i;
  }
  // And the seed matters.
  Config other = c;
  other.seed = 8;
  EXPECT_FALSE(same(ovm::sde::simulate(other, 1, 1)[0], one[0]));
}

// The scheme's discrete identity: Y_{n+1} = (X_{n+1} - X_n)/dt, and X > 0 on every step.
TEST(DefaultScheme, StepIsImplicitInXAndKeepsXPositive) {
  ovm::Params<double> p = default_params();
  p.x0 = 0.1;
  p.y0 = -10;
  const Config c = config(p, Scheme::xu, 3.0, 1e-2, 400);
  for (const auto& t : ovm::sde::trajectories(c, 0, 20)) {
    for (std::size_t n = 0; n + 1 < t.x.size(); ++n) {
      ASSERT_GT(t.x[n + 1], 0.0);
      const double dx = (t.x[n + 1] - t.x[n]) / c.dt;
      EXPECT_NEAR(t.y[n + 1], dx, 1e-9 * (1 + std::fabs(dx)) + 1e-12 / c.dt) << n;
    }
    EXPECT_LT(t.result.n_collision, 0);
  }
}

// MATH.md: min_{s<=t} X_s >= min{x0, r(max_{s<=t} -U_s)}, recomputed here from the grid values
// at every step, with U = Y + alpha X - beta/X.
void expect_floor_on_every_step(const ovm::sde::Trajectory& t, const ovm::Params<double>& p) {
  double xmin = p.x0, m = -ovm::sde::U_of(p, p.x0, p.y0);
  for (std::size_t n = 0; n < t.x.size(); ++n) {
    xmin = std::min(xmin, t.x[n]);
    m = std::max(m, -ovm::sde::U_of(p, t.x[n], t.y[n]));
    ASSERT_GE(xmin, std::min(p.x0, ovm::sde::floor_r(p, m)) * (1 - 1e-9)) << "step " << n;
  }
}

TEST(DefaultScheme, PathwiseFloorHoldsOnEverySimulatedPath) {
  for (double y0 : {-1.0, -10.0}) {
    ovm::Params<double> p = default_params();
    p.x0 = y0 == -1.0 ? 1.0 : 0.1;
    p.y0 = y0;
    for (double dt : {1e-3, 1e-2}) {
      const Config c = config(p, Scheme::xu, 2.0, dt, static_cast<std::int64_t>(2.0 / dt));
      for (const PathResult& r : ovm::sde::simulate(c, 400, 2)) {
        EXPECT_TRUE(r.floor_ok);
        EXPECT_GE(r.floor_slack, 0.0);
        EXPECT_LT(r.n_collision, 0);
      }
      for (const auto& t : ovm::sde::trajectories(c, 0, 16)) expect_floor_on_every_step(t, p);
    }
  }
}

// The negative control: naive Euler-Maruyama from the stress start collides (falsely) and breaks
// the floor, and the floor check reports it.
TEST(NaiveScheme, ReportsFalseCollisionsAndBreaksTheFloor) {
  ovm::Params<double> p = default_params();
  p.x0 = 0.1;
  p.y0 = -10;
  const Config c = config(p, Scheme::naive, 1.0, 5e-3, 400);
  int collisions = 0, broken = 0;
  for (const PathResult& r : ovm::sde::simulate(c, 64, 2)) {
    collisions += r.n_collision >= 1;
    broken += !r.floor_ok;
  }
  EXPECT_GT(collisions, 0);
  EXPECT_GT(broken, 0);
  // The same start with the default scheme: none.
  Config d = c;
  d.scheme = Scheme::xu;
  for (const PathResult& r : ovm::sde::simulate(d, 64, 2)) {
    EXPECT_LT(r.n_collision, 0);
    EXPECT_TRUE(r.floor_ok);
  }
}

// P:consistency: B^(delta+) and B^(delta-) driven by the same noise agree up to the (discrete)
// tau^{eps,delta+}, bit for bit, and tau^{eps,delta+} <= tau^{eps,delta-}.
TEST(RegularisedScheme, DeltasAgreeUntilTheExitOfAgreeDelta) {
  const ovm::Params<double> p = default_params();
  const double dplus = ovm::delta_bar(p);
  Config cp = config(p, Scheme::regularised, 4.0, 5e-4, 4000);
  cp.delta = dplus;
  cp.levels.agree_delta = dplus;
  Config cm = cp;
  cm.delta = dplus / 2;
  cm.levels.agree_delta = dplus / 2;
  const auto tp = ovm::sde::trajectories(cp, 0, 48);
  const auto tm = ovm::sde::trajectories(cm, 0, 48);
  int exits = 0;
  for (std::size_t i = 0; i < tp.size(); ++i) {
    const std::int64_t np = tp[i].result.n_agree, nm = tm[i].result.n_agree;
    const std::int64_t upto = np < 0 ? cp.steps : np;
    for (std::int64_t n = 0; n <= upto; ++n) {
      ASSERT_EQ(tp[i].x[n], tm[i].x[n]) << "path " << i << " step " << n;
      ASSERT_EQ(tp[i].y[n], tm[i].y[n]) << "path " << i << " step " << n;
    }
    if (np >= 1) {
      ++exits;
      EXPECT_TRUE(nm < 0 || nm >= np);
    } else {
      EXPECT_LT(nm, 0);
    }
  }
  EXPECT_GT(exits, 0);  // the test looked at some exits
}

// The regularised and the unregularised (default) schemes, driven by the same Brownian path,
// agree until tau^{eps,delta} up to the discretisation error, which shrinks with dt.
TEST(RegularisedScheme, AgreesWithTheDefaultSchemeUntilTauEpsDelta) {
  const ovm::Params<double> p = default_params();
  auto deviation = [&](double dt, int refine) {
    Config cr = config(p, Scheme::regularised, 1.0, dt, static_cast<std::int64_t>(1.0 / dt));
    cr.delta = ovm::delta_bar(p);
    cr.refine = refine;
    Config cx = cr;
    cx.scheme = Scheme::xu;
    const auto tr = ovm::sde::trajectories(cr, 0, 16);
    const auto tx = ovm::sde::trajectories(cx, 0, 16);
    double dev = 0;
    for (std::size_t i = 0; i < tr.size(); ++i) {
      const std::int64_t n_exit = tr[i].result.n_agree;
      const std::size_t upto = n_exit < 0 ? tr[i].x.size() : static_cast<std::size_t>(n_exit);
      for (std::size_t n = 0; n < upto; ++n) {
        dev =
            std::max(dev, std::fabs(tr[i].x[n] - tx[i].x[n]) + std::fabs(tr[i].y[n] - tx[i].y[n]));
      }
    }
    return dev;
  };
  const double coarse = deviation(4e-3, 8), fine = deviation(5e-4, 1);
  EXPECT_LT(fine, 0.1);
  EXPECT_LT(fine, coarse / 3);
}

// Known answer (weak): with beta = 0 and d huge, V(x/d) ~ 0 and the naive scheme is
// Euler-Maruyama for the Ornstein-Uhlenbeck process dY = -alpha (Y - v0) dt - eps dW, whose
// iterates have E Y_n = v0 + (y0 - v0)(1 - alpha dt)^n and Var Y_n = eps^2 dt sum_k (1 - alpha
// dt)^{2k}; those tend to the exact v0 + (y0 - v0) e^{-alpha t}, eps^2 (1 - e^{-2 alpha t}) / (2
// alpha) with weak order 1.
TEST(KnownAnswer, OrnsteinUhlenbeckMeanAndVariance) {
  const double alpha = 1.5, v0 = 1.0, y0 = 6.0, eps = 0.7, T = 1.0;
  const ovm::Params<double> p = ovm::make_params(alpha, 0.0, 1e12, v0, 1.0, y0);
  auto moments = [&](double dt) {
    Config c = config(p, Scheme::naive, eps, dt, static_cast<std::int64_t>(std::lround(T / dt)));
    c.levels = ovm::sde::Levels{};
    c.levels.h_exceed = std::numeric_limits<double>::infinity();
    const auto res = ovm::sde::simulate(c, 20000, 2);
    double m = 0, s2 = 0;
    for (const PathResult& r : res) m += r.y_end;
    m /= static_cast<double>(res.size());
    for (const PathResult& r : res) s2 += (r.y_end - m) * (r.y_end - m);
    return std::pair<double, double>{m, s2 / static_cast<double>(res.size() - 1)};
  };
  const double exact_var = eps * eps * (1 - std::exp(-2 * alpha * T)) / (2 * alpha);
  double prev_bias = 0;
  for (double dt : {0.1, 0.05}) {
    const int n = static_cast<int>(std::lround(T / dt));
    const double q = 1 - alpha * dt;
    const double em_mean = v0 + (y0 - v0) * std::pow(q, n);
    const double em_var = eps * eps * dt * (1 - std::pow(q, 2 * n)) / (1 - q * q);
    const auto [m, v] = moments(dt);
    const double se = std::sqrt(em_var / 20000);
    EXPECT_NEAR(m, em_mean, 5 * se) << dt;
    EXPECT_NEAR(v, em_var, 5 * em_var * std::sqrt(2.0 / 20000)) << dt;
    // Weak order 1: halving dt halves the bias of the mean.
    const double bias = em_mean - (v0 + (y0 - v0) * std::exp(-alpha * T));
    if (prev_bias != 0) {
      EXPECT_NEAR(prev_bias / bias, 2.0, 0.15);
    }
    prev_bias = bias;
    EXPECT_NEAR(v, exact_var, 0.1 * exact_var + 5 * em_var * std::sqrt(2.0 / 20000));
  }
}

// The U coordinate is exact in law for a constant drift: with d huge, P'(x) = alpha (V(x/d) - v0)
// ~ -alpha v0 and U_t = U_0 + alpha v0 t - eps W_t.
TEST(KnownAnswer, DefaultSchemeUIsBrownianWithDrift) {
  const double alpha = 1.0, v0 = 0.5, eps = 0.8, T = 2.0;
  const ovm::Params<double> p = ovm::make_params(alpha, 1.0, 1e12, v0, 3.0, 1.0);
  Config c = config(p, Scheme::xu, eps, 0.01, 200);
  c.levels = ovm::sde::Levels{};
  c.levels.h_exceed = std::numeric_limits<double>::infinity();
  const auto res = ovm::sde::simulate(c, 20000, 2);
  double m = 0, s2 = 0;
  for (const PathResult& r : res) m += r.u_end;
  m /= static_cast<double>(res.size());
  for (const PathResult& r : res) s2 += (r.u_end - m) * (r.u_end - m);
  s2 /= static_cast<double>(res.size() - 1);
  const double u0 = ovm::sde::U_of(p, p.x0, p.y0);
  EXPECT_NEAR(m, u0 + alpha * v0 * T, 5 * eps * std::sqrt(T / 20000));
  EXPECT_NEAR(s2, eps * eps * T, 5 * eps * eps * T * std::sqrt(2.0 / 20000));
}

TEST(Schemes, NamesRoundTripAndBadNamesAreBadInput) {
  for (Scheme s : {Scheme::xu, Scheme::naive, Scheme::regularised}) {
    EXPECT_EQ(ovm::sde::parse_scheme(ovm::sde::scheme_name(s)), s);
  }
  EXPECT_THROW(ovm::sde::parse_scheme("euler"), ovm::BadInput);
}

TEST(Levels, AreTheModelConstants) {
  const ovm::Params<double> p = default_params();
  const ovm::sde::Levels l = ovm::sde::default_levels(p);
  EXPECT_DOUBLE_EQ(l.h_exceed, ovm::h0(p) + 1);
  EXPECT_DOUBLE_EQ(l.x_danger, ovm::phi_lower(p) / 2);
  EXPECT_DOUBLE_EQ(l.agree_delta, ovm::delta_bar(p));
  // r(m) solves alpha r - beta/r = -m.
  for (double m : {-5.0, 0.0, 3.0, 1e6}) {
    const double r = ovm::sde::floor_r(p, m);
    EXPECT_NEAR(p.alpha * r - p.beta / r, -m, 1e-9 * (1 + std::fabs(m)));
  }
}

}  // namespace
