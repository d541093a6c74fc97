// The barrier (barrier_model.hpp, barrier.hpp): rho and its derivatives against 256-bit MPFR,
// the integrator's phi_dagger against the closed form and the Odeint reference, the
// certificate's claims, and false claims that must not be proved.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "mpfr_ref.hpp"
#include "ovm/certificates/barrier.hpp"
#include "ovm/provers/odeint_reference.hpp"
#include "ovm/provers/prover.hpp"

namespace {

using ovm::Interval;
using ref::Big;

// rho, rho', rho'' at 256 bits from rho = 1/(1 + E), E = exp(1/(1-t) - 1/t), and
// rho' = -w q', rho'' = w ((1 - 2 rho) q'^2 - q''), w = E/(1 + E)^2, q = 1/(1-t) - 1/t.
struct RhoRef {
  Big r, d1, d2;
};
RhoRef rho_ref(const Big& t) {
  const Big one(1.0), two(2.0);
  const Big u = one - t;
  const Big E = ref::exp(one / u - one / t);
  const Big r = one / (one + E);
  const Big w = E / ((one + E) * (one + E));  // r (1 - r), without cancellation
  const Big q1 = one / (t * t) + one / (u * u);
  const Big q2 = two / (u * u * u) - two / (t * t * t);
  return {r, -(w * q1), w * ((one - two * r) * q1 * q1 - q2)};
}

TEST(Barrier, RhoEnclosureContainsMpfrValues) {
  for (double t : {1e-300, 1e-5, 0.001, 0x1p-9, 0x1p-8, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99,
                   1 - 0x1p-8, 1 - 0x1p-9, 0.999, 1 - 1e-12}) {
    const ovm::Derivs d = ovm::rho_enclosure(Interval(t));
    const RhoRef r = rho_ref(Big(t));
    EXPECT_TRUE(ref::inside(r.r, d.value)) << t;
    EXPECT_TRUE(ref::inside(r.d1, d.d1)) << t;
    EXPECT_TRUE(ref::inside(r.d2, d.d2)) << t;
    if (t >= 0x1p-8 && t <= 1 - 0x1p-8) {
      EXPECT_LT(d.d2.width(), 1e-12 * (1 + d.d2.mag())) << t;  // tight in the interior
    }
  }
  const ovm::Derivs left = ovm::rho_enclosure(Interval(-3.0, 0.0));
  EXPECT_EQ(left.value.lo(), 1.0);
  EXPECT_EQ(left.value.hi(), 1.0);
  EXPECT_EQ(left.d2.mag(), 0.0);
  const ovm::Derivs right = ovm::rho_enclosure(Interval(1.0, 5.0));
  EXPECT_EQ(right.value.mag(), 0.0);
  EXPECT_EQ(right.d1.mag(), 0.0);
}

TEST(Barrier, RhoEnclosureOverBoxesContainsEveryPoint) {
  const Interval boxes[] = {Interval(0.0, 0.01),  Interval(-0.5, 0.2), Interval(0.3, 0.31),
                            Interval(0.995, 1.0), Interval(0.9, 1.5),  Interval(0.0, 1.0)};
  for (const Interval& X : boxes) {
    const ovm::Derivs d = ovm::rho_enclosure(X);
    for (int i = 0; i <= 40; ++i) {
      const double t = X.lo() + (X.hi() - X.lo()) * i / 40.0;
      if (t <= 0 || t >= 1) continue;
      const RhoRef r = rho_ref(Big(t));
      EXPECT_TRUE(ref::inside(r.r, d.value) && ref::inside(r.d1, d.d1) && ref::inside(r.d2, d.d2))
          << ovm::fmt_interval(X) << " at " << t;
    }
  }
}

TEST(Barrier, IntegratorEnclosesClosedFormAndOdeintReference) {
  const auto p = ovm::default_scenario().enclosure();
  const auto b = ovm::barrier_constants(p);
  const ovm::BarrierEnclosure e = ovm::enclose_phi_dagger(p, b);
  ASSERT_TRUE(e.ok) << e.diagnostic;
  EXPECT_TRUE(e.overlap);
  EXPECT_EQ(e.pieces, 1);
  EXPECT_LT(e.max_width_ode, 1e-14);
  EXPECT_LT(e.max_width_closed, 1e-14);
  // The closed form at 256 bits: alpha phi - beta/phi = K1 - s, with s = y + ybar.
  const ref::Model m("1", "1", "1", "1", "1", "-1");
  const Big K1 = m.alpha * m.x_dagger() - m.beta / m.x_dagger();
  const auto pd = ovm::midpoint(p);
  const auto bd = ovm::barrier_constants(pd);
  std::vector<double> times;
  for (const auto& st : e.steps) {
    const Big w = K1 - Big(st.s.hi());
    const Big exact = (w + ref::sqrt(w * w + Big(4.0) * m.alpha * m.beta)) / (Big(2.0) * m.alpha);
    EXPECT_TRUE(ref::inside(exact, st.end)) << st.s.hi();
    times.push_back(st.s.lo() + 0.5 * (st.s.hi() - st.s.lo()));
    times.push_back(st.s.hi());
  }
  const auto refsol = ovm::ode::odeint_reference<1>(
      [&](const auto& u) { return std::array{ovm::f(pd, u[0])}; }, {bd.x_dagger}, 0.0, times);
  for (std::size_t i = 0; i < e.steps.size(); ++i) {
    EXPECT_TRUE(e.steps[i].enclosure.contains(refsol[2 * i].x[0])) << i;
    EXPECT_TRUE(e.steps[i].enclosure.contains(refsol[2 * i + 1].x[0])) << i;
  }
}

TEST(Barrier, PhiEnclosureAgreesWithDoubleFormulas) {
  const auto p = ovm::default_scenario().enclosure();
  const auto b = ovm::barrier_constants(p);
  const auto pd = ovm::midpoint(p);
  const auto bd = ovm::barrier_constants(pd);
  for (double y : {-1.9, -1.0, -0.1, 0.0, 0.001, 0.0025, 0.004, 0.00499, 0.006, 1.5}) {
    const ovm::Derivs d = ovm::phi_enclosure(p, b, Interval(y));
    EXPECT_TRUE((d.value + Interval(-1e-12, 1e-12)).contains(ovm::phi(pd, bd, y))) << y;
    EXPECT_TRUE((d.d1 + Interval(-1e-10, 1e-10)).contains(ovm::phi_prime(pd, bd, y))) << y;
    const Interval dg = ovm::digamma(p, b, Interval(0.15), Interval(y));
    EXPECT_TRUE((dg + Interval(-1e-10, 1e-10)).contains(ovm::digamma(pd, bd, 0.15, y))) << y;
  }
  // phi'' from a central difference of phi' in the transition (smooth there).
  const double y = 0.3 * bd.varpi, h = 1e-7 * bd.varpi;
  const double fd = (ovm::phi_prime(pd, bd, y + h) - ovm::phi_prime(pd, bd, y - h)) / (2 * h);
  const ovm::Derivs d = ovm::phi_enclosure(p, b, Interval(y));
  EXPECT_NEAR(d.d2.mid(), fd, 1e-4 * std::fabs(fd));
}

TEST(Barrier, CertificateProvesTheClaimsTightly) {
  const ovm::Certificate c = ovm::certify_barrier(ovm::default_scenario());
  for (const auto& cl : c.claims) EXPECT_EQ(ovm::to_string(cl.verdict), "proved") << cl.id;
  for (const char* name : {"phi_dagger_min", "K_phi_dagger_0", "K_phi_dagger_1", "K_phi_dagger_2",
                           "K_phi_0", "K_phi_1", "K_phi_2"}) {
    ASSERT_NE(c.constant(name), nullptr) << name;
  }
  const Interval K2 = c.constant("K_phi_2")->value;
  EXPECT_GT(K2.lo(), 100.0);  // the transition of width varpi_dagger makes phi'' large
  EXPECT_LT(K2.hi() - K2.lo(), 1e-9 * K2.hi());
  // phi_dagger_min is phi_dagger(ybar), against 256 bits.
  const ref::Model m("1", "1", "1", "1", "1", "-1");
  const Big K1 = m.alpha * m.x_dagger() - m.beta / m.x_dagger();
  const Big w = K1 - Big(2.0) * m.ybar();
  const Big exact = (w + ref::sqrt(w * w + Big(4.0) * m.alpha * m.beta)) / (Big(2.0) * m.alpha);
  EXPECT_TRUE(ref::inside(exact, c.constant("phi_dagger_min")->value));
  // K_phi_dagger_2 = sup f'(phi) f(phi) = 2 beta phi^3/(alpha phi^2 + beta)^3 = 1/4 at phi = 1.
  EXPECT_TRUE(c.constant("K_phi_dagger_2")->value.contains(0.25));
}

TEST(Barrier, FalseClaimsAreNotProved) {
  const auto p = ovm::default_scenario().enclosure();
  const auto b = ovm::barrier_constants(p);
  const ovm::Certificate c = ovm::certify_barrier(ovm::default_scenario());
  const Interval phi_min = c.constant("phi_dagger_min")->value;
  // inf phi_dagger >= 1.01 * (true min) is false: it must be refuted, never proved; a bound
  // just above the true min is not proved either; 0.99 * min is proved.
  const ovm::BarrierEnclosure e = ovm::enclose_phi_dagger(p, b);
  const ref::Model m("1", "1", "1", "1", "1", "-1");
  const Big K1 = m.alpha * m.x_dagger() - m.beta / m.x_dagger();
  const Big w = K1 - Big(2.0) * m.ybar();
  const double true_min =
      ((w + ref::sqrt(w * w + Big(4.0) * m.alpha * m.beta)) / (Big(2.0) * m.alpha)).to_double();
  EXPECT_EQ(ovm::verdict_inf_phi_dagger_ge(p, e, Interval(true_min) * 1.01), ovm::Verdict::refuted);
  EXPECT_NE(ovm::verdict_inf_phi_dagger_ge(p, e, Interval(std::nextafter(phi_min.hi(), 1.0))),
            ovm::Verdict::proved);
  EXPECT_EQ(ovm::verdict_inf_phi_dagger_ge(p, e, Interval(true_min) * 0.99), ovm::Verdict::proved);
  EXPECT_EQ(ovm::verdict_inf_phi_dagger_ge(p, e, b.phi_lower), ovm::Verdict::proved);
  // A false lower barrier (1/x_dagger + (y + ybar)/(4 beta))^-1 exceeds phi_dagger at ybar.
  const Interval wrong = 1.0 / (1.0 / b.x_dagger + 2.0 * b.ybar / (4.0 * p.beta));
  EXPECT_EQ(ovm::verdict_le(wrong, phi_min), ovm::Verdict::refuted);
  // sup |phi''| <= 0.99 K_phi_2 is false: the lower end of K_phi_2 is attained.
  const Interval K2 = c.constant("K_phi_2")->value;
  EXPECT_GT(K2.lo(), 0.99 * K2.hi());
  // The transition bound is not a "bound" of the left part only: it exceeds sup |phi_dagger''|.
  EXPECT_GT(K2.lo(), c.constant("K_phi_dagger_2")->value.hi());
  // Every sampled |phi''| lies below the certified K_phi_2 (and one comes close).
  const auto pd = ovm::midpoint(p);
  const auto bd = ovm::barrier_constants(pd);
  double best = 0;
  for (int i = 1; i < 2000; ++i) {
    const double y = bd.varpi * i / 2000.0;
    const ovm::Derivs d = ovm::phi_enclosure(p, b, Interval(y));
    EXPECT_LE(d.d2.mig(), K2.hi());
    best = std::fmax(best, d.d2.mig());
  }
  EXPECT_GT(best, 0.999 * K2.lo());
}

TEST(Barrier, ParameterBoxIsProvedForEveryParameter) {
  ovm::Scenario s = ovm::default_scenario();
  s.name = "small-box";
  s.alpha = {"0.99", "1.01"};
  s.beta = {"0.99", "1.01"};
  const ovm::Certificate c = ovm::certify_barrier(s);
  for (const auto& cl : c.claims) EXPECT_EQ(ovm::to_string(cl.verdict), "proved") << cl.id;
  // Each corner's phi_dagger(ybar) lies in phi_dagger_min.
  for (const char* a : {"0.99", "1.01"}) {
    for (const char* be : {"0.99", "1.01"}) {
      const ref::Model m(a, be, "1", "1", "1", "-1");
      const Big K1 = m.alpha * m.x_dagger() - m.beta / m.x_dagger();
      const Big w = K1 - Big(2.0) * m.ybar();
      const Big exact = (w + ref::sqrt(w * w + Big(4.0) * m.alpha * m.beta)) / (Big(2.0) * m.alpha);
      EXPECT_TRUE(ref::inside(exact, c.constant("phi_dagger_min")->value)) << a << " " << be;
    }
  }
}

// The law behind the integration over a wide box: phi_dagger for (alpha, beta) is c psi(s/r)
// with c = sqrt(beta/alpha), r = sqrt(alpha beta) and psi the barrier at alpha = beta = 1 from
// x_dagger/c (the closed forms in double); f and f' f scale by 1/alpha and 1/(alpha r).
TEST(Barrier, PhiDaggerScalesToTheParameterFreeBarrier) {
  for (double a : {0.3, 1.0, 2.5}) {
    for (double be : {0.4, 1.7}) {
      const auto p = ovm::make_params(a, be, 1.2, 0.9, 0.8, -0.6);
      const auto unit = ovm::make_params(1.0, 1.0, 1.2, 0.9, 0.8, -0.6);
      const ovm::BarrierConstants<double> b = ovm::barrier_constants(p);
      const double c = std::sqrt(be / a), r = std::sqrt(a * be), psi0 = b.x_dagger / c;
      for (double s : {0.0, 0.3, 1.1, 2 * b.ybar}) {
        const double want = ovm::phi_dagger(p, b.K1, s);
        const double psi = ovm::phi_dagger(unit, psi0 - 1.0 / psi0, s / r);
        EXPECT_NEAR(c * psi, want, 1e-12 * want) << a << " " << be << " " << s;
        EXPECT_NEAR(ovm::f(p, want), ovm::f(unit, psi) / a, 1e-12);
        EXPECT_NEAR(ovm::phi_dagger_second(p, want), ovm::phi_dagger_second(unit, psi) / (a * r),
                    1e-12);
      }
    }
  }
}

// Issue 9's six-dimensional box in one certificate: every claim proved (the integration in
// the parameter-free variables, the bounds against the paper's for every parameter), and at
// every corner and the centre phi_dagger(ybar) in phi_dagger_min, |f(x_dagger)| in
// K_phi_dagger_1 and the sup of |phi_dagger''| (sampled in double) below K_phi_dagger_2.
TEST(Barrier, SixDimensionalBoxIsProvedForEveryParameter) {
  ovm::Scenario s = ovm::default_scenario();
  s.name = "six";
  s.alpha = s.beta = s.d = s.x0 = {"0.5", "2"};
  s.v0 = {"0.5", "1.5"};
  s.y0 = {"-2", "0"};
  const ovm::Certificate c = ovm::certify_barrier(s);
  for (const auto& cl : c.claims) EXPECT_EQ(ovm::to_string(cl.verdict), "proved") << cl.id;
  const char* lo[6] = {"0.5", "0.5", "0.5", "0.5", "0.5", "-2"};
  const char* hi[6] = {"2", "2", "2", "1.5", "2", "0"};
  for (int corner = 0; corner <= 64; ++corner) {
    std::string v[6];
    for (int i = 0; i < 6; ++i) {
      v[i] = corner == 64 ? (i == 3   ? "1"
                             : i == 5 ? "-1"
                                      : "1.25")
                          : ((corner >> i) & 1 ? hi[i] : lo[i]);
    }
    const ref::Model m(v[0], v[1], v[2], v[3], v[4], v[5]);
    const Big K1 = m.alpha * m.x_dagger() - m.beta / m.x_dagger();
    const Big w = K1 - Big(2.0) * m.ybar();
    const Big at_ybar = (w + ref::sqrt(w * w + Big(4.0) * m.alpha * m.beta)) / (Big(2.0) * m.alpha);
    EXPECT_TRUE(ref::inside(at_ybar, c.constant("phi_dagger_min")->value)) << corner;
    const Big xd = m.x_dagger();
    EXPECT_TRUE(
        ref::inside(xd * xd / (m.alpha * xd * xd + m.beta), c.constant("K_phi_dagger_1")->value))
        << corner;
    const auto p = ovm::make_params(m.alpha.to_double(), m.beta.to_double(), m.d.to_double(),
                                    m.v0.to_double(), m.x0.to_double(), m.y0.to_double());
    const double K2 = c.constant("K_phi_dagger_2")->value.hi();
    for (int i = 0; i <= 400; ++i) {
      const double phi = at_ybar.to_double() + (xd.to_double() - at_ybar.to_double()) * i / 400;
      EXPECT_LE(std::fabs(ovm::phi_dagger_second(p, phi)), K2) << corner << " " << phi;
    }
  }
}

// The claims that scan the steps (E:lowerbarrier's G' < 0, phi_dagger > 0) state them on
// [0, 2 ybar] for every parameter, so over a box in y0 (ybar wide) each piece's steps must
// reach (2 ybar).hi, not stop at (2 ybar).lo.
TEST(Barrier, EveryPieceHasStepsUpToTheLargestTwoYbar) {
  ovm::Scenario s = ovm::default_scenario();
  s.name = "wide-ybar";
  s.alpha = {"0.9", "1.1"};
  s.y0 = {"-2", "0"};
  const auto p = s.enclosure();
  const auto b = ovm::barrier_constants(p);
  const ovm::BarrierEnclosure e = ovm::enclose_phi_dagger(p, b);
  ASSERT_TRUE(e.ok) << e.diagnostic;
  const double top = (2.0 * b.ybar).hi();
  ASSERT_GT(top, (2.0 * b.ybar).lo() * 1.01);
  std::vector<double> reached(e.pieces, 0.0);
  for (const ovm::BarrierStep& st : e.steps) {
    reached[st.piece] = std::max(reached[st.piece], st.s.hi());
  }
  for (int k = 0; k < e.pieces; ++k) EXPECT_GE(reached[k], top) << "piece " << k;
}

TEST(Barrier, WriterMakesCertificateAndFigureFiles) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ovm-barrier-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const ovm::Certificate c = ovm::certify_barrier(ovm::default_scenario());
  ovm::write_barrier(c, dir);
  for (const char* f :
       {"barrier.json", "barrier.md", "barrier.gp", "barrier-curves.dat", "barrier-widths.dat"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
