#include "ovm/simulation/normals.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace ovm {

namespace {

long double f(long double x) {
  return std::exp(-x * x / 2);
}
// The area of a layer: r f(r) + int_r^inf f.
long double area(long double r) {
  return r * f(r) + std::sqrt(std::numbers::pi_v<long double> / 2) * std::erfc(r / std::sqrt(2.0L));
}
// Whether the layers built from r reach f = 1 before the 256th closes (then v is too large, and
// r must grow).
bool closes_early(long double r) {
  const long double v = area(r);
  long double x = r;
  for (int i = 1; i < Ziggurat::kLayers - 1; ++i) {
    const long double y = f(x) + v / x;
    if (y >= 1) return true;
    x = std::sqrt(-2.0L * std::log(y));
  }
  return f(x) + v / x > 1;
}

}  // namespace

const Ziggurat& Ziggurat::instance() {
  static const Ziggurat z;
  return z;
}

Ziggurat::Ziggurat() {
  // r solves "the layers close at the top": x_256 = 0, i.e. f(x_255) + v / x_255 = 1;
  // bisection in long double (the recursion loses digits).
  long double lo = 3.0L, hi = 4.0L;
  for (int it = 0; it < 200; ++it) {
    const long double r = (lo + hi) / 2;
    (closes_early(r) ? lo : hi) = r;
  }
  const long double r = (lo + hi) / 2, v = area(r);
  long double x = r;
  x_[0] = static_cast<double>(v / f(r));
  x_[1] = static_cast<double>(r);
  for (int i = 1; i < kLayers - 1; ++i) {
    x = std::sqrt(-2.0L * std::log(f(x) + v / x));
    x_[i + 1] = static_cast<double>(x);
  }
  x_[kLayers] = 0.0;
  for (int i = 0; i <= kLayers; ++i) f_[i] = simd::exp_lanes(-0.5 * x_[i] * x_[i]);
  f_[0] = 0.0;  // layer 0 starts at y = 0
  r_ = x_[1];
}

double Ziggurat::rejected(int i, double x, std::uint64_t w, const PhiloxStream& s,
                          std::uint64_t j) const {
  const auto more = [&s, j](std::uint64_t k) {
    return s.block(StreamTag::normal_tail, (j << 20) + k);
  };
  for (std::uint64_t k = 0;;) {
    if (i == 0) {  // the tail beyond r (Marsaglia 1964): r + t, t = -log(u1)/r, until accepted
      for (;; ++k) {
        const std::array<std::uint32_t, 4> b = more(k);
        const double t = -simd::log_lanes(PhiloxStream::to_open_unit(b[0], b[1])) / r_;
        if (-2.0 * simd::log_lanes(PhiloxStream::to_open_unit(b[2], b[3])) > t * t)
          return with_sign(r_ + t, w);
      }
    }
    const std::array<std::uint32_t, 4> b = more(k++);
    if (f_[i] + PhiloxStream::to_open_unit(b[0], b[1]) * (f_[i + 1] - f_[i]) <
        simd::exp_lanes(-0.5 * x * x)) {
      return with_sign(x, w);  // the wedge of layer i, below f
    }
    // Rejected: a new draw from the words 0, 1 of the next block.
    const std::array<std::uint32_t, 4> c = more(k++);
    w = PhiloxStream::join(c[0], c[1]);
    i = static_cast<int>(w & 0xff);
    x = PhiloxStream::to_open_unit(w) * x_[i];
    if (x < x_[i + 1]) return with_sign(x, w);
  }
}

}  // namespace ovm
