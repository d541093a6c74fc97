// The constants certificate against an independent computation of the closed forms in MPFR at
// 256 bits (tests/support/mpfr_ref), for point scenarios and a parameter box; and false claims.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <string>

#include "mpfr_ref.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/model/model.hpp"

namespace {

using Strings = std::array<std::string, 6>;  // alpha, beta, d, v0, x0, y0

ovm::Scenario scenario(const std::string& name, const Strings& lo, const Strings& hi) {
  nlohmann::json j = {{"name", name}};
  const auto& keys = ovm::param_names();
  for (std::size_t i = 0; i < 6; ++i) {
    j[keys[i]] = lo[i] == hi[i] ? nlohmann::json(lo[i]) : nlohmann::json::array({lo[i], hi[i]});
  }
  return ovm::parse_scenario(j);
}

ref::Big reference(const ref::Model& m, const std::string& name) {
  if (name == "x_inf") return m.x_inf();
  if (name == "h0") return m.h0();
  if (name == "ybar") return m.ybar();
  if (name == "xbar") return m.xbar();
  if (name == "x_dagger") return m.x_dagger();
  if (name == "phi_lower") return m.phi_lower();
  if (name == "varpi_dagger") return m.varpi_dagger();
  if (name == "delta_bar") return m.delta_bar();
  if (name == "f_sup") return ref::Big(1.0) / m.alpha;
  if (name == "fprime_bound_paper") return m.fprime_bound_paper();
  if (name == "fprime_sup") return m.fprime_sup();
  ADD_FAILURE() << "no reference for " << name;
  return ref::Big(0.0);
}

const Strings kDefault = {"1", "1", "1", "1", "1", "-1"};
const Strings kSlowFollower = {"0.5", "2", "1.5", "0.3", "0.4", "2.5"};
const Strings kFastLeader = {"3", "0.1", "0.7", "1.9", "5", "-0.3"};
const Strings kCloseCall = {"1.7", "0.35", "2.2", "0.75", "0.15", "-4.2"};

// Every constant of c holds the MPFR value at the 64 corners of [lo, hi] and at mid.
void expect_constants_at_corners_and_centre(const ovm::Certificate& c, const Strings& lo,
                                            const Strings& hi, const Strings& mid) {
  for (int corner = 0; corner <= 64; ++corner) {
    Strings s;
    for (int i = 0; i < 6; ++i) s[i] = corner == 64 ? mid[i] : ((corner >> i) & 1 ? hi[i] : lo[i]);
    const ref::Model m(s[0], s[1], s[2], s[3], s[4], s[5]);
    for (const ovm::Constant& k : c.constants) {
      const ref::Big v = reference(m, k.name);
      EXPECT_TRUE(ref::inside(v, k.value))
          << k.name << " at corner " << corner << " = " << ref::str(v) << " not in "
          << ovm::fmt_interval(k.value);
    }
  }
}

class PointScenario : public ::testing::TestWithParam<Strings> {};

TEST_P(PointScenario, EnclosuresContainTheMpfrValuesAndAreTight) {
  const Strings& p = GetParam();
  const ovm::Certificate c = ovm::certify_constants(scenario("point", p, p));
  const ref::Model m(p[0], p[1], p[2], p[3], p[4], p[5]);
  ASSERT_EQ(c.constants.size(), ovm::constant_names().size());
  for (const ovm::Constant& k : c.constants) {
    const ref::Big v = reference(m, k.name);
    EXPECT_TRUE(ref::inside(v, k.value))
        << k.name << " = " << ref::str(v) << " not in " << ovm::fmt_interval(k.value);
    const double rel = k.value.width() / std::fabs(v.to_double());
    EXPECT_LE(rel, 1e-12) << k.name << " relative width " << rel;
  }
  for (const ovm::Claim& cl : c.claims) {
    EXPECT_EQ(ovm::to_string(cl.verdict), "proved") << cl.id << ": " << cl.statement;
  }
  EXPECT_EQ(c.verdict(), ovm::Verdict::proved);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, PointScenario,
                         ::testing::Values(kDefault, kSlowFollower, kFastLeader, kCloseCall));
// The edges of the range (scenarios/edge-*.json): v0 near both ends of (0, 1 + tanh 2), small
// alpha and x0, large beta, a far initial speed.
INSTANTIATE_TEST_SUITE_P(Edges, PointScenario,
                         ::testing::Values(Strings{"1", "1", "1", "1.9", "1", "-1"},
                                           Strings{"1", "1", "1", "1e-3", "1", "-1"},
                                           Strings{"1", "1", "1", "1e-12", "1", "-1"},
                                           Strings{"1e-3", "1", "1", "1", "1", "-1"},
                                           Strings{"1", "1e3", "1", "1", "1", "-1"},
                                           Strings{"1", "1", "1", "1", "1e-3", "-1"},
                                           Strings{"1", "1", "1", "1", "1", "-50"}));

TEST(BoxScenario, EnclosuresHoldAtCornersAndCentre) {
  const Strings lo = {"0.9", "0.95", "1", "0.95", "0.9", "-1.1"};
  const Strings hi = {"1.1", "1.05", "1", "1.05", "1.1", "-0.9"};
  const Strings mid = {"1", "1", "1", "1", "1", "-1"};
  const ovm::Certificate c = ovm::certify_constants(scenario("box", lo, hi));
  for (const ovm::Claim& cl : c.claims) {
    EXPECT_EQ(ovm::to_string(cl.verdict), "proved") << cl.id << ": " << cl.statement;
  }
  expect_constants_at_corners_and_centre(c, lo, hi, mid);
}

// A box 20% wide in alpha: R:Pstructure's sign test runs on V(x/d) - v0, which has the zeros
// of P' = alpha (V(x/d) - v0) without its factor alpha (with it, the Krawczyk test failed
// here); the zero it encloses must hold x_inf at every corner.
TEST(BoxScenario, PotentialStructureHoldsOnABoxWideInAlpha) {
  const Strings lo = {"0.5", "0.5", "0.5", "0.5", "0.5", "-2"};
  const Strings hi = {"0.6", "0.6", "0.6", "0.6", "0.6", "-1.9"};
  const ovm::Certificate c = ovm::certify_constants(scenario("wide-alpha", lo, hi));
  const auto it = std::find_if(c.claims.begin(), c.claims.end(),
                               [](const ovm::Claim& cl) { return cl.id == "R:Pstructure"; });
  ASSERT_NE(it, c.claims.end());
  ASSERT_EQ(ovm::to_string(it->verdict), "proved") << it->details.dump();
  const auto& zero = it->details.at("zero_of_Pprime");
  const ovm::Interval root(zero.at(0).get<double>(), zero.at(1).get<double>());
  for (int corner = 0; corner < 64; ++corner) {
    Strings s;
    for (int i = 0; i < 6; ++i) s[i] = (corner >> i) & 1 ? hi[i] : lo[i];
    const ref::Model m(s[0], s[1], s[2], s[3], s[4], s[5]);
    EXPECT_TRUE(ref::inside(m.x_inf(), root)) << "corner " << corner;
  }
}

// The six-dimensional box of issue 9 (scenarios/atlas-box-6d.json) as one piece: over it the
// Krawczyk tests of E:equil, R:Pstructure and E:xbar fail (the zeros spread too far), and the
// sharp sup |f'| and the paper's bound overlap as hulls. The monotone bracket of g = V(x/d) -
// v0, the bracket of xbar (P increasing beyond x_inf for every parameter) and the scaling of
// f' in alpha, beta prove them for every parameter; each enclosure holds the MPFR value at
// every corner and the centre.
TEST(BoxScenario, WholeSixDimensionalBoxByBracketsAndScaling) {
  const Strings lo = {"0.5", "0.5", "0.5", "0.5", "0.5", "-2"};
  const Strings hi = {"2", "2", "2", "1.5", "2", "0"};
  const Strings mid = {"1.25", "1.25", "1.25", "1", "1.25", "-1"};
  const ovm::Certificate c = ovm::certify_constants(scenario("six", lo, hi));
  for (const ovm::Claim& cl : c.claims) {
    EXPECT_EQ(ovm::to_string(cl.verdict), "proved") << cl.id << ": " << cl.details.dump();
    if (cl.id == "E:xbar") {
      EXPECT_TRUE(cl.details.contains("bracket")) << cl.details.dump();
    }
    if (cl.id == "E:fprimebound") {
      EXPECT_GT(cl.margin->lo(), 0.0);
    }
  }
  expect_constants_at_corners_and_centre(c, lo, hi, mid);
}

// The law behind E:fprimebound over a box: f'_{alpha,beta}(y) = f'_{1,1}(u)/sqrt(alpha beta)
// with u = y sqrt(alpha/beta), and the paper's bound scales alike, on the model in double.
TEST(BoxScenario, FPrimeAndItsPaperBoundScaleAlikeInAlphaAndBeta) {
  const ovm::Params<double> unit = ovm::make_params(1.0, 1.0, 1.3, 0.8, 1.1, -0.4);
  for (double a : {0.5, 0.9, 2.0, 7.0}) {
    for (double b : {0.3, 1.0, 2.0}) {
      const ovm::Params<double> p = ovm::make_params(a, b, 1.3, 0.8, 1.1, -0.4);
      for (double y : {-3.0, -0.4, 0.1, 0.7, 5.0}) {
        const double want = ovm::f_prime(unit, y * std::sqrt(a / b)) / std::sqrt(a * b);
        EXPECT_NEAR(ovm::f_prime(p, y), want, 1e-14 * (1 + std::fabs(want))) << a << " " << b;
      }
      EXPECT_NEAR(ovm::fprime_bound_paper(p), ovm::fprime_bound_paper(unit) / std::sqrt(a * b),
                  1e-14 * ovm::fprime_bound_paper(p));
    }
  }
}

TEST(FalseClaims, AreNeverProved) {
  const ovm::Certificate c = ovm::certify_constants(ovm::default_scenario());
  const ref::Model m("1", "1", "1", "1", "1", "-1");
  // Just below the true ybar: the claim ybar < bound is false.
  const std::string below = ref::str(m.ybar() - ref::Big(1e-13), 20);
  const std::string above = ref::str(m.ybar() + ref::Big(1e-13), 20);
  EXPECT_EQ(ovm::check_bound_claim(c, ovm::parse_bound_claim("ybar < " + below)).verdict,
            ovm::Verdict::refuted);
  EXPECT_EQ(ovm::check_bound_claim(c, ovm::parse_bound_claim("ybar < " + above)).verdict,
            ovm::Verdict::proved);
  EXPECT_EQ(ovm::check_bound_claim(c, ovm::parse_bound_claim("ybar > " + above)).verdict,
            ovm::Verdict::refuted);
  // A bound within the enclosure's width cannot be decided either way.
  const std::string inside = ref::str(m.ybar(), 40);
  EXPECT_EQ(ovm::check_bound_claim(c, ovm::parse_bound_claim("ybar < " + inside)).verdict,
            ovm::Verdict::inconclusive);
  // The sharp sup |f'| is not below 0.6495 (it is 3 sqrt 3 / 8 = 0.649519...).
  EXPECT_EQ(ovm::check_bound_claim(c, ovm::parse_bound_claim("fprime_sup <= 0.6495")).verdict,
            ovm::Verdict::refuted);
  // sup |f| = 1/alpha is not attained, but no bound below 1 holds.
  EXPECT_NE(ovm::check_bound_claim(c, ovm::parse_bound_claim("f_sup < 0.9999999999999")).verdict,
            ovm::Verdict::proved);
  EXPECT_NE(ovm::check_bound_claim(c, ovm::parse_bound_claim("xbar >= 4.7581030608729")).verdict,
            ovm::Verdict::proved);
}

TEST(FalseClaims, PaperBoundBelowTheSharpSupIsRefuted) {
  // Asking E:fprimebound's prover to show |f'| <= 0.6 / sqrt(alpha beta) (false: the sup is
  // 0.6495...) must refute it, with the branch-and-bound lower end as the witness.
  const auto p = ovm::default_scenario().enclosure();
  const ovm::MaximumResult sup = ovm::certify_fprime_sup(p);
  EXPECT_EQ(ovm::verdict_le(sup.value, ovm::Interval::from_decimal("0.6")), ovm::Verdict::refuted);
  EXPECT_NE(ovm::verdict_le(sup.value, ovm::Interval::from_decimal("0.64951905283832")),
            ovm::Verdict::proved);
}

TEST(Xbar, KrawczykBoxContainsTheRootAndNothingElse) {
  const auto p = ovm::default_scenario().enclosure();
  const ovm::XbarResult r = ovm::certify_xbar(p);
  ASSERT_TRUE(r.proved());
  const ref::Model m("1", "1", "1", "1", "1", "-1");
  EXPECT_TRUE(ref::inside(m.xbar(), r.krawczyk.root));
  EXPECT_TRUE(r.krawczyk.box.contains(r.krawczyk.root));
}

TEST(BoundClaims, MalformedClaimsAreBadInput) {
  EXPECT_THROW(ovm::parse_bound_claim("ybar 1.9"), ovm::BadInput);
  EXPECT_THROW(ovm::parse_bound_claim("ybaz < 1.9"), ovm::BadInput);
  EXPECT_THROW(ovm::parse_bound_claim("ybar < one"), ovm::BadInput);
}

}  // namespace

// E:energyLevel/field argues its tail x < xbar 2^-20 from P:explicitformula/derivative, so it
// rests on that claim in the claim graph (and is downgraded when that claim is not proved).
TEST(ClaimUses, EnergyLevelRestsOnTheDerivativeOfTheExplicitFormula) {
  const ovm::Certificate c = ovm::certify_constants(ovm::default_scenario());
  const auto it = std::find_if(c.claims.begin(), c.claims.end(),
                               [](const ovm::Claim& cl) { return cl.id == "E:energyLevel/field"; });
  ASSERT_NE(it, c.claims.end());
  EXPECT_NE(std::find(it->uses.begin(), it->uses.end(), "P:explicitformula/derivative"),
            it->uses.end());
}
