// The sharpness atlas of E:digammaclaim: the paper's shape reproduces the claim bit for bit,
// each bracket's proved end is proved and its witness re-checks (also in floating point), a
// claim beyond the refuted end is refused, and bad options are rejected with nothing written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "ovm/certificates/sharpness.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/provers/region.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using ovm::DangerShape;
using ovm::Interval;

ovm::BracketOptions fast() {
  ovm::BracketOptions o;
  o.rel_tol = 1e-2;
  o.threads = 2;
  return o;
}
const ovm::ShapeBracket& width_bracket() {
  static const ovm::ShapeBracket b =
      ovm::bracket_width(ovm::default_scenario().enclosure(), fast());
  return b;
}
const ovm::ShapeBracket& cut_bracket() {
  static const ovm::ShapeBracket b = ovm::bracket_cut(ovm::default_scenario().enclosure(), fast());
  return b;
}

// The barrier in double with the transition width m varpi_dagger: an independent
// floating-point evaluation of phi, phi' and digamma (barrier_model.hpp's double path).
ovm::BarrierConstants<double> shaped_double(const ovm::Params<double>& p, double m) {
  ovm::BarrierConstants<double> b = ovm::barrier_constants(p);
  b.varpi *= m;
  b.phi_varpi = ovm::phi_dagger(p, b.K0, b.varpi);
  return b;
}

void expect_same(const ovm::Region2dMaximum& a, const ovm::Region2dMaximum& b) {
  EXPECT_EQ(a.value.lo(), b.value.lo());
  EXPECT_EQ(a.value.hi(), b.value.hi());
  EXPECT_EQ(a.attained, b.attained);
  EXPECT_EQ(a.argmax_x, b.argmax_x);
  EXPECT_EQ(a.argmax_y, b.argmax_y);
  EXPECT_EQ(a.boxes, b.boxes);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.worst_x_lo, b.worst_x_lo);
  EXPECT_EQ(a.worst_y_hi, b.worst_y_hi);
}

TEST(Sharpness, ThePaperShapeReproducesTheClaimBitForBit) {
  const auto p = ovm::default_scenario().enclosure();
  expect_same(ovm::certify_digamma_max(p, 20000, 2), ovm::certify_digamma_max(p, {}, 20000, 2));
  expect_same(
      ovm::certify_digamma_max(p, 20000, 2),
      ovm::certify_digamma_max(
          p, DangerShape{Interval::from_decimal("1"), Interval::from_decimal("0.5")}, 20000, 2));
  // Over a parameter box too.
  auto q = p;
  q.alpha = Interval(0.99, 1.01);
  q.x0 = Interval(0.98, 1.02);
  expect_same(ovm::certify_digamma_max(q, 20000, 2), ovm::certify_digamma_max(q, {}, 20000, 2));
  // A different shape is a different claim.
  EXPECT_NE(ovm::certify_digamma_max(p, {Interval(2.0), Interval(0.5)}, 20000, 2).value.hi(),
            ovm::certify_digamma_max(p, 20000, 2).value.hi());
}

TEST(Sharpness, WidthBracketProvedSideIsProvedAndTheWitnessRechecks) {
  const auto p = ovm::default_scenario().enclosure();
  const ovm::ShapeBracket& b = width_bracket();
  ASSERT_TRUE(b.proved.has_value());
  ASSERT_TRUE(b.refuted.has_value());
  const double m_lo = *b.proved, m_hi = b.refuted->value;
  EXPECT_GE(m_lo, 1.0);
  EXPECT_LT(m_lo, m_hi);
  EXPECT_LE(m_hi - m_lo, 2e-2 * m_lo);  // both ends bisected to rel. 1e-2
  // The proved end, proved again.
  const ovm::Region2dMaximum at_lo =
      ovm::certify_digamma_max(p, DangerShape{Interval(m_lo), Interval(0.5)}, 30000, 2);
  EXPECT_LE(at_lo.value.hi(), 0.0);
  // Floating-point samples of digamma over the region at m_lo never exceed the proved bound.
  const auto pd = ovm::midpoint(p);
  const auto bd = shaped_double(pd, m_lo);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double y = bd.varpi * 1.2 * u(rng);  // the transition and a little beyond
    const double x_lo = bd.phi_lower / 2, x_hi = ovm::phi(pd, bd, y);
    const double x = x_lo + (x_hi - x_lo) * u(rng);
    EXPECT_LE(ovm::digamma(pd, bd, x, y), at_lo.value.hi() + 1e-12) << x << " " << y;
  }
  // The witness: inside the region and digamma > 0, by the interval re-check and in double.
  const ovm::ShapeTrial& w = *b.refuted;
  EXPECT_TRUE(w.refuted);
  const auto again = ovm::digamma_at_witness(p, {Interval(m_hi), Interval(0.5)}, w.x, w.y);
  ASSERT_TRUE(again.has_value());
  EXPECT_GT(again->lo(), 0.0);
  const auto bw = shaped_double(pd, m_hi);
  EXPECT_GE(w.x, bw.phi_lower / 2);
  EXPECT_LE(w.x, ovm::phi(pd, bw, w.y));
  EXPECT_GE(w.y, 0.0);
  EXPECT_LE(w.y, bw.varpi);
  const double g = ovm::digamma(pd, bw, w.x, w.y);
  EXPECT_GT(g, 0.0);
  EXPECT_NEAR(g, again->mid(), 1e-12);
}

TEST(Sharpness, CutBracketProvedSideIsProvedAndTheWitnessRechecks) {
  const auto p = ovm::default_scenario().enclosure();
  const ovm::ShapeBracket& b = cut_bracket();
  ASSERT_TRUE(b.proved.has_value());
  ASSERT_TRUE(b.refuted.has_value());
  const double c_lo = b.refuted->value, c_hi = *b.proved;
  EXPECT_LT(c_lo, c_hi);
  EXPECT_LE(c_hi, 0.5);  // the paper's cut is proved, so the sharp one is at most 1/2
  EXPECT_LE(c_hi - c_lo, 2e-2 * c_hi);
  for (double c : {c_hi, 1.1 * c_hi}) {  // the region shrinks as c grows
    EXPECT_LE(ovm::certify_digamma_max(p, {Interval(1.0), Interval(c)}, 30000, 2).value.hi(), 0.0);
  }
  const ovm::ShapeTrial& w = *b.refuted;
  const auto again = ovm::digamma_at_witness(p, {Interval(1.0), Interval(c_lo)}, w.x, w.y);
  ASSERT_TRUE(again.has_value());
  EXPECT_GT(again->lo(), 0.0);
  const auto pd = ovm::midpoint(p);
  const auto bd = ovm::barrier_constants(pd);
  EXPECT_GE(w.x, c_lo * bd.phi_lower);
  EXPECT_LT(w.x, 0.5 * bd.phi_lower);  // outside the paper's region, or the paper were wrong
  EXPECT_GT(ovm::digamma(pd, bd, w.x, w.y), 0.0);
}

TEST(Sharpness, ClaimsBeyondTheRefutedEndAreRefused) {
  const auto p = ovm::default_scenario().enclosure();
  const double m_hi = width_bracket().refuted->value, c_lo = cut_bracket().refuted->value;
  for (const DangerShape& s : {DangerShape{Interval(1.01 * m_hi), Interval(0.5)},
                               DangerShape{Interval(1.0), Interval(0.99 * c_lo)}}) {
    const ovm::ShapeTrial t = ovm::try_shape(p, s, 0.0, 2);
    EXPECT_FALSE(t.proved) << ovm::fmt_interval(s.m) << " " << ovm::fmt_interval(s.c);
    EXPECT_GT(t.sup.hi(), 0.0);
    EXPECT_TRUE(t.refuted);
  }
  // An interval of m that reaches past the refuted end is not proved either.
  EXPECT_GT(
      ovm::certify_digamma_max(p, {Interval(1.0, 1.05 * m_hi), Interval(0.5)}, 2000, 2).value.hi(),
      0.0);
  const ovm::WidthCover w = ovm::cover_width(p, 1.05 * m_hi, 12, 2);
  EXPECT_FALSE(w.complete);
  EXPECT_LE(w.proved_to, m_hi);
}

TEST(Sharpness, WitnessesOutsideTheRegionOrWithDigammaBelowZeroAreRejected) {
  const auto p = ovm::default_scenario().enclosure();
  const ovm::ShapeTrial& w = *width_bracket().refuted;
  const DangerShape s{Interval(w.value), Interval(0.5)};
  const auto b = ovm::shaped_barrier_constants(p, s);
  ASSERT_TRUE(ovm::digamma_at_witness(p, s, w.x, w.y).has_value());
  // Below the cut, above phi(y), beyond ybar: not points of the region.
  EXPECT_FALSE(ovm::digamma_at_witness(p, s, 0.499 * b.phi_lower.lo(), w.y).has_value());
  EXPECT_FALSE(ovm::digamma_at_witness(p, s, b.x_dagger.hi() * 1.01, w.y).has_value());
  EXPECT_FALSE(ovm::digamma_at_witness(p, s, w.x, b.ybar.hi() * 1.01).has_value());
  // At the paper's width the same point has digamma < 0: no refutation there.
  const auto paper = ovm::digamma_at_witness(p, {}, w.x, w.y);
  ASSERT_TRUE(paper.has_value());
  EXPECT_LT(paper->hi(), 0.0);
}

TEST(Sharpness, CoverOfTheWidthsProvesEveryMUpToTheProvedEnd) {
  const auto p = ovm::default_scenario().enclosure();
  const double m_lo = *width_bracket().proved;
  const ovm::WidthCover w = ovm::cover_width(p, 0.9 * m_lo, 256, 2);
  EXPECT_TRUE(w.complete);
  EXPECT_EQ(w.proved_to, 0.9 * m_lo);
}

TEST(Sharpness, OverABoxTheProvedEndHoldsAtEveryParameterOfThePiece) {
  ovm::Scenario s = ovm::default_scenario();
  s.alpha = {"0.999", "1.001"};
  ovm::SharpnessOptions o;
  o.bracket = fast();
  o.bracket.piece_rel_tol = 5e-2;
  o.splits = 1;
  o.figure_points = 0;
  const ovm::Certificate c = ovm::certify_sharpness(s, o);
  ASSERT_EQ(c.claims.size(), 2u);
  EXPECT_EQ(c.claims[0].verdict, ovm::Verdict::proved);
  EXPECT_EQ(c.claims[1].verdict, ovm::Verdict::proved);
  const auto pieces = c.extra.at("pieces");
  ASSERT_EQ(pieces.size(), 2u);
  // The worst case over the box sits below the default point's sharp width (the box holds
  // the default point, where the claim fails at the refuted end).
  const ovm::Constant* mf = c.constant("varpi_factor_sharp");
  ASSERT_NE(mf, nullptr);
  EXPECT_LT(mf->value.lo(), width_bracket().refuted->value);
  EXPECT_GE(mf->value.lo(), 1.0);
  EXPECT_LE(mf->value.lo(), mf->value.hi());
  // Spot check: the proved m of the whole box, at random parameters of the box, proved again.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto p = s.enclosure();
  for (int i = 0; i < 2; ++i) {
    auto q = p;
    q.alpha = Interval(p.alpha.lo() + p.alpha.width() * u(rng));
    const double m = mf->value.lo();
    EXPECT_LE(ovm::certify_digamma_max(q, {Interval(m), Interval(0.5)}, 30000, 2).value.hi(), 0.0);
    const double cut = c.constant("cut_factor_sharp")->value.hi();
    EXPECT_LE(ovm::certify_digamma_max(q, {Interval(1.0), Interval(cut)}, 30000, 2).value.hi(),
              0.0);
  }
}

// The findings cite the refuted ends as the exact witnesses (round-trip digits) and the ratios
// to the paper's choices outward (a review found "fails at c = 0.295022" where the witness was
// 0.29502195..., a point outside the region at 0.295022).
TEST(Sharpness, FindingsCiteTheWitnessesExactlyAndTheRatiosOutward) {
  ovm::SharpnessOptions o;
  o.bracket = fast();
  o.figure_points = 0;
  const ovm::Certificate c = ovm::certify_sharpness(ovm::default_scenario(), o);
  const ovm::Constant* mf = c.constant("varpi_factor_sharp");
  const ovm::Constant* cf = c.constant("cut_factor_sharp");
  ASSERT_TRUE(mf && cf);
  const double m_ref = mf->value.hi(), m_every = mf->value.lo();
  const double c_ref = cf->value.lo(), c_every = cf->value.hi();
  bool width = false, cut = false;
  for (const std::string& f : c.findings) {
    double at = 0, a = 0, b = 0;
    const std::size_t w = f.find(" and fails at ");
    if (f.rfind("Transition width:", 0) == 0 && w != std::string::npos) {
      width = true;
      ASSERT_EQ(std::sscanf(f.c_str() + w, " and fails at %lf varpi_dagger", &at), 1) << f;
      EXPECT_EQ(at, m_ref) << f;
      const std::size_t k = f.find("the paper's varpi_dagger is ");
      ASSERT_NE(k, std::string::npos) << f;
      ASSERT_EQ(std::sscanf(f.c_str() + k, "the paper's varpi_dagger is %lf to %lf", &a, &b), 2);
      EXPECT_LE(a, (Interval(1.0) / Interval(m_ref)).lo()) << f;
      EXPECT_GE(b, (Interval(1.0) / Interval(m_every)).hi()) << f;
    }
    const std::size_t k = f.find("and fails at c = ");
    if (f.rfind("Cut:", 0) == 0 && k != std::string::npos) {
      cut = true;
      ASSERT_EQ(std::sscanf(f.c_str() + k, "and fails at c = %lf", &at), 1);
      EXPECT_EQ(at, c_ref) << f;
      const std::size_t j = f.find("by a factor between ");
      ASSERT_NE(j, std::string::npos) << f;
      ASSERT_EQ(std::sscanf(f.c_str() + j, "by a factor between %lf and %lf", &a, &b), 2);
      EXPECT_LE(a, (Interval(0.5) / Interval(c_every)).lo()) << f;
      EXPECT_GE(b, (Interval(0.5) / Interval(c_ref)).hi()) << f;
    }
  }
  EXPECT_TRUE(width && cut);
}

TEST(Sharpness, BadOptionsExitTwoAndWriteNothing) {
  const fs::path exe = fs::path(OVM_BINARY_DIR) / "certify-sharpness";
  if (!fs::exists(exe)) GTEST_SKIP() << "certify-sharpness is not built";
  const fs::path out = fs::temp_directory_path() / ("ovm-sharp-bad-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string scenario = std::string(OVM_SOURCE_DIR) + "/scenarios/default.json";
  for (const auto& [args, names] : {std::pair<std::string, std::string>{"--rel-tol 0", "--rel-tol"},
                                    {"--rel-tol nan", "--rel-tol"},
                                    {"--piece-rel-tol 2", "--piece-rel-tol"},
                                    {"--m-cap 1", "--m-cap"},
                                    {"--c-floor 0.5", "--c-floor"},
                                    {"--splits 9", "--splits"},
                                    {"--figure-points -1", "--figure-points"},
                                    {"--threads -3", "--threads"}}) {
    const auto r = testing_support::run(exe.string() + " --scenario " + scenario + " --out " +
                                        out.string() + " --quiet " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(names), std::string::npos) << args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
