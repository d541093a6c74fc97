// The validated integrator (ode.hpp) against exact solutions at 256 bits and against the
// Boost.Odeint reference.
#include <gtest/gtest.h>
#include <mpfr.h>

#include "mpfr_ref.hpp"
#include "ovm/arithmetic/jet.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/ode.hpp"
#include "ovm/provers/odeint_reference.hpp"

namespace {

using ovm::Interval;
namespace ode = ovm::ode;

ref::Big cos_big(const ref::Big& x) {
  ref::Big r;
  mpfr_cos(r.get(), x.get(), MPFR_RNDN);
  return r;
}
ref::Big sin_big(const ref::Big& x) {
  ref::Big r;
  mpfr_sin(r.get(), x.get(), MPFR_RNDN);
  return r;
}

TEST(Ode, TaylorCoefficientsOfExp) {
  ode::Integrator<1> integ([](const auto& u) { return std::array{u[0]}; });
  const auto c = integ.taylor(ode::Box<1>{Interval(1.0)}, 12);
  ref::Big fact(1.0);
  for (int k = 0; k <= 12; ++k) {
    if (k > 0) fact = fact * ref::Big(static_cast<double>(k));
    EXPECT_TRUE(ref::inside(ref::Big(1.0) / fact, c[k][0])) << k;
  }
}

// Every operation of the tape (+, -, *, /, sqr, sqrt, exp, log, tanh, log_cosh, atanh, with
// constants on either side) against ovm::Jet: the solution's Taylor coefficients from the
// tape replay and from jets (x_{k+1} = F(x)_k / (k + 1), one jet evaluation per order)
// must intersect, and the replay must be about as tight as the jets.
TEST(Ode, TapeReplayAgreesWithJets) {
  auto field = [](const auto& u) {
    using ovm::log_cosh, ovm::sqr;  // for the double reference
    const auto x = u[0];
    return std::array{tanh(x) + exp(x) / (1.0 + sqr(x)) - log_cosh(x) * 0.5 + sqrt(2.0 + x * x) -
                      log(3.0 - x) + atanh(x / 4.0) - 2.0 / (x + 5.0)};
  };
  const int n = 14;
  ode::Integrator<1> integ(field);
  const Interval x0 = Interval::from_decimal("0.3");
  const auto c = integ.taylor(ode::Box<1>{x0}, n);
  ovm::Jet<Interval> x(x0, n);
  for (int k = 0; k < n; ++k) {
    const ovm::Jet<Interval> fx = field(std::array{x})[0];
    x[k + 1] = fx[k] / static_cast<double>(k + 1);
  }
  for (int k = 0; k <= n; ++k) {
    EXPECT_TRUE(c[k][0].overlaps(x[k])) << k;
    EXPECT_LE(c[k][0].width(), 4 * x[k].width() + 1e-15) << k;  // as tight as the jets
  }
}

// The same field from a box: the Jacobians (Grad replay of every operation) drive Lohner's
// method; the references from both ends of the box lie in the end enclosure.
TEST(Ode, BoxThroughEveryOperation) {
  auto field = [](const auto& u) {
    using ovm::log_cosh, ovm::sqr;  // for the double reference
    const auto x = u[0];
    return std::array{tanh(x) + exp(x) / (1.0 + sqr(x)) - log_cosh(x) * 0.5 + sqrt(2.0 + x * x) -
                      log(3.0 - x) + atanh(x / 4.0) - 2.0 / (x + 5.0)};
  };
  ode::Integrator<1> integ(field);
  const auto r = integ.integrate({Interval(0.3 - 1e-6, 0.3 + 1e-6)}, 0.0, 0.5);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  for (double x0 : {0.3 - 1e-6, 0.3 + 1e-6}) {
    const auto ref = ode::odeint_reference<1>(field, {x0}, 0.0, {0.5});
    EXPECT_TRUE((r.end[0] + Interval(-1e-12, 1e-12)).contains(ref[0].x[0])) << x0;
  }
  // The flow spreads the box by its derivative; the enclosure adds less than 1e-4 of that.
  const double spread = ode::odeint_reference<1>(field, {0.3 + 1e-6}, 0.0, {0.5})[0].x[0] -
                        ode::odeint_reference<1>(field, {0.3 - 1e-6}, 0.0, {0.5})[0].x[0];
  EXPECT_LT(r.end[0].width(), spread * (1 + 1e-4));
}

TEST(Ode, ExpContainsEAtOne) {
  ode::Integrator<1> integ([](const auto& u) { return std::array{u[0]}; });
  const auto r = integ.integrate({Interval(1.0)}, 0.0, 1.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  EXPECT_EQ(r.t_reached, 1.0);
  EXPECT_TRUE(ref::inside(ref::exp(ref::Big(1.0)), r.end[0])) << ovm::fmt_interval(r.end[0]);
  EXPECT_LT(r.end[0].width(), 4e-15);
}

TEST(Ode, BoxOfInitialValuesIsMappedTightly) {
  ode::Integrator<1> integ([](const auto& u) { return std::array{u[0]}; });
  const auto r = integ.integrate({Interval(1.0 - 1e-3, 1.0 + 1e-3)}, 0.0, 1.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  const ref::Big e = ref::exp(ref::Big(1.0));
  EXPECT_TRUE(ref::inside(e * ref::Big(1.0 - 1e-3), r.end[0]));
  EXPECT_TRUE(ref::inside(e * ref::Big(1.0 + 1e-3), r.end[0]));
  EXPECT_LT(r.end[0].width(), 2e-3 * std::exp(1.0) * (1 + 1e-12));
}

TEST(Ode, LinearOscillatorContainsExactSolution) {
  ode::Integrator<2> integ([](const auto& u) { return std::array{u[1], -u[0]}; });
  const auto r = integ.integrate({Interval(1.0), Interval(0.0)}, 0.0, 10.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  for (const auto& s : r.steps) {
    const ref::Big t(s.t.hi());
    EXPECT_TRUE(ref::inside(cos_big(t), s.end[0])) << s.t.hi();
    EXPECT_TRUE(ref::inside(-sin_big(t), s.end[1])) << s.t.hi();
  }
  EXPECT_LT(r.max_end_width(), 1e-13);
}

// phi' = -phi^2/(phi^2 + 1), phi(-2) = 1 (the barrier ODE with alpha = beta = 1):
// phi - 1/phi = -2 - y, so phi(y) = ((-2 - y) + sqrt((-2 - y)^2 + 4))/2.
TEST(Ode, BarrierOdeContainsClosedForm) {
  ode::Integrator<1> integ([](const auto& u) {
    const auto p2 = sqr(u[0]);
    return std::array{-p2 / (p2 + 1.0)};
  });
  const auto r = integ.integrate({Interval(1.0)}, -2.0, 2.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  ASSERT_GT(r.steps.size(), 2u);
  for (const auto& s : r.steps) {
    const ref::Big w = ref::Big(-2.0) - ref::Big(s.t.hi());
    const ref::Big exact = (w + ref::sqrt(w * w + ref::Big(4.0))) / ref::Big(2.0);
    EXPECT_TRUE(ref::inside(exact, s.end[0])) << s.t.hi();
  }
  EXPECT_TRUE(ref::inside(ref::sqrt(ref::Big(5.0)) - ref::Big(2.0), r.end[0]));
  EXPECT_LT(r.end[0].width(), 4e-15);
}

// The car-following flow B (E:B_dynamic) with alpha = beta = d = v0 = 1 from (1, -1): the
// Odeint reference lies inside every step's enclosure, and within its own error of the end.
TEST(Ode, OdeintReferenceInsideEveryStep) {
  const auto p = ovm::make_params<Interval>(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  const auto pd = ovm::midpoint(p);
  ode::Options opt;
  opt.positive = {0};
  opt.names = {"x", "y"};
  ode::Integrator<2> integ([&](const auto& u) { return ovm::B(p, u[0], u[1]); }, opt);
  for (double rad : {0.0, 1e-6}) {
    const auto r =
        integ.integrate({Interval(1 - rad, 1 + rad), Interval(-1 - rad, -1 + rad)}, 0.0, 20.0);
    ASSERT_TRUE(r.ok) << r.diagnostic;
    for (double cx : {-rad, rad}) {
      for (double cy : {-rad, rad}) {
        std::vector<double> times;
        for (const auto& s : r.steps) {
          times.push_back(s.t.lo() + 0.25 * (s.t.hi() - s.t.lo()));
          times.push_back(s.t.lo() + 0.75 * (s.t.hi() - s.t.lo()));
          times.push_back(s.t.hi());
        }
        const auto ref = ode::odeint_reference<2>(
            [&](const auto& u) { return ovm::B(pd, u[0], u[1]); }, {1 + cx, -1 + cy}, 0.0, times);
        for (std::size_t i = 0; i < r.steps.size(); ++i) {
          for (int j = 0; j < 3; ++j) {
            const auto& x = ref[3 * i + j].x;
            EXPECT_TRUE(r.steps[i].enclosure[0].contains(x[0]) &&
                        r.steps[i].enclosure[1].contains(x[1]))
                << "step " << i;
          }
          // The reference's own global error is far below 1e-11 here.
          const auto& x = ref[3 * i + 2].x;
          EXPECT_TRUE((r.steps[i].end[0] + Interval(-1e-11, 1e-11)).contains(x[0]));
          EXPECT_TRUE((r.steps[i].end[1] + Interval(-1e-11, 1e-11)).contains(x[1]));
        }
      }
    }
    EXPECT_LT(r.max_end_width(), rad == 0 ? 1e-13 : 1e-10);
  }
}

TEST(Ode, StepReachingZeroIsRejectedWithDiagnostic) {
  ode::Options opt;
  opt.positive = {0};
  opt.names = {"x"};
  // x' = -1 from x = 1 reaches x = 0 at t = 1.
  ode::Integrator<1> integ([](const auto& u) { return std::array{0.0 * u[0] - 1.0}; }, opt);
  const auto r = integ.integrate({Interval(1.0)}, 0.0, 2.0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.diagnostic.find("x <= 0"), std::string::npos) << r.diagnostic;
  EXPECT_NE(r.diagnostic.find("cannot continue from t = "), std::string::npos);
  EXPECT_LE(r.t_reached, 1.0);
  EXPECT_GT(r.t_reached, 0.99);
  for (const auto& s : r.steps) EXPECT_GT(s.enclosure[0].lo(), 0.0);
}

// The close call x0 = 0.1, y0 = -10: x dips towards 0 (to about 0.05) but never reaches it;
// steps whose enclosure would reach x <= 0 are rejected and retried smaller, and the
// integration succeeds with every enclosure in x > 0 and the reference inside.
TEST(Ode, CloseCallIsIntegratedInsideTheStateSpace) {
  const auto p = ovm::make_params<Interval>(1.0, 1.0, 1.0, 1.0, 0.1, -10.0);
  const auto pd = ovm::midpoint(p);
  ode::Options opt;
  opt.positive = {0};
  opt.names = {"x", "y"};
  ode::Integrator<2> integ([&](const auto& u) { return ovm::B(p, u[0], u[1]); }, opt);
  const auto r = integ.integrate({Interval(0.1), Interval(-10.0)}, 0.0, 5.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  double min_x = 1.0;
  std::vector<double> times;
  for (const auto& s : r.steps) {
    EXPECT_GT(s.enclosure[0].lo(), 0.0);
    min_x = std::fmin(min_x, s.enclosure[0].lo());
    times.push_back(s.t.lo() + 0.5 * (s.t.hi() - s.t.lo()));
  }
  EXPECT_LT(min_x, 0.07);
  const auto ref = ode::odeint_reference<2>([&](const auto& u) { return ovm::B(pd, u[0], u[1]); },
                                            {0.1, -10.0}, 0.0, times);
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    EXPECT_TRUE(r.steps[i].enclosure[0].contains(ref[i].x[0]) &&
                r.steps[i].enclosure[1].contains(ref[i].x[1]))
        << i;
  }
}

TEST(Ode, SingularityGivesDiagnosticNotAbort) {
  // x' = -1/x from x = 1: x = sqrt(1 - 2t) dies at t = 1/2.
  ode::Integrator<1> integ([](const auto& u) { return std::array{-1.0 / u[0]}; });
  ode::Result<1> r;
  ASSERT_NO_THROW(r = integ.integrate({Interval(1.0)}, 0.0, 1.0));
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.diagnostic.empty());
  EXPECT_LE(r.t_reached, 0.5);
  for (const auto& s : r.steps) {
    const ref::Big exact = ref::sqrt(ref::Big(1.0) - ref::Big(2.0) * ref::Big(s.t.hi()));
    EXPECT_TRUE(ref::inside(exact, s.end[0]));
  }
}

TEST(Ode, OptionsAreHonoured) {
  ode::Options opt;
  opt.order = 8;
  opt.h_max = 0.125;
  ode::Integrator<1> integ([](const auto& u) { return std::array{u[0]}; }, opt);
  const auto r = integ.integrate({Interval(1.0)}, 0.0, 1.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  EXPECT_GE(r.steps.size(), 8u);
  for (const auto& s : r.steps) {
    EXPECT_EQ(s.order, 8);
    EXPECT_LE(s.t.hi() - s.t.lo(), 0.125);
  }
  EXPECT_TRUE(ref::inside(ref::exp(ref::Big(1.0)), r.end[0]));
}

TEST(Ode, ParameterBoxEnclosesEveryParameter) {
  // x' = a x with a in [0.9, 1.1]: x(1) in [e^0.9, e^1.1].
  const Interval a(0.9, 1.1);
  ode::Integrator<1> integ([&](const auto& u) { return std::array{a * u[0]}; });
  const auto r = integ.integrate({Interval(1.0)}, 0.0, 1.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  EXPECT_TRUE(ref::inside(ref::exp(ref::Big(0.9)), r.end[0]));
  EXPECT_TRUE(ref::inside(ref::exp(ref::Big(1.1)), r.end[0]));
}

}  // namespace
