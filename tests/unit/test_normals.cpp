// The ziggurat normals (normals.hpp): the vectorised sampler gives sample()'s bits for every
// word, and the law is the standard normal (Kolmogorov-Smirnov on 4 million draws, and the
// tails, where the rectangles, the wedges and Marsaglia's tail algorithm each matter).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "ovm/simulation/normals.hpp"
#include "ovm/simulation/rng.hpp"
#include "random_args.hpp"

namespace {

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

constexpr int kAcross = ovm::Ziggurat::kAcross;

// The draws of the paths 7, ..., 7 + kAcross - 1, `blocks` Philox blocks each.
std::vector<double> draws(std::uint64_t seed, int blocks) {
  std::vector<ovm::PhiloxStream> s;
  for (int l = 0; l < kAcross; ++l) s.emplace_back(seed, 7 + l);
  const ovm::Ziggurat& zig = ovm::Ziggurat::instance();
  std::vector<std::uint64_t> words(2 * static_cast<std::size_t>(blocks) * kAcross);
  std::vector<double> z(words.size());
  auto* w = reinterpret_cast<std::uint64_t(*)[kAcross]>(words.data());
  s[0].blocks_across(ovm::StreamTag::normal, 0, blocks, w);
  zig.sample_across(w, 2 * blocks, reinterpret_cast<double(*)[kAcross]>(z.data()), s.data(), 0);
  return z;
}

// On every instruction set (where the CPU has it).
TEST(Ziggurat, VectorisedSamplerGivesTheScalarBits) {
  std::vector<ovm::PhiloxStream> s;
  for (int l = 0; l < kAcross; ++l) s.emplace_back(99, 3 + l);
  const ovm::Ziggurat& zig = ovm::Ziggurat::instance();
  rnd::Args g(5);
  constexpr int kRows = 300;
  std::uint64_t words[kRows][kAcross];
  for (int j = 0; j < kRows; ++j) {
    for (int l = 0; l < kAcross; ++l) {
      std::uint64_t& w = words[j][l];
      w = g.bits();
      if ((j + l) % 5 == 0) w &= ~std::uint64_t{0xff};        // layer 0: the tail and its base
      if ((j + l) % 7 == 0) w |= std::uint64_t{0xfff} << 52;  // a uniform near 1: rejections
    }
  }
  using ovm::simd::Isa;
  for (Isa isa : {Isa::generic, Isa::avx2, Isa::avx512}) {
    double z[kRows][kAcross];
    zig.sample_across(words, kRows, z, s.data(), 1000, isa);
    int mismatches = 0;
    for (int j = 0; j < kRows; ++j) {
      for (int l = 0; l < kAcross; ++l) {
        const double e = zig.sample(words[j][l], s[l], 1000 + static_cast<std::uint64_t>(j));
        if (std::bit_cast<std::uint64_t>(e) != std::bit_cast<std::uint64_t>(z[j][l])) ++mismatches;
      }
    }
    EXPECT_EQ(mismatches, 0) << ovm::simd::isa_name(isa);
  }
}

// Kolmogorov-Smirnov against Phi: sqrt(n) D < 1.95 (the 0.1% critical value) on n = 2^22.
TEST(Ziggurat, LawIsStandardNormal) {
  std::vector<double> z = draws(20261212, (1 << 21) / kAcross);
  const double n = static_cast<double>(z.size());
  std::sort(z.begin(), z.end());
  double d = 0;
  for (std::size_t i = 0; i < z.size(); ++i) {
    const double f = normal_cdf(z[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  std::printf("Kolmogorov-Smirnov: sqrt(n) D = %.3f\n", std::sqrt(n) * d);
  EXPECT_LT(std::sqrt(n) * d, 1.95);
  // The tails beyond the base strip (r = 3.65) and far out: binomial counts within 5 sigma.
  for (double t : {2.5, 3.0, 3.6541528853610092, 4.0, 4.5}) {
    const double p = 2 * normal_cdf(-t);
    const auto beyond =
        std::count_if(z.begin(), z.end(), [t](double x) { return std::abs(x) > t; });
    const double sigma = std::sqrt(n * p * (1 - p));
    EXPECT_LT(std::abs(static_cast<double>(beyond) - n * p), 5 * sigma)
        << "P(|z| > " << t << "): " << beyond << " draws, " << n * p << " expected";
  }
  // Symmetric: the sign bit is fair.
  const auto negative = std::count_if(z.begin(), z.end(), [](double x) { return x < 0; });
  EXPECT_LT(std::abs(static_cast<double>(negative) - n / 2), 5 * std::sqrt(n / 4));
}

// The tail algorithm on its own: a word of layer 0 whose uniform is the largest lands beyond
// r, so every such draw (one per index j) comes from Marsaglia's tail method; their law must be
// that of |Z| given |Z| > r (Kolmogorov-Smirnov on 200,000 draws).
TEST(Ziggurat, TailDrawsFollowTheConditionalLaw) {
  const ovm::PhiloxStream s(31, 4);
  const ovm::Ziggurat& zig = ovm::Ziggurat::instance();
  const double r = 3.6541528853610092;  // the base strip's edge for 256 layers
  const std::uint64_t word = ~std::uint64_t{0} << 12;
  std::vector<double> t;
  for (std::uint64_t j = 0; j < 200000; ++j) t.push_back(std::abs(zig.sample(word, s, j)));
  std::sort(t.begin(), t.end());
  ASSERT_GT(t.front(), r * (1 - 1e-12));
  const double n = static_cast<double>(t.size()), tail_r = normal_cdf(-r);
  double d = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double f = 1 - normal_cdf(-t[i]) / tail_r;
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  std::printf("tail Kolmogorov-Smirnov: sqrt(n) D = %.3f\n", std::sqrt(n) * d);
  EXPECT_LT(std::sqrt(n) * d, 1.95);
}

}  // namespace
