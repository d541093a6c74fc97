// Shared by the SDE tests: a path configuration from its few free choices, and the bits of a
// double (results are compared bit for bit).
#pragma once

#include <cstdint>
#include <cstring>

#include "ovm/simulation/sde.hpp"

namespace ovm::test {

inline sde::Config sde_config(const Params<double>& p, sde::Scheme s, double eps, double dt,
                              std::int64_t steps, std::uint64_t seed) {
  sde::Config c;
  c.p = p;
  c.scheme = s;
  c.eps = eps;
  c.dt = dt;
  c.steps = steps;
  c.seed = seed;
  c.levels = sde::default_levels(p);
  return c;
}

inline std::uint64_t bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

}  // namespace ovm::test
