// What a reader cites must hold (review of issue 11): a bound printed in a proved statement or a
// table is rounded outward, checked exactly against MPFR; non-finite enclosures print as such;
// a claim whose bound is too wide to say anything is not proved.
#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <regex>
#include <string>

#include "ovm/certificates/barrier.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/io/scenario.hpp"

namespace fs = std::filesystem;

namespace {

// Compares the decimal `text` with the double x exactly: <0, 0, >0 as text <, =, > x.
int compare_decimal(const std::string& text, double x) {
  mpfr_t v;
  mpfr_init2(v, 4096);
  EXPECT_EQ(mpfr_set_str(v, text.c_str(), 10, MPFR_RNDN), 0) << text << " is not exact";
  const int c = mpfr_cmp_d(v, x);
  mpfr_clear(v);
  return c;
}

double random_double(std::mt19937_64& rng) {
  for (;;) {
    std::uint64_t bits = rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    if (std::isfinite(x)) return x;
  }
}

const ovm::Claim& claim(const ovm::Certificate& c, const std::string& id) {
  for (const auto& cl : c.claims) {
    if (cl.id == id) return cl;
  }
  throw std::runtime_error("no claim " + id);
}

}  // namespace

TEST(PrintedBounds, LowerAndUpperAreDirectedAgainstMpfr) {
  std::mt19937_64 rng(20261215);
  for (int i = 0; i < 20000; ++i) {
    const double x = i % 2 ? random_double(rng)
                           : std::ldexp(std::uniform_real_distribution<>(-1, 1)(rng), i % 40 - 20);
    for (int digits : {3, 6, 17}) {
      const std::string lo = ovm::fmt_lower(x, digits), hi = ovm::fmt_upper(x, digits);
      EXPECT_LE(compare_decimal(lo, x), 0) << lo << " above " << x;
      EXPECT_GE(compare_decimal(hi, x), 0) << hi << " below " << x;
    }
  }
}

TEST(PrintedBounds, IntervalsPrintOutward) {
  // 0.1 is not a double: an enclosure of it printed to nearest would claim [0.1, 0.1].
  const ovm::Interval tenth = ovm::Interval::from_decimal("0.1");
  const std::string s = ovm::fmt_interval(tenth);
  const std::smatch m = [&] {
    std::smatch r;
    EXPECT_TRUE(std::regex_match(s, r, std::regex(R"(\[([^,]+), ([^\]]+)\])"))) << s;
    return r;
  }();
  EXPECT_LE(compare_decimal(m[1], tenth.lo()), 0);
  EXPECT_GE(compare_decimal(m[2], tenth.hi()), 0);
  EXPECT_LT(compare_decimal(m[1], 0.1), 0) << "the decimal 0.1 itself lies inside";
}

TEST(PrintedBounds, UnboundedEnclosuresPrintAsUnbounded) {
  const double inf = std::numeric_limits<double>::infinity();
  const ovm::ShortBounds b = ovm::short_bounds(ovm::Interval(1.0, inf));
  EXPECT_EQ(b.lo, "1");
  EXPECT_EQ(b.hi, "inf");
  EXPECT_EQ(b.rad, "inf");
  EXPECT_EQ(ovm::latex_number(b.hi), "\\infty");
  EXPECT_EQ(ovm::latex_number("-inf"), "-\\infty");
  EXPECT_EQ(ovm::short_bounds(ovm::Interval(-inf, 0.0)).lo, "-inf");
}

// E:barrierbounds is proved with "hi ends: ..." in its statement: each printed number must be
// at least the enclosure's hi end it stands for.
TEST(PrintedBounds, TheBarrierStatementCitesUpperEnds) {
  const ovm::Scenario s = ovm::load_scenario(fs::path(OVM_SOURCE_DIR) / "scenarios/default.json");
  const ovm::Certificate c = ovm::certify_barrier(s);
  const ovm::Claim& cl = claim(c, "E:barrierbounds");
  ASSERT_EQ(cl.verdict, ovm::Verdict::proved);
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(cl.statement, m, std::regex(R"(hi ends: ([^,]+), ([^,]+), ([^)]+)\))")))
      << cl.statement;
  const char* names[] = {"K_phi_dagger_0", "K_phi_dagger_1", "K_phi_dagger_2"};
  for (int i = 0; i < 3; ++i) {
    const ovm::Constant* k = c.constant(names[i]);
    ASSERT_NE(k, nullptr) << names[i];
    EXPECT_GE(compare_decimal(m[i + 1], k->value.hi()), 0) << names[i] << ": " << m[i + 1];
  }
}

// At y0 = -1e3 (xbar about 5e5) the quadrature's pieces are capped and "|P_formula - integral|
// <= 1e17" would say nothing: the claim is not proved there (it was, before the fix, with
// 9e19 at y0 = -50); on the default scenario and at y0 = -50 it is.
TEST(PrintedBounds, AVacuousFormulaCheckIsNotProved) {
  const fs::path dir = fs::path(OVM_SOURCE_DIR) / "scenarios";
  const ovm::Certificate def = ovm::certify_constants(ovm::load_scenario(dir / "default.json"));
  EXPECT_EQ(claim(def, "P:explicitformula").verdict, ovm::Verdict::proved);
  ovm::Scenario far = ovm::load_scenario(dir / "default.json");
  far.y0 = ovm::ParamText{"-1e3", "-1e3"};
  const ovm::Certificate edge = ovm::certify_constants(far);
  const ovm::Claim& cl = claim(edge, "P:explicitformula");
  EXPECT_EQ(cl.verdict, ovm::Verdict::inconclusive) << cl.statement;
  EXPECT_EQ(claim(edge, "E:xbar").verdict, ovm::Verdict::proved);
}
