// The edges of the parameter range: every executable ends in a verdict on scenarios/edge-*.json
// (never an internal error), the point scenarios prove every claim, and the forms that make
// this possible (the Taylor form of P, level_root over wide w, V^-1 for small v, the
// Krawczyk uniqueness box, the guards) are checked against independent computations.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "mpfr_ref.hpp"
#include "ovm/certificates/guard.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/prover.hpp"
#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;
using testing_support::run;

std::string exe(const std::string& name) {
  return (fs::path(OVM_BINARY_DIR) / name).string();
}
std::string scenario_file(const std::string& name) {
  return (fs::path(OVM_SOURCE_DIR) / "scenarios" / (name + ".json")).string();
}
fs::path out_dir(const std::string& tag) {
  return fs::temp_directory_path() / ("ovm-test-edges-" + tag);
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Runs `tool` on the scenario; returns its certificate. No internal error, a verdict for
// every claim, and the exit status that the verdicts imply.
nlohmann::json certify(const std::string& tool, const std::string& proof,
                       const std::string& scenario, const std::string& options = "") {
  const fs::path out = out_dir(tool + "-" + scenario);
  const auto r = run(exe(tool) + " --scenario " + scenario_file(scenario) + " --out " +
                     out.string() + " -q " + options);
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << tool << " " << r.output;
  EXPECT_TRUE(r.status == 0 || r.status == 1) << tool << " " << scenario << ": " << r.output;
  const nlohmann::json j = read_json(out / (proof + ".json"));
  EXPECT_FALSE(j["claims"].empty());
  bool all = true;
  for (const auto& c : j["claims"]) {
    const std::string v = c["verdict"];
    EXPECT_TRUE(v == "proved" || v == "consistent" || v == "inconclusive" || v == "refuted");
    all = all && (v == "proved" || v == "consistent");
  }
  EXPECT_EQ(r.status, all ? 0 : 1) << tool << " " << scenario;
  return j;
}

// The claims that are not proved, apart from the symbolic-identity checks on covers
// (".../closed-form", ".../derivative"), which may stay inconclusive at an extreme point (at
// beta = 1e-8 phi_dagger turns within 1e-4 of y = K0 and the cover runs out of boxes) but must
// never be refuted.
std::vector<std::string> unproved(const nlohmann::json& j) {
  std::vector<std::string> out;
  for (const auto& c : j["claims"]) {
    const std::string id = c["id"];
    const bool identity = id.ends_with("/closed-form") || id.ends_with("/derivative");
    if (identity && c["verdict"] != "refuted") continue;
    if (c["verdict"] != "proved") out.push_back(id);
  }
  return out;
}

class EdgePoint : public ::testing::TestWithParam<std::string> {};

// Extreme but valid points: every claim of the constants, barrier and region parts proves.
TEST_P(EdgePoint, EveryClaimProves) {
  for (const auto& [tool, proof] :
       {std::pair{"certify-constants", "constants"}, std::pair{"certify-barrier", "barrier"},
        std::pair{"certify-region", "region"}}) {
    const nlohmann::json j = certify(tool, proof, GetParam());
    EXPECT_TRUE(unproved(j).empty()) << tool << " " << GetParam() << ": " << unproved(j)[0];
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, EdgePoint,
                         ::testing::Values("edge-v0-high", "edge-v0-low", "edge-v0-tiny",
                                           "edge-alpha-low", "edge-beta-high", "edge-beta-tiny",
                                           "edge-x0-low", "edge-y0-low"));

// Wide boxes: verdicts for every claim (inconclusive where the box is too wide), constants
// enclosed, and the simulation runs.
TEST(EdgeBox, WideBoxesEndInVerdicts) {
  for (const std::string s : {"edge-wide-box", "edge-alpha-wide"}) {
    const nlohmann::json c = certify("certify-constants", "constants", s);
    EXPECT_EQ(c["claims"].size(), 7u);
    for (const char* k : {"ybar", "h0", "phi_lower", "varpi_dagger"}) {
      EXPECT_TRUE(c["constants"][k]["lo"].is_number()) << s << " " << k;
      EXPECT_TRUE(c["constants"][k]["hi"].is_number()) << s << " " << k;
    }
    EXPECT_EQ(certify("certify-barrier", "barrier", s)["claims"].size(), 8u);
    const nlohmann::json r = certify("certify-region", "region", s, "--max-parameter-boxes 1");
    EXPECT_EQ(unproved(r), std::vector<std::string>{"E:digammaclaim"}) << s;
    certify("check-stochastic", "stochastic", s, "--paths 64");
  }
}

TEST(EdgeBox, RegionThreadsOutOfRangeIsBadInput) {
  for (const char* t : {"-1", "1025", "two"}) {
    const auto r = run(exe("certify-region") + " --scenario " + scenario_file("default") +
                       " --out " + out_dir("threads").string() + " --threads " + t);
    EXPECT_EQ(r.status, 2) << t << ": " << r.output;
  }
}

// h0 >= 0 however wide the box, so ybar = sqrt(2 (h0 + 1)) is defined (it was not: the
// formula's two log cosh terms cancel to below 0 on the box of edge-wide-box).
TEST(EdgeForms, PotentialTaylorFormContainsMpfrAndIsNonnegative) {
  const auto box = ovm::load_scenario(scenario_file("edge-wide-box")).enclosure();
  const ovm::Interval h = ovm::h0(box);
  EXPECT_GE(h.lo(), 0.0);
  EXPECT_NO_THROW((void)ovm::ybar(box));
  // At points: the tight P against P at 256 bits.
  for (const char* v0 : {"0.5", "1", "1.5", "1.9"}) {
    const ref::Model m("1", "1", "1", v0, "1", "-1");
    const auto p =
        ovm::make_params(ovm::Interval(1.0), ovm::Interval(1.0), ovm::Interval(1.0),
                         ovm::Interval::from_decimal(v0), ovm::Interval(1.0), ovm::Interval(-1.0));
    for (double x : {0.01, 0.5, 1.0, 2.0, 2.3, 5.0}) {
      const ovm::Interval P = ovm::potential_tight(p, ovm::Interval(x));
      EXPECT_TRUE(ref::inside(m.P(ref::Big(x)), P)) << v0 << " " << x;
      EXPECT_GE(P.lo(), 0.0);
    }
  }
}

TEST(EdgeForms, VInverseIsTightForSmallV) {
  for (const char* v0 : {"1e-12", "1e-6", "0.5", "1.9", "1.96"}) {
    const ref::Model m("1", "1", "1", v0, "1", "-1");
    const auto p =
        ovm::make_params(ovm::Interval(1.0), ovm::Interval(1.0), ovm::Interval(1.0),
                         ovm::Interval::from_decimal(v0), ovm::Interval(1.0), ovm::Interval(-1.0));
    const ovm::Interval xi = ovm::x_inf(p);
    EXPECT_TRUE(ref::inside(m.x_inf(), xi)) << v0;
    EXPECT_LE(xi.width() / xi.mid(), 1e-13) << v0 << ": " << ovm::fmt_interval(xi);
  }
}

// level_root over a wide w that changes sign: no division by an interval containing 0, and
// the enclosure contains the root at sampled w (at 256 bits).
TEST(EdgeForms, LevelRootOverWideIntervals) {
  for (double beta : {1e-8, 1.0, 1e3}) {
    const auto p = ovm::make_params(ovm::Interval(1.0), ovm::Interval(beta), ovm::Interval(1.0),
                                    ovm::Interval(1.0), ovm::Interval(1.0), ovm::Interval(-1.0));
    const ovm::Interval W(-3.0, 2.0);
    const ovm::Interval r = ovm::level_root(p, W);
    using J = ovm::Jet<ovm::Interval>;
    EXPECT_NO_THROW((void)ovm::level_root(p, J::variable(W, 2)));
    for (double w : {-3.0, -1.0, -1e-9, 0.0, 1e-9, 0.5, 2.0}) {
      const ref::Big wb(w), four_ab = ref::Big(4.0) * ref::Big(beta);
      const ref::Big root = (wb + ref::sqrt(wb * wb + four_ab)) / ref::Big(2.0);
      EXPECT_TRUE(ref::inside(root, r)) << beta << " " << w;
    }
  }
}

// The uniqueness box grows far beyond the root's enclosure; two close zeros are never put in
// one box.
TEST(EdgeForms, KrawczykUniquenessBoxGrowsButNeverOverTwoZeros) {
  const auto k = ovm::krawczyk([](const auto& x) { return tanh(x) - 0.5; }, 0.5);
  ASSERT_TRUE(k.proved);
  EXPECT_GT(k.box.width(), 1e6 * k.root.width());
  EXPECT_TRUE(ref::inside(ref::atanh(ref::Big(0.5)), k.root));
  for (double gap : {1e-3, 1e-6}) {
    auto two = [gap](const auto& x) { return (x - 1.0) * (x - (1.0 + gap)); };
    const auto r = ovm::krawczyk(two, 1.0 - gap);
    if (r.proved) {
      EXPECT_FALSE(r.box.contains(1.0) && r.box.contains(1.0 + gap)) << gap;
    }
  }
}

TEST(EdgeGuards, DomainErrorsBecomeInconclusiveClaimsAndPiecewiseConstants) {
  const ovm::Claim c = ovm::guarded_claim("E:test", []() -> ovm::Claim {
    (void)sqrt(ovm::Interval(-1.0, 1.0));
    return {};
  });
  EXPECT_EQ(c.id, "E:test");
  EXPECT_EQ(c.verdict, ovm::Verdict::inconclusive);
  EXPECT_NE(c.details["why"].get<std::string>().find("sqrt"), std::string::npos);
  // A formula defined only on narrow pieces: enclosed as the hull over the pieces.
  const auto box = ovm::load_scenario(scenario_file("edge-wide-box")).enclosure();
  auto narrow = [](const ovm::Params<ovm::Interval>& q) {
    if (q.x0.width() > 0.5) throw ovm::DomainError("too wide");
    return sqr(q.x0);
  };
  std::string why;
  const auto v = ovm::enclose_over_pieces(box, narrow, &ovm::Interval::hull, &why);
  ASSERT_TRUE(v.has_value());
  EXPECT_LE(v->lo(), 0.25);
  EXPECT_GE(v->hi(), 4.0);
  auto never = [](const ovm::Params<ovm::Interval>&) -> ovm::Interval {
    throw ovm::DomainError("never defined");
  };
  EXPECT_FALSE(ovm::enclose_over_pieces(box, never, &ovm::Interval::hull, &why, 16).has_value());
  EXPECT_EQ(why, "never defined");
  const ovm::Constant k = ovm::constant_over_pieces("k", "a test", box, never);
  EXPECT_FALSE(std::isfinite(k.value.lo()));
  EXPECT_NE(k.note.find("not enclosed"), std::string::npos);
}

}  // namespace
