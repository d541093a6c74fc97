// The path kernel's variants (simd_dispatch.hpp): the AVX2 and AVX-512 kernels, chosen at run
// time, give every path the bits of the generic kernel (stopping times, minima, end states, whole
// grid trajectories), over several parameter sets, schemes and options, with paths that stop; and
// the choice of the variant (explicit, automatic, OVM_KERNEL) behaves as documented.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "ovm/arithmetic/simd_dispatch.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/sde.hpp"
#include "sde_config.hpp"

namespace {

using ovm::sde::Config;
using ovm::sde::PathResult;
using ovm::sde::Scheme;
using ovm::simd::Isa;

using ovm::test::bits;

// Every field, doubles compared as bits.
void expect_same(const PathResult& a, const PathResult& b, const std::string& where) {
  EXPECT_EQ(a.n_H, b.n_H) << where;
  EXPECT_EQ(a.n_D, b.n_D) << where;
  EXPECT_EQ(a.n_r, b.n_r) << where;
  EXPECT_EQ(a.n_agree, b.n_agree) << where;
  EXPECT_EQ(a.n_collision, b.n_collision) << where;
  EXPECT_EQ(bits(a.x_min), bits(b.x_min)) << where;
  EXPECT_EQ(bits(a.m_max), bits(b.m_max)) << where;
  EXPECT_EQ(bits(a.x_end), bits(b.x_end)) << where;
  EXPECT_EQ(bits(a.y_end), bits(b.y_end)) << where;
  EXPECT_EQ(bits(a.u_end), bits(b.u_end)) << where;
  EXPECT_EQ(bits(a.floor_slack), bits(b.floor_slack)) << where;
  EXPECT_EQ(a.floor_ok, b.floor_ok) << where;
}

struct Case {
  std::string name;
  Config c;
  std::uint64_t paths;
};

Config base(const ovm::Params<double>& p, Scheme s, double eps, double dt, std::int64_t steps) {
  return ovm::test::sde_config(p, s, eps, dt, steps, 11);
}

std::vector<Case> cases() {
  const ovm::Params<double> def = ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  // Another model point: other alpha, beta, d (not a power of two) and v0, a fast start.
  const ovm::Params<double> other = ovm::make_params(0.7, 2.5, 1.3, 0.45, 2.0, 1.5);
  std::vector<Case> v;
  v.push_back({"default eps 0.8", base(def, Scheme::xu, 0.8, 1e-3, 3000), 200});
  v.push_back({"default eps 2 (many tau^H)", base(def, Scheme::xu, 2.0, 1e-3, 2000), 150});
  Config near = base(def, Scheme::xu, 1.5, 5e-4, 3000);
  near.levels.x_near = 0.6;  // first X < r tracked too
  near.refine = 2;
  v.push_back({"default, r tracked, refine 2", near, 100});
  Config nobridge = base(other, Scheme::xu, 1.2, 1e-3, 2500);
  nobridge.bridge = false;
  v.push_back({"other point, no bridge", nobridge, 120});
  Config exact = base(other, Scheme::xu, 3.0, 1e-3, 1500);
  exact.screen_H = false;
  v.push_back({"other point, exact H every step", exact, 100});
  ovm::Params<double> stress = def;
  stress.x0 = 0.1;
  stress.y0 = -10;
  v.push_back({"naive from the stress start (collisions)",
               base(stress, Scheme::naive, 1.0, 5e-3, 400), 96});
  Config reg = base(def, Scheme::regularised, 4.0, 5e-4, 2000);
  reg.delta = ovm::delta_bar(def);
  reg.levels.agree_delta = reg.delta;
  v.push_back({"regularised (exits of agree_delta)", reg, 96});
  return v;
}

// Every path, with `wide` against generic.
void expect_generic_bits(Isa wide) {
  int stopped_H = 0, collided = 0, exited = 0, near = 0;
  for (const Case& k : cases()) {
    Config g = k.c, a = k.c;
    g.isa = Isa::generic;
    a.isa = wide;
    ASSERT_EQ(ovm::sde::resolve_kernel(g.isa), Isa::generic);
    ASSERT_EQ(ovm::sde::resolve_kernel(a.isa), wide);
    const auto rg = ovm::sde::simulate(g, k.paths, 2);
    const auto ra = ovm::sde::simulate(a, k.paths, 2);
    ASSERT_EQ(rg.size(), ra.size());
    for (std::size_t i = 0; i < rg.size(); ++i) {
      expect_same(rg[i], ra[i], k.name + ", path " + std::to_string(i));
      stopped_H += rg[i].n_H >= 1;
      collided += rg[i].n_collision >= 1;
      exited += rg[i].n_agree >= 1;
      near += rg[i].n_r >= 1;
    }
    // The whole grid of a few paths, including a packet that is not full.
    const auto tg = ovm::sde::trajectories(g, 3, 21), ta = ovm::sde::trajectories(a, 3, 21);
    ASSERT_EQ(tg.size(), ta.size());
    for (std::size_t i = 0; i < tg.size(); ++i) {
      ASSERT_EQ(tg[i].x.size(), ta[i].x.size()) << k.name;
      for (std::size_t n = 0; n < tg[i].x.size(); ++n) {
        ASSERT_EQ(bits(tg[i].x[n]), bits(ta[i].x[n])) << k.name << " path " << i << " step " << n;
        ASSERT_EQ(bits(tg[i].y[n]), bits(ta[i].y[n])) << k.name << " path " << i << " step " << n;
      }
      expect_same(tg[i].result, ta[i].result, k.name + ", trajectory " + std::to_string(i));
    }
  }
  // The comparison covered paths that stop in every way the kernel records.
  EXPECT_GT(stopped_H, 50);
  EXPECT_GT(collided, 10);
  EXPECT_GT(exited, 10);
  EXPECT_GT(near, 10);
}

TEST(KernelDispatch, Avx2GivesTheGenericBitsOnEveryPath) {
  if (!ovm::simd::isa_supported(Isa::avx2)) GTEST_SKIP() << "this CPU has no AVX2";
  expect_generic_bits(Isa::avx2);
}

TEST(KernelDispatch, Avx512GivesTheGenericBitsOnEveryPath) {
  if (!ovm::simd::isa_supported(Isa::avx512)) GTEST_SKIP() << "this CPU has no AVX-512";
  expect_generic_bits(Isa::avx512);
}

// The negative control: the comparison sees a one-bit difference (another seed changes paths).
TEST(KernelDispatch, TheComparisonSeesDifferentPaths) {
  Config a = cases()[0].c, b = a;
  b.seed = a.seed + 1;
  const auto ra = ovm::sde::simulate(a, 16, 1), rb = ovm::sde::simulate(b, 16, 1);
  int differ = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) differ += bits(ra[i].x_end) != bits(rb[i].x_end);
  EXPECT_EQ(differ, 16);
}

TEST(KernelDispatch, ChoiceOfTheVariant) {
  const bool avx2 = ovm::simd::isa_supported(Isa::avx2);
  const bool avx512 = ovm::simd::isa_supported(Isa::avx512);
  EXPECT_TRUE(ovm::simd::isa_supported(Isa::generic));
  EXPECT_EQ(ovm::simd::resolve_isa(Isa::generic), Isa::generic);
  // Automatic takes the widest the CPU has; a variant the CPU lacks falls back to generic.
  EXPECT_EQ(ovm::simd::resolve_isa(Isa::automatic),
            avx512 ? Isa::avx512 : (avx2 ? Isa::avx2 : Isa::generic));
  EXPECT_EQ(ovm::simd::resolve_isa(Isa::avx2), avx2 ? Isa::avx2 : Isa::generic);
  EXPECT_EQ(ovm::simd::resolve_isa(Isa::avx512), avx512 ? Isa::avx512 : Isa::generic);
  // OVM_KERNEL overrides automatic only.
  ASSERT_EQ(::setenv("OVM_KERNEL", "generic", 1), 0);
  EXPECT_EQ(ovm::sde::resolve_kernel(Isa::automatic), Isa::generic);
  EXPECT_EQ(ovm::sde::resolve_kernel(Isa::avx2), avx2 ? Isa::avx2 : Isa::generic);
  ASSERT_EQ(::setenv("OVM_KERNEL", "sse9", 1), 0);
  try {
    ovm::sde::resolve_kernel(Isa::automatic);
    ADD_FAILURE() << "OVM_KERNEL=sse9 was accepted";
  } catch (const ovm::BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("OVM_KERNEL=sse9"), std::string::npos) << e.what();
  }
  ASSERT_EQ(::unsetenv("OVM_KERNEL"), 0);
  EXPECT_EQ(ovm::sde::resolve_kernel(Isa::automatic), ovm::simd::resolve_isa(Isa::automatic));
  for (Isa i : {Isa::automatic, Isa::generic, Isa::avx2, Isa::avx512}) {
    EXPECT_EQ(ovm::sde::parse_isa(ovm::simd::isa_name(i)), i);
  }
  EXPECT_THROW(ovm::sde::parse_isa("AVX2"), ovm::BadInput);
}

}  // namespace
