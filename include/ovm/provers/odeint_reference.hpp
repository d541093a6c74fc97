// A non-rigorous floating-point reference for the validated integrator: Boost.Odeint's
// controlled Runge-Kutta-Fehlberg 7(8) stepper at tight tolerances, driven by the same
// templated vector field (instantiated on double). Used by tests: every validated enclosure
// must contain it.
#pragma once

#include <array>
#include <vector>

// Odeint's steppers copy members that they initialise lazily; GCC warns inside Boost.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/numeric/odeint.hpp>
#pragma GCC diagnostic pop

namespace ovm::ode {

template <int N>
struct ReferencePoint {
  double t;
  std::array<double, N> x;
};

// The reference solution of u' = F(u), u(t0) = x0, at each of the times (ascending, >= t0).
template <int N, class F>
std::vector<ReferencePoint<N>> odeint_reference(F&& field, const std::array<double, N>& x0,
                                                double t0, const std::vector<double>& times,
                                                double abs_tol = 1e-15, double rel_tol = 1e-15) {
  namespace odeint = boost::numeric::odeint;
  using State = std::array<double, N>;
  auto rhs = [&](const State& u, State& du, double /*t*/) { du = field(u); };
  auto stepper = odeint::make_controlled(abs_tol, rel_tol, odeint::runge_kutta_fehlberg78<State>());
  std::vector<ReferencePoint<N>> out;
  State u = x0;
  double t = t0;
  for (double target : times) {
    if (target > t) {
      odeint::integrate_adaptive(stepper, rhs, u, t, target, (target - t) / 16.0);
      t = target;
    }
    out.push_back({t, u});
  }
  return out;
}

}  // namespace ovm::ode
