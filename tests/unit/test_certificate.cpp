// Certificates: verdict aggregation, certain digits for citing, macro names, JSON shape,
// atomic writes, and the report assembled by the driver.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/registry.hpp"

namespace {

using ovm::Interval;

ovm::Claim claim(const std::string& id, ovm::Verdict v) {
  ovm::Claim c;
  c.id = id;
  c.verdict = v;
  return c;
}

TEST(Verdict, ProvedOnlyWhenEveryClaimIs) {
  ovm::Certificate c;
  EXPECT_EQ(c.verdict(), ovm::Verdict::inconclusive) << "no claims proves nothing";
  c.claims = {claim("a", ovm::Verdict::proved), claim("b", ovm::Verdict::proved)};
  EXPECT_EQ(c.verdict(), ovm::Verdict::proved);
  c.claims.push_back(claim("c", ovm::Verdict::inconclusive));
  EXPECT_EQ(c.verdict(), ovm::Verdict::inconclusive);
  c.claims.push_back(claim("d", ovm::Verdict::refuted));
  EXPECT_EQ(c.verdict(), ovm::Verdict::refuted);
  c.claims = {claim("a", ovm::Verdict::proved), claim("e", ovm::Verdict::consistent)};
  EXPECT_EQ(c.verdict(), ovm::Verdict::consistent);
  EXPECT_TRUE(ovm::passes(c.verdict()));
  EXPECT_FALSE(ovm::passes(ovm::Verdict::inconclusive));
}

TEST(CertainDigits, OnlyDigitsSharedByBothEnds) {
  EXPECT_EQ(ovm::certain_digits_latex(Interval(1.9851450312340682, 1.9851450312340686)),
            "1.985145031234068\\ldots");
  EXPECT_EQ(ovm::certain_digits_latex(Interval(1.25, 1.25)), "1.25");
  EXPECT_EQ(ovm::certain_digits_latex(Interval(1.0, 1.0)), "1");
  EXPECT_EQ(ovm::certain_digits_latex(Interval(0.00501, 0.00502)), "0.0050\\ldots");
  EXPECT_EQ(ovm::certain_digits_latex(Interval(-2.5, -2.4)), "-2.\\ldots");
  // No shared leading digit (0.999... vs 1.000...): the interval itself.
  EXPECT_EQ(ovm::certain_digits_latex(Interval(0.9999, 1.0001)).front(), '[');
  EXPECT_EQ(ovm::certain_digits_latex(Interval(-1.0, 1.0)).front(), '[');
  // Shared digits that stop before the decimal point are not a citable prefix.
  EXPECT_EQ(ovm::certain_digits_latex(Interval(123.4, 129.9)).front(), '[');
  EXPECT_EQ(ovm::certain_digits_latex(Interval(12.3, 12.9)), "12.\\ldots");
  // Truncation, not rounding: 1.2999 and 1.3001 share only "1.".
  EXPECT_EQ(ovm::certain_digits_latex(Interval(1.2999, 1.3001)), "1.\\ldots");
}

TEST(MacroNames, LettersOnly) {
  EXPECT_EQ(ovm::latex_macro_name("ybar"), "ovmYbar");
  EXPECT_EQ(ovm::latex_macro_name("K_phi_dagger_0"), "ovmKPhiDaggerZero");
  EXPECT_EQ(ovm::latex_macro_name("x_inf"), "ovmXInf");
  EXPECT_EQ(ovm::latex_macro_name("h0"), "ovmHZero");
}

TEST(CertificateJson, HasTheSchemaOfDesignMd) {
  ovm::Certificate c;
  c.proof = "demo";
  c.scenario = ovm::default_scenario();
  c.constants = {{"ybar", Interval(1.0, 2.0), "demo"}};
  ovm::Claim cl = claim("E:demo", ovm::Verdict::proved);
  cl.margin = Interval(0.5, 0.75);
  c.claims = {cl};
  const nlohmann::json j = c.to_json();
  EXPECT_EQ(j["schema"], "ovmcert/1");
  EXPECT_EQ(j["proof"], "demo");
  EXPECT_EQ(j["scenario"]["alpha"], "1");
  for (const char* k : {"version", "git", "compiler", "flags", "boost", "mpfr", "created"}) {
    EXPECT_TRUE(j["provenance"].contains(k)) << k;
  }
  EXPECT_EQ(j["constants"]["ybar"]["lo"], 1.0);
  EXPECT_EQ(j["constants"]["ybar"]["hi_hex"], "0x1p+1");
  EXPECT_EQ(j["claims"][0]["verdict"], "proved");
  EXPECT_EQ(j["claims"][0]["margin"]["lo"], 0.5);
  EXPECT_TRUE(j["claims"][0]["witness"].is_null());
  EXPECT_EQ(j["verdict"], "proved");
}

TEST(AtomicWrite, LeavesOnlyTheFinalFiles) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ovm-cert-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ovm::Certificate c;
  c.proof = "demo";
  c.scenario = ovm::default_scenario();
  c.claims = {claim("E:demo", ovm::Verdict::proved)};
  ovm::write_certificate(c, dir);
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"demo.json", "demo.md"}));
  std::ifstream in(dir / "demo.json");
  EXPECT_EQ(nlohmann::json::parse(in)["proof"], "demo");
  std::filesystem::remove_all(dir);
}

TEST(Report, MergesEveryPartAndItsVerdict) {
  ovm::Certificate a, b;
  a.proof = "one";
  a.constants = {{"ybar", Interval(1.5, 1.5), ""}};
  a.claims = {claim("E:a", ovm::Verdict::proved)};
  b.proof = "two";
  b.claims = {claim("E:b", ovm::Verdict::inconclusive)};
  const ovm::Certificate r = ovm::assemble_report(ovm::default_scenario(), {a, b});
  EXPECT_EQ(r.claims.size(), 2u);
  EXPECT_EQ(r.verdict(), ovm::Verdict::inconclusive);
  EXPECT_EQ(r.claims[1].details["proof"], "two");
  a.scenario = b.scenario = ovm::default_scenario();
  const std::string tex = ovm::constants_tex({a, b}, "ovm");
  EXPECT_NE(tex.find("\\newcommand{\\ovmYbar}{1.5}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\newcommand{\\ovmYbarVerdict}{proved}"), std::string::npos) << tex;
  const std::string other = ovm::constants_tex({a, b}, "ovmClose");
  EXPECT_NE(other.find("\\newcommand{\\ovmCloseYbar}{1.5}"), std::string::npos) << other;
  EXPECT_EQ(other.find("{\\ovmYbar}"), std::string::npos) << other;
}

}  // namespace
