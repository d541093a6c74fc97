// Standard normals from 64 random bits each, by the ziggurat (the path simulation's increments).
// The law is exact up to the rounding of the layer table; every operation is IEEE or from
// simd_math.hpp, so the normals are the same bits on every machine and pair variant.
#pragma once

#include <bit>
#include <cstdint>

#include "ovm/arithmetic/simd_dispatch.hpp"
#include "ovm/simulation/rng.hpp"

namespace ovm {

// The ziggurat of Marsaglia and Tsang (2000) for the standard normal, with 256 layers of equal
// area v under f(x) = exp(-x^2/2): layer 0 is the rectangle [0, x_0) x [0, f(r)) with
// x_0 = v / f(r) and x_1 = r (its part beyond r stands for the tail x > r), layer i >= 1 the
// rectangle [0, x_i) x [f(x_i), f(x_{i+1})), x_256 = 0. A uniform point of a uniformly chosen
// layer is below f (accept) or is rejected; the method's speed comes from accepting
// x < x_{i+1} at once (98.5% of draws).
class Ziggurat {
 public:
  static constexpr int kLayers = 256;
  static const Ziggurat& instance();

  // The standard normal z_j of a path from the 64 random bits w of its normal stream s: bits
  // 0-7 the layer, bit 8 the sign, bits 12-63 the uniform; a draw that is not accepted at once
  // goes on with the blocks j 2^20 + k, k = 0, 1, ..., of s's stream normal_tail.
  double sample(std::uint64_t w, const PhiloxStream& s, std::uint64_t j) const {
    const std::uint64_t i = w & 0xff;
    const double x = PhiloxStream::to_open_unit(w) * x_[i];
    if (x < x_[i + 1]) [[likely]]
      return with_sign(x, w);
    return rejected(static_cast<int>(i), x, w, s, j);
  }
  // z[j][l] = sample(words[j][l], s[l], j0 + j) for the rows j < rows and the lanes
  // l < kAcross (the paths of PhiloxStream::blocks_across, s[l] their streams), a hardware
  // vector of isa's pairs (simd_dispatch.hpp; automatic: the widest the CPU has) at a time, the
  // same bits whichever; the draws not accepted at once go through sample().
  static constexpr int kAcross = PhiloxStream::kAcross;
  void sample_across(const std::uint64_t (*words)[kAcross], int rows, double (*z)[kAcross],
                     const PhiloxStream* s, std::uint64_t j0,
                     simd::Isa isa = simd::Isa::automatic) const;

 private:
  Ziggurat();
  [[gnu::noinline]] double rejected(int i, double x, std::uint64_t w, const PhiloxStream& s,
                                    std::uint64_t j) const;
  // x >= 0 with the sign of bit 8 of w.
  static double with_sign(double x, std::uint64_t w) {
    return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) | (w & 0x100) << 55);
  }

  double x_[kLayers + 1], f_[kLayers + 1], r_;
};

}  // namespace ovm
