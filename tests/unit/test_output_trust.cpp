// Output a reader can trust (issue 11): exact decimal boxes, honest certain digits, exit status
// 3 for I/O failures, output folders replaced as one unit, gnuplot without a shell, strict
// scenario files, quiet runs and constants.tex for papers. Each test fails on the old code.
#include <gtest/gtest.h>
#include <mpfr.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "ovm/arithmetic/decimal.hpp"
#include "ovm/arithmetic/interval.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/io/scenario.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;
using testing_support::run;
using testing_support::RunResult;

namespace {

std::string exe(const std::string& name) {
  return (fs::path(OVM_BINARY_DIR) / name).string();
}
std::string default_scenario_file() {
  return std::string(OVM_SOURCE_DIR) + "/scenarios/default.json";
}

nlohmann::json default_json() {
  return {{"name", "t"}, {"alpha", "1"}, {"beta", "1"}, {"d", "1"},
          {"v0", "1"},   {"x0", "1"},    {"y0", "-1"}};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file of a folder with its contents.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    out[e.path().filename().string()] = e.is_regular_file() ? slurp(e.path()) : "<dir>";
  }
  return out;
}

class OutputTrust : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-trust-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string scenario(const nlohmann::json& j, const std::string& name = "s.json") {
    const fs::path p = dir_ / name;
    std::ofstream(p) << j.dump();
    return p.string();
  }
  std::string scenario_text(const std::string& text) {
    const fs::path p = dir_ / "raw.json";
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path out() const { return dir_ / "out"; }
  // No staging folder may be left beside the output.
  void expect_no_staging() const {
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().find("ovm-staging"), std::string::npos)
          << "left " << e.path();
    }
  }
  fs::path dir_;
};

// ---- 1. Boxes are decided exactly -----------------------------------------------------

TEST(ExactDecimals, CompareAgreesWithMpfrOnRandomDecimals) {
  std::mt19937_64 rng(20261215);
  auto random_decimal = [&](int max_digits) {
    std::string s = rng() % 2 ? "-" : "";
    const int n = 1 + static_cast<int>(rng() % max_digits);
    const int point = static_cast<int>(rng() % (n + 1));
    for (int i = 0; i < n; ++i) {
      if (i == point) s += ".";
      s += static_cast<char>('0' + rng() % 10);
    }
    if (rng() % 2) s += "e" + std::to_string(static_cast<int>(rng() % 41) - 20);
    return s;
  };
  mpfr_t a, b;
  mpfr_init2(a, 8192);  // exact for these lengths: no two distinct ones round together
  mpfr_init2(b, 8192);
  for (int i = 0; i < 20000; ++i) {
    const std::string x = random_decimal(i % 2 ? 6 : 120);
    // Often a near neighbour: the same digits with one more digit appended.
    const std::string y =
        rng() % 3 ? random_decimal(120)
                  : x + (x.find('e') == std::string::npos ? std::string("1") : std::string(""));
    ASSERT_EQ(mpfr_set_str(a, x.c_str(), 10, MPFR_RNDN), 0) << x;
    ASSERT_EQ(mpfr_set_str(b, y.c_str(), 10, MPFR_RNDN), 0) << y;
    const int want = mpfr_cmp(a, b);
    const int got = ovm::compare_decimal(x, y);
    ASSERT_EQ((want > 0) - (want < 0), got) << x << " vs " << y;
  }
  mpfr_clear(a);
  mpfr_clear(b);
}

TEST(ExactDecimals, FarBeyondAnyFixedPrecision) {
  const std::string one_plus = "1." + std::string(1300, '0') + "1";
  EXPECT_LT(ovm::compare_decimal("1", one_plus), 0);
  EXPECT_GT(ovm::compare_decimal(one_plus, "1"), 0);
  EXPECT_EQ(ovm::compare_decimal("1", "1." + std::string(1300, '0')), 0);
  // Both far below MPFR's smallest exponent, and distinct.
  EXPECT_LT(ovm::compare_decimal("1e-4000000000000", "2e-4000000000000"), 0);
  EXPECT_LT(ovm::compare_decimal("-2e-4000000000000", "-1e-4000000000000"), 0);
  EXPECT_EQ(ovm::compare_decimal("-0", "0.000"), 0);
  // Exponents of any length.
  EXPECT_LT(ovm::compare_decimal("1e-99999999999999999999", "1e-99999999999999999998"), 0);
  EXPECT_GT(ovm::compare_decimal("1e99999999999999999999", "9e99999999999999999998"), 0);
  EXPECT_FALSE(ovm::parse_decimal("1e"));
  EXPECT_FALSE(ovm::parse_decimal("1.2.3"));
  EXPECT_FALSE(ovm::parse_decimal("."));
}

TEST(ExactDecimals, AHairlineBoxStaysABox) {
  nlohmann::json j = default_json();
  j["x0"] = {"1", "1." + std::string(1300, '0') + "1"};
  const ovm::Scenario s = ovm::parse_scenario(j);
  EXPECT_TRUE(s.x0.is_box());
  EXPECT_GT(s.x0.enclosure().hi(), 1.0);  // contains the upper end, which exceeds 1
  j["x0"] = {"1." + std::string(1300, '0') + "1", "1"};
  EXPECT_THROW(ovm::parse_scenario(j), ovm::BadInput);
  j["y0"] = {"-1e-4000000000000", "-2e-4000000000000"};
  j["x0"] = "1";
  EXPECT_THROW(ovm::parse_scenario(j), ovm::BadInput);  // reversed, though both round to -0
}

TEST_F(OutputTrust, AFalseClaimOnAHairlineBoxIsNotProved) {
  nlohmann::json j = default_json();
  j["x0"] = {"1", "1." + std::string(1300, '0') + "1"};
  const RunResult r = run(exe("certify-constants") + " --scenario " + scenario(j) + " --out " +
                          out().string() + " -q --claim 'x_dagger <= 1'");
  EXPECT_EQ(r.status, 1) << r.output;
  const nlohmann::json c = nlohmann::json::parse(slurp(out() / "constants.json"));
  for (const auto& claim : c["claims"]) {
    if (claim["id"].get<std::string>().starts_with("user:")) {
      EXPECT_NE(claim["verdict"], "proved") << claim.dump();
    }
  }
}

// ---- 2. Certain digits ----------------------------------------------------------------

TEST(CertainDigits, APointIsExactOnlyWhenItsDoubleIsThoseDigits) {
  // The double nearest 0.1 is 0.1000000000000000055511151231257827...: not "0.1".
  const std::string tenth = ovm::certain_digits_latex(ovm::Interval(0.1));
  EXPECT_NE(tenth, "0.1");
  EXPECT_NE(tenth.find("\\ldots"), std::string::npos) << tenth;
  EXPECT_EQ(tenth.rfind("0.1000000000000000", 0), 0u) << tenth;
  EXPECT_EQ(ovm::certain_digits_latex(ovm::Interval(0.375)), "0.375");
  EXPECT_EQ(ovm::certain_digits_latex(ovm::Interval(3.0)), "3");
}

TEST(ShortBounds, OutwardAndContainingOnRandomIntervals) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  mpfr_t v, w, rad;
  for (mpfr_ptr p : {v, w, rad}) mpfr_init2(p, 8192);
  for (int i = 0; i < 5000; ++i) {
    const double a = u(rng) * std::pow(10.0, static_cast<int>(rng() % 40) - 20);
    const double b = a + std::fabs(u(rng)) * std::pow(10.0, static_cast<int>(rng() % 30) - 25);
    const ovm::Interval x(a, std::max(a, b));
    const ovm::ShortBounds s = ovm::short_bounds(x);
    mpfr_set_str(v, s.lo.c_str(), 10, MPFR_RNDU);  // the decimal lo, rounded up
    ASSERT_LE(mpfr_cmp_d(v, x.lo()), 0) << s.lo << " > " << x.lo();
    mpfr_set_str(v, s.hi.c_str(), 10, MPFR_RNDD);
    ASSERT_GE(mpfr_cmp_d(v, x.hi()), 0) << s.hi << " < " << x.hi();
    mpfr_set_str(w, s.mid.c_str(), 10, MPFR_RNDN);
    mpfr_set_str(rad, s.rad.c_str(), 10, MPFR_RNDN);
    mpfr_sub(v, w, rad, MPFR_RNDU);
    ASSERT_LE(mpfr_cmp_d(v, x.lo()), 0) << s.mid << " - " << s.rad << " > " << x.lo();
    mpfr_add(v, w, rad, MPFR_RNDD);
    ASSERT_GE(mpfr_cmp_d(v, x.hi()), 0) << s.mid << " + " << s.rad << " < " << x.hi();
  }
  for (mpfr_ptr p : {v, w, rad}) mpfr_clear(p);
}

// ---- 3. Options whose arithmetic overflows ---------------------------------------------

TEST_F(OutputTrust, HugeOrTinyNoiseIsRefusedNotRefuted) {
  for (const char* eps : {"1e300", "1e-200", "1e200,1"}) {
    const RunResult r = run(exe("check-stochastic") + " --scenario " + default_scenario_file() +
                            " --out " + out().string() + " --eps " + eps);
    EXPECT_EQ(r.status, 2) << eps << "\n" << r.output;
    EXPECT_NE(r.output.find("--eps"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out()));
  }
}

// ---- 4 and 6. Exit status 3, output folders as one unit --------------------------------

TEST_F(OutputTrust, AFailedWriteExitsThreeAndKeepsTheOldOutput) {
  ASSERT_EQ(run(exe("certify-barrier") + " -q --scenario " + default_scenario_file() + " --out " +
                out().string())
                .status,
            0);
  const auto before = snapshot(out());
  ASSERT_TRUE(before.count("barrier.png"));
  // A file-size limit makes every write past 4 KiB fail (EFBIG), as a full disk would.
  const RunResult r = run("trap '' XFSZ; ulimit -f 8; " + exe("certify-barrier") +
                          " -q --scenario " + default_scenario_file() + " --out " + out().string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("I/O error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("unchanged"), std::string::npos) << r.output;
  EXPECT_EQ(snapshot(out()), before);
  expect_no_staging();
}

TEST_F(OutputTrust, ANewRunReplacesTheWholeFolder) {
  ASSERT_EQ(run(exe("certify-barrier") + " -q --scenario " + default_scenario_file() + " --out " +
                out().string())
                .status,
            0);
  ASSERT_TRUE(fs::exists(out() / "barrier.png"));
  ASSERT_EQ(run(exe("certify-constants") + " -q --scenario " + default_scenario_file() + " --out " +
                out().string())
                .status,
            0);
  std::set<std::string> names;
  for (const auto& [name, text] : snapshot(out())) names.insert(name);
  EXPECT_EQ(names, (std::set<std::string>{".ovmcert-output", "constants.json", "constants.md"}));
  expect_no_staging();
}

TEST_F(OutputTrust, AKilledRunLeavesTheOldOrTheNewOutputWhole) {
  ASSERT_EQ(run(exe("certify-constants") + " -q --scenario " + default_scenario_file() + " --out " +
                out().string())
                .status,
            0);
  const auto old_output = snapshot(out());
  for (const char* delay : {"0.05", "0.4"}) {
    run(exe("certify-region") + " -q --scenario " + default_scenario_file() + " --out " +
        out().string() + " & pid=$!; sleep " + delay + "; kill -9 $pid; wait $pid");
    const auto now = snapshot(out());
    const bool is_old = now == old_output;
    const bool is_new = now.size() == 3 && now.count("region.json") && now.count("region.md");
    EXPECT_TRUE(is_old || is_new) << "a mix after a kill at " << delay << " s";
  }
  // The next run removes what the killed ones left beside --out.
  ASSERT_EQ(run(exe("certify-constants") + " -q --scenario " + default_scenario_file() + " --out " +
                out().string())
                .status,
            0);
  expect_no_staging();
}

TEST_F(OutputTrust, AFolderOfSomeoneElsesFilesIsNeverReplaced) {
  fs::create_directories(out());
  std::ofstream(out() / "thesis.tex") << "my work";
  const RunResult r = run(exe("certify-constants") + " --scenario " + default_scenario_file() +
                          " --out " + out().string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("did not write"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(out() / "thesis.tex"), "my work");
}

// ---- 7. Figures: no shell, failures told apart, Ctrl-C --------------------------------

class FakeGnuplot : public OutputTrust {
 protected:
  // A stand-in gnuplot on PATH that runs `body` (a POSIX shell script).
  std::string with_gnuplot(const std::string& body) {
    const fs::path bin = dir_ / "bin";
    fs::create_directories(bin);
    std::ofstream(bin / "gnuplot") << "#!/bin/sh\n" << body << "\n";
    fs::permissions(bin / "gnuplot", fs::perms::owner_all);
    return "PATH=" + bin.string() + " ";
  }
};

TEST_F(FakeGnuplot, AFailingGnuplotIsReportedAsAFailure) {
  const std::string env = with_gnuplot("exit 7");
  const RunResult r = run(env + exe("certify-barrier") + " -q --scenario " +
                          default_scenario_file() + " --out " + out().string());
  EXPECT_EQ(r.status, 0) << r.output;
  const std::string md = slurp(out() / "barrier.md");
  EXPECT_NE(md.find("gnuplot failed (exit status 7)"), std::string::npos) << md;
  EXPECT_EQ(md.find("not installed"), std::string::npos);
}

TEST_F(FakeGnuplot, AMissingGnuplotIsReportedAsMissing) {
  fs::create_directories(dir_ / "empty");
  const RunResult r = run("PATH=" + (dir_ / "empty").string() + " " + exe("certify-barrier") +
                          " -q --scenario " + default_scenario_file() + " --out " + out().string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(slurp(out() / "barrier.md").find("gnuplot was not found"), std::string::npos);
}

TEST_F(FakeGnuplot, InterruptedWhileDrawingExits130AndKeepsTheOldOutput) {
  ASSERT_EQ(run(exe("certify-constants") + " -q --scenario " + default_scenario_file() + " --out " +
                out().string())
                .status,
            0);
  const auto before = snapshot(out());
  // gnuplot writes half a PNG and is interrupted, as by Ctrl-C.
  const std::string env = with_gnuplot("printf 'PNG' > barrier.png; kill -INT $$");
  const RunResult r = run(env + exe("certify-barrier") + " -q --scenario " +
                          default_scenario_file() + " --out " + out().string());
  EXPECT_EQ(r.status, 130) << r.output;
  EXPECT_EQ(snapshot(out()), before);
  expect_no_staging();
}

TEST_F(OutputTrust, NoPathEverReachesAShell) {
  // The old code ran `cd '<out>' && gnuplot ...` through a shell.
  const fs::path evil = dir_ / "x';touch PWNED;'y";
  const RunResult r = run(exe("certify-barrier") + " -q --scenario " + default_scenario_file() +
                          " --out \"" + evil.string() + "\"");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(evil / "barrier.json"));
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    EXPECT_NE(e.path().filename(), "PWNED") << "a shell ran the injected command";
  }
  EXPECT_FALSE(fs::exists("PWNED"));
}

// ---- 8. Scenario files and options are checked before anything runs --------------------

TEST_F(OutputTrust, DuplicateUnknownAndOversizedScenariosAreBadInput) {
  const std::string dup =
      R"({"name":"t","alpha":"1","alpha":"2","beta":"1","d":"1","v0":"1","x0":"1","y0":"-1"})";
  RunResult r = run(exe("certify-constants") + " --scenario " + scenario_text(dup) + " --out " +
                    out().string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("\"alpha\" appears more than once"), std::string::npos) << r.output;
  nlohmann::json j = default_json();
  j["pahts"] = 10;
  r = run(exe("certify-constants") + " --scenario " + scenario(j) + " --out " + out().string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("unknown key \"pahts\""), std::string::npos) << r.output;
  j = default_json();
  j["name"] = std::string(2 << 20, 'a');
  r = run(exe("certify-constants") + " --scenario " + scenario(j) + " --out " + out().string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("larger than"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(OutputTrust, CertifyAllChecksEveryPartBeforeRunningAny) {
  nlohmann::json j = default_json();
  j["eps"] = {-1};
  const RunResult r =
      run(exe("certify-all") + " --scenario " + scenario(j) + " --out " + out().string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output.find("running"), std::string::npos) << "a part ran first:\n" << r.output;
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(OutputTrust, SeedsOutsideTheirRangeAreBadInput) {
  for (const char* seed : {"-1", "18446744073709551616", "1e3", "12x"}) {
    const RunResult r = run(exe("check-stochastic") + " --scenario " + default_scenario_file() +
                            " --out " + out().string() + " --seed " + seed);
    EXPECT_EQ(r.status, 2) << seed << "\n" << r.output;
    EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out()));
  }
}

// ---- 9. Quiet means quiet; no carriage returns off a terminal -------------------------

TEST_F(OutputTrust, QuietPrintsNothingAndLogsHaveNoCarriageReturns) {
  const std::string args = " --scenario " + default_scenario_file() + " --out " + out().string() +
                           " --paths 200 --eps 1 --L 0.25";
  RunResult r = run(exe("check-stochastic") + args + " -q");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.output, "");
  r = run(exe("check-stochastic") + args);
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.output.find('\r'), std::string::npos);
}

// ---- 10. constants.tex for a paper ---------------------------------------------------

TEST_F(OutputTrust, ConstantsTexHasAPrefixEscapedNameVerdictsAndShortBounds) {
  nlohmann::json j = default_json();
  j["name"] = "50% of {cars}\n\\end{document}";
  j["paths"] = 200;
  j["eps"] = {1};
  j["L"] = {0.25};
  const RunResult r = run(exe("certify-all") + " -q --tex-prefix ovmB --scenario " + scenario(j) +
                          " --out " + out().string());
  ASSERT_LE(r.status, 1) << r.output;
  const std::string tex = slurp(out() / "constants.tex");
  EXPECT_NE(tex.find("\\newcommand{\\ovmBYbar}{1.985145031234068\\ldots}"), std::string::npos)
      << tex;
  EXPECT_NE(tex.find("\\newcommand{\\ovmBYbarLo}{1.98514}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\newcommand{\\ovmBYbarHi}{1.98515}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\newcommand{\\ovmBYbarVerdict}{proved}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\newcommand{\\ovmBYbarPM}{"), std::string::npos) << tex;
  EXPECT_EQ(tex.find("{\\ovmYbar}"), std::string::npos);
  EXPECT_NE(tex.find("50\\% of \\{cars\\} \\textbackslash{}end\\{document\\}"), std::string::npos)
      << tex;
  EXPECT_EQ(tex.find("\\end{document}"), std::string::npos);
  // Every line is a comment or one balanced \newcommand.
  std::istringstream lines(tex);
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("%")) continue;
    EXPECT_TRUE(line.starts_with("\\newcommand{\\ovmB")) << line;
    int depth = 0;
    for (std::size_t i = 0; i < line.size() && line[i] != '%'; ++i) {
      if (line[i] == '\\' && i + 1 < line.size()) {
        ++i;
        continue;
      }
      depth += line[i] == '{' ? 1 : line[i] == '}' ? -1 : 0;
      EXPECT_GE(depth, 0) << line;
    }
    EXPECT_EQ(depth, 0) << line;
  }
  const RunResult bad = run(exe("certify-all") + " --tex-prefix ovm2 --scenario " +
                            default_scenario_file() + " --out " + (dir_ / "o2").string());
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--tex-prefix"), std::string::npos);
}

TEST(Version, EveryExecutablePrintsItsVersion) {
  for (const char* name : {"certify-constants", "certify-barrier", "certify-region",
                           "check-stochastic", "certify-all"}) {
    const RunResult r = run(exe(name) + " --version");
    EXPECT_EQ(r.status, 0) << name;
    EXPECT_EQ(r.output.rfind("ovmcert ", 0), 0u) << name << ": " << r.output;
  }
}

}  // namespace
