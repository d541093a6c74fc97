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

std::vector<double> draws(std::uint64_t seed, int blocks) {
  const ovm::PhiloxStream s(seed, 7);
  const ovm::Ziggurat& zig = ovm::Ziggurat::instance();
  std::vector<std::uint64_t> words(2 * static_cast<std::size_t>(blocks));
  std::vector<double> z(words.size());
  s.blocks(ovm::StreamTag::normal, 0, blocks, words.data());
  zig.sample_all(words.data(), static_cast<int>(words.size()), z.data(), s, 0);
  return z;
}

TEST(Ziggurat, VectorisedSamplerGivesTheScalarBits) {
  const ovm::PhiloxStream s(99, 3);
  const ovm::Ziggurat& zig = ovm::Ziggurat::instance();
  rnd::Args g(5);
  std::vector<std::uint64_t> words(4096);
  for (std::size_t j = 0; j < words.size(); ++j) {
    words[j] = g.bits();
    if (j % 5 == 0) words[j] &= ~std::uint64_t{0xff};        // layer 0: the tail and its base
    if (j % 7 == 0) words[j] |= std::uint64_t{0xfff} << 52;  // a uniform near 1: rejections
  }
  std::vector<double> z(words.size());
  zig.sample_all(words.data(), static_cast<int>(words.size()), z.data(), s, 1000);
  int mismatches = 0;
  for (std::size_t j = 0; j < words.size(); ++j) {
    const double e = zig.sample(words[j], s, 1000 + j);
    if (std::bit_cast<std::uint64_t>(e) != std::bit_cast<std::uint64_t>(z[j])) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
}

// Kolmogorov-Smirnov against Phi: sqrt(n) D < 1.95 (the 0.1% critical value) on n = 2^22.
TEST(Ziggurat, LawIsStandardNormal) {
  std::vector<double> z = draws(20261212, 1 << 21);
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
