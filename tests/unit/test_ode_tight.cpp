// The tight enclosures of the validated integrator (ode.hpp: the Taylor increment kept apart
// from x_hat, so that no step rounds at the magnitude of the state) against a 256-bit Taylor
// reference trajectory (mpfr_flow_ref.hpp) and the barrier ODE's closed form, at every step end
// and inside every step; and the test's teeth: an enclosure without the Lagrange remainder, or
// the tight one shrunk, misses the reference.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cstdio>
#include <vector>

#include "mpfr_flow_ref.hpp"
#include "mpfr_ref.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/ode.hpp"

namespace {

using ovm::Interval;
namespace ode = ovm::ode;

ode::Integrator<2> flow_integrator(double x0, double y0, ode::Options opt = {}) {
  const auto p = ovm::make_params<Interval>(1.0, 1.0, 1.0, 1.0, x0, y0);
  opt.positive = {0};
  opt.names = {"x", "y"};
  return ode::Integrator<2>([p](const auto& u) { return ovm::B(p, u[0], u[1]); }, opt);
}

// Three times inside each step and its end, in order.
std::vector<ref::Big> sample_times(const std::vector<ode::Step<2>>& steps) {
  std::vector<ref::Big> times;
  for (const auto& s : steps) {
    const ref::Big a(s.t.lo()), b(s.t.hi());
    for (double f : {0.25, 0.5, 0.75}) times.push_back(a + ref::Big(f) * (b - a));
    times.push_back(b);
  }
  return times;
}

// Every step's enclosure contains the reference at its three inner times, every end box at
// the step's end. Returns the number of checks.
int expect_contains_reference(const ode::Result<2>& r, double x0, double y0) {
  const auto ref =
      ref::flow_reference(ref::Big(x0), ref::Big(y0), ref::Big(0.0), sample_times(r.steps));
  EXPECT_EQ(ref.size(), 4 * r.steps.size());
  int checks = 0;
  for (std::size_t i = 0; i < r.steps.size() && 4 * i + 3 < ref.size(); ++i) {
    for (int f = 0; f < 3; ++f) {
      const auto& q = ref[4 * i + f];
      EXPECT_TRUE(ref::inside(q.x, r.steps[i].enclosure[0]) &&
                  ref::inside(q.y, r.steps[i].enclosure[1]))
          << "step " << i << " inside, t = " << ref::str(q.t);
      ++checks;
    }
    const auto& q = ref[4 * i + 3];
    EXPECT_TRUE(ref::inside(q.x, r.steps[i].end[0]) && ref::inside(q.y, r.steps[i].end[1]))
        << "step " << i << " end, t = " << ref::str(q.t) << ": " << ref::str(q.x) << ", "
        << ref::str(q.y) << " vs " << ode::format_box<2>(r.steps[i].end);
    ++checks;
  }
  return checks;
}

TEST(OdeTight, DefaultStartContainsTheReferenceAtEveryStep) {
  const auto integ = flow_integrator(1.0, -1.0);
  const auto r = integ.integrate({Interval(1.0), Interval(-1.0)}, 0.0, 20.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  EXPECT_GT(expect_contains_reference(r, 1.0, -1.0), 100);
  // Tighter than the tightest anchor of issue 8 (3.55e-15 at t = 20).
  EXPECT_LT(r.max_end_width(), 3.55e-15);
}

TEST(OdeTight, NearCollisionStartContainsTheReferenceAtEveryStep) {
  const auto integ = flow_integrator(0.1, -10.0);
  const auto r = integ.integrate({Interval(0.1), Interval(-10.0)}, 0.0, 5.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  EXPECT_GT(expect_contains_reference(r, 0.1, -10.0), 100);
}

// phi' = -phi^2/(phi^2 + 1), phi(-2) = 1: phi(y) = ((-2 - y) + sqrt((-2 - y)^2 + 4))/2.
TEST(OdeTight, BarrierContainsTheClosedFormInsideAndAtTheEndOfEveryStep) {
  const ode::Integrator<1> integ([](const auto& u) {
    const auto p2 = sqr(u[0]);
    return std::array{-p2 / (p2 + 1.0)};
  });
  const auto r = integ.integrate({Interval(1.0)}, -2.0, 2.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  auto exact = [](const ref::Big& y) {
    const ref::Big w = ref::Big(-2.0) - y;
    return (w + ref::sqrt(w * w + ref::Big(4.0))) / ref::Big(2.0);
  };
  for (const auto& s : r.steps) {
    const ref::Big a(s.t.lo()), b(s.t.hi());
    for (double f : {0.1, 0.3, 0.5, 0.7, 0.9}) {
      EXPECT_TRUE(ref::inside(exact(a + ref::Big(f) * (b - a)), s.enclosure[0])) << s.t.lo();
    }
    EXPECT_TRUE(ref::inside(exact(b), s.end[0])) << s.t.hi();
  }
  // Tighter than the tightest anchor of issue 8 (9.7e-16 at y = 2).
  EXPECT_LT(r.end[0].width(), 9.7e-16);
}

// A tight interval around a 256-bit number.
Interval around(const ref::Big& v) {
  return Interval(mpfr_get_d(v.get(), MPFR_RNDD), mpfr_get_d(v.get(), MPFR_RNDU));
}

// The teeth. At order 4 and tol 1e-6 the Lagrange remainder c_5(Y) h^5 is the bulk of each
// step's error. From the reference at each step's start (a box of a few ulps), the Taylor
// polynomial of the step with the remainder over the step's a-priori enclosure Y contains the
// reference at the step's end; without it, it misses at most step ends.
TEST(OdeTight, EnclosureWithoutTheRemainderMissesTheReference) {
  ode::Options opt;
  opt.order = 4;
  opt.tol = 1e-6;
  const int n = opt.order;
  const auto integ = flow_integrator(1.0, -1.0, opt);
  const auto r = integ.integrate({Interval(1.0), Interval(-1.0)}, 0.0, 20.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  EXPECT_GT(expect_contains_reference(r, 1.0, -1.0), 20);
  std::vector<ref::Big> times;
  for (const auto& s : r.steps) {
    times.emplace_back(s.t.lo());
    times.emplace_back(s.t.hi());
  }
  const auto ref = ref::flow_reference(ref::Big(1.0), ref::Big(-1.0), ref::Big(0.0), times);
  ASSERT_EQ(ref.size(), 2 * r.steps.size());
  std::size_t missed = 0;
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const ode::Step<2>& st = r.steps[i];
    const auto c = integ.taylor({around(ref[2 * i].x), around(ref[2 * i].y)}, n);
    const auto rem = integ.taylor(st.enclosure, n + 1)[n + 1];
    const Interval h = Interval(st.t.hi()) - Interval(st.t.lo());
    Interval hp(1.0);
    for (int k = 0; k <= n; ++k) hp = hp * h;
    bool poly_in = true, full_in = true;
    for (int j = 0; j < 2; ++j) {
      Interval acc = c[n][j];
      for (int k = n - 1; k >= 0; --k) acc = acc * h + c[k][j];
      const ref::Big& v = j == 0 ? ref[2 * i + 1].x : ref[2 * i + 1].y;
      poly_in = poly_in && ref::inside(v, acc);
      full_in = full_in && ref::inside(v, acc + rem[j] * hp);
    }
    EXPECT_TRUE(full_in) << "step " << i;
    if (!poly_in) ++missed;
  }
  EXPECT_GT(missed, r.steps.size() / 2) << missed << " of " << r.steps.size();
  std::printf("remainder omitted: %zu of %zu step ends missed\n", missed, r.steps.size());
}

// The reference resolves the tight enclosures: each end box shrunk by a quarter of its width
// on both sides misses it somewhere along the default trajectory.
TEST(OdeTight, ShrunkTightEnclosureMissesTheReference) {
  const auto integ = flow_integrator(1.0, -1.0);
  const auto r = integ.integrate({Interval(1.0), Interval(-1.0)}, 0.0, 20.0);
  ASSERT_TRUE(r.ok) << r.diagnostic;
  std::vector<ref::Big> ends;
  for (const auto& s : r.steps) ends.emplace_back(s.t.hi());
  const auto ref = ref::flow_reference(ref::Big(1.0), ref::Big(-1.0), ref::Big(0.0), ends);
  ASSERT_EQ(ref.size(), r.steps.size());
  std::size_t missed = 0;
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    ode::Box<2> shrunk;
    for (int j = 0; j < 2; ++j) {
      const Interval& e = r.steps[i].end[j];
      const double q = e.width() / 4;
      shrunk[j] = Interval(e.lo() + q, e.hi() - q);
    }
    if (!ref::inside(ref[i].x, shrunk[0]) || !ref::inside(ref[i].y, shrunk[1])) ++missed;
  }
  EXPECT_GT(missed, 0u);
}

}  // namespace
