// Deterministic random arguments for the soundness suites: doubles of every magnitude
// (subnormals and the extremes of the range included), points a few ulps from a domain edge,
// and intervals of every width. The generator is a fixed-seed std::mt19937_64, whose output
// sequence the C++ standard specifies, and every derived draw is computed here from its raw
// bits, so a run is reproducible on every platform.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "ovm/arithmetic/interval.hpp"

namespace rnd {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// x moved k ulps (k may be negative) along the doubles.
inline double ulps(double x, int k) {
  for (; k > 0; --k) x = std::nextafter(x, kInf);
  for (; k < 0; ++k) x = std::nextafter(x, -kInf);
  return x;
}

class Args {
 public:
  explicit Args(std::uint64_t seed) : eng_(seed) {}

  std::uint64_t bits() { return eng_(); }
  // Uniform integer in [0, n), n >= 1 (rejection sampling: no modulo bias).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit =
        std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
    std::uint64_t b;
    do b = eng_();
    while (b >= limit);
    return b % n;
  }
  // Uniform integer in [lo, hi].
  int between(int lo, int hi) {
    return lo + static_cast<int>(below(static_cast<std::uint64_t>(hi - lo) + 1));
  }
  bool coin() { return (eng_() >> 63) != 0; }
  // True with probability p.
  bool chance(double p) { return unit() < p; }
  // Uniform in [0, 1) with 53 random bits.
  double unit() { return static_cast<double>(eng_() >> 11) * 0x1p-53; }
  double sign() { return coin() ? 1.0 : -1.0; }

  // A uniformly random bit pattern that is a finite double: every binade equally likely.
  double any_finite() {
    for (;;) {
      const double x = std::bit_cast<double>(eng_());
      if (std::isfinite(x)) return x;
    }
  }
  // A nonzero subnormal of random sign and random mantissa.
  double subnormal() {
    const std::uint64_t mant = 1 + below((std::uint64_t{1} << 52) - 1);
    return sign() * std::bit_cast<double>(mant);
  }
  // m * 2^e with a random 53-bit mantissa m in [1, 2) and e uniform in [emin, emax];
  // exponents below -1022 give subnormals (rounded to nearest), above 1023 overflow to inf.
  double magnitude(int emin, int emax) {
    const double m = 1.0 + unit();
    return std::ldexp(m, between(emin, emax));
  }
  double signed_magnitude(int emin, int emax) { return sign() * magnitude(emin, emax); }
  // c moved by a few ulps, or by a relative (or, for c = 0, absolute) offset 2^-e.
  double near(double c) {
    switch (below(3)) {
      case 0:
        return ulps(c, between(-16, 16));
      case 1: {
        const double scale = c == 0 ? 1.0 : std::fabs(c);
        return c + sign() * scale * magnitude(-60, -1);
      }
      default:
        return c + sign() * magnitude(-1074, -20);
    }
  }
  // x or a double between x and y (inclusive), for x <= y finite.
  double inside(double x, double y) {
    if (x == y) return x;
    const double t = unit();
    const double m = x + t * (y - x);
    if (std::isfinite(m)) return std::fmin(std::fmax(m, x), y);
    return std::fmin(std::fmax(x * (1 - t) + y * t, x), y);
  }

 private:
  std::mt19937_64 eng_;
};

// The interval [min(x, y), max(x, y)].
inline ovm::Interval sorted(double x, double y) {
  return x <= y ? ovm::Interval(x, y) : ovm::Interval(y, x);
}

inline std::string show(const ovm::Interval& x) {
  std::string s("[");
  s += ovm::hex(x.lo());
  s += ", ";
  s += ovm::hex(x.hi());
  s += "]";
  return s;
}

}  // namespace rnd
