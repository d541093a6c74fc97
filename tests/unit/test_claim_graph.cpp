// The claim graph (claim_graph.hpp, part_claims.hpp): claims evaluated in dependency order, a
// claim proved only when the claims it uses are, cycles and unknown ids found, every
// registered part's declarations checked against the paper's uses (blueprint/labels.json), and
// the declared uses of the parts at work (barrier, stochastic, rare, sharpness).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "ovm/certificates/barrier.hpp"
#include "ovm/certificates/blueprint.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/certificates/part_claims.hpp"
#include "ovm/certificates/rare.hpp"
#include "ovm/certificates/registry.hpp"
#include "ovm/certificates/sharpness.hpp"
#include "ovm/certificates/stochastic.hpp"

namespace {

using ovm::Claim;
using ovm::ClaimDecl;
using ovm::ClaimRule;
using ovm::ClaimUses;
using ovm::Verdict;

// A fake part: each claim's own verdict is set by the test; the order of evaluation recorded.
struct FakeCtx {
  std::map<std::string, Verdict> own;
  std::vector<std::string> evaluated;
  std::string read_by_C;  // what claim C read of its use
};

Claim fake(FakeCtx& x, const std::string& id) {
  x.evaluated.push_back(id);
  Claim c;
  c.id = id;
  c.verdict = x.own.at(id);
  c.margin = ovm::Interval(1.0);
  c.details = {{"own_result", 42}};
  return c;
}
Claim fake_A(FakeCtx& x, const ClaimUses&) {
  return fake(x, "A");
}
Claim fake_B(FakeCtx& x, const ClaimUses&) {
  return fake(x, "B");
}
Claim fake_C(FakeCtx& x, const ClaimUses& u) {
  x.read_by_C = to_string(u.claim("B").verdict);
  return fake(x, "C");
}
Claim fake_D(FakeCtx& x, const ClaimUses& u) {
  u.claim("A");  // not declared: an internal error
  return fake(x, "D");
}

// C uses B uses A; listed out of order so that the evaluation order must be computed.
const std::vector<ClaimRule<FakeCtx>> kRules = {
    {{"C", {"B"}, ""}, fake_C},
    {{"B", {"A", "elsewhere"}, ""}, fake_B},
    {{"A", {}, ""}, fake_A},
};

std::map<std::string, Claim> by_id(const std::vector<Claim>& claims) {
  std::map<std::string, Claim> m;
  for (const Claim& c : claims) m[c.id] = c;
  return m;
}

}  // namespace

TEST(ClaimGraph, EvaluatesInDependencyOrderAndKeepsTheTableOrder) {
  FakeCtx x{{{"A", Verdict::proved}, {"B", Verdict::proved}, {"C", Verdict::proved}}, {}, {}};
  const std::vector<Claim> out = ovm::run_claims(kRules, x);
  EXPECT_EQ(x.evaluated, (std::vector<std::string>{"A", "B", "C"}));
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].id, "C");
  EXPECT_EQ(out[2].id, "A");
  for (const Claim& c : out) EXPECT_EQ(c.verdict, Verdict::proved) << c.id;
  EXPECT_EQ(out[1].uses, (std::vector<std::string>{"A", "elsewhere"}));
  // A use no claim of the part answers is listed, unchecked, for certify-all.
  EXPECT_EQ(out[1].details["uses_elsewhere"], nlohmann::json::array({"elsewhere"}));
  EXPECT_FALSE(out[0].details.contains("uses_elsewhere"));
}

TEST(ClaimGraph, AClaimWhoseUseFailsIsNotProved) {
  for (const Verdict bad : {Verdict::refuted, Verdict::inconclusive, Verdict::consistent}) {
    FakeCtx x{{{"A", bad}, {"B", Verdict::proved}, {"C", Verdict::proved}}, {}, {}};
    const auto out = by_id(ovm::run_claims(kRules, x));
    EXPECT_EQ(out.at("A").verdict, bad);
    // B is proved by its own computation, but it uses A: inconclusive, with the reason.
    EXPECT_EQ(out.at("B").verdict, Verdict::inconclusive) << to_string(bad);
    EXPECT_EQ(out.at("B").details["why"], "it uses A, which is " + to_string(bad));
    EXPECT_EQ(out.at("B").details["verdict_before_uses"], "proved");
    EXPECT_EQ(out.at("B").details["own_result"], 42);  // its own results stay
    ASSERT_TRUE(out.at("B").margin.has_value());
    // Transitively: C reads B's verdict after the downgrade, and is not proved either.
    EXPECT_EQ(x.read_by_C, "inconclusive");
    EXPECT_EQ(out.at("C").verdict, Verdict::inconclusive);
    EXPECT_EQ(out.at("C").details["why"], "it uses B, which is inconclusive");
  }
}

TEST(ClaimGraph, EmpiricalChecksRestOnEmpiricalOnesButProofsDoNot) {
  FakeCtx x{
      {{"A", Verdict::consistent}, {"B", Verdict::consistent}, {"C", Verdict::refuted}}, {}, {}};
  const auto out = by_id(ovm::run_claims(kRules, x));
  EXPECT_EQ(out.at("B").verdict, Verdict::consistent);
  EXPECT_EQ(out.at("C").verdict, Verdict::refuted);  // a refutation needs no premise
  EXPECT_FALSE(out.at("C").details.contains("verdict_before_uses"));
  x = FakeCtx{
      {{"A", Verdict::refuted}, {"B", Verdict::consistent}, {"C", Verdict::proved}}, {}, {}};
  const auto out2 = by_id(ovm::run_claims(kRules, x));
  EXPECT_EQ(out2.at("B").verdict, Verdict::inconclusive);
  EXPECT_EQ(out2.at("B").details["verdict_before_uses"], "consistent");
}

TEST(ClaimGraph, CyclesDuplicatesAndUndeclaredReadsAreInternalErrors) {
  const std::vector<ClaimDecl> cycle = {{"A", {"C"}, ""}, {"B", {"A"}, ""}, {"C", {"B"}, ""}};
  const std::vector<std::string> c = ovm::claim_cycle(cycle);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.front(), c.back());
  EXPECT_THROW(ovm::claim_order(cycle), std::logic_error);
  EXPECT_THROW(ovm::claim_order({{"A", {}, ""}, {"A", {}, ""}}), std::logic_error);
  EXPECT_THROW(ovm::claim_order({{"A", {"A"}, ""}}), std::logic_error);
  EXPECT_TRUE(ovm::claim_cycle({{"A", {"B"}, ""}, {"B", {}, ""}}).empty());
  FakeCtx x{{{"A", Verdict::proved}, {"D", Verdict::proved}}, {}, {}};
  const std::vector<ClaimRule<FakeCtx>> undeclared = {{{"A", {}, ""}, fake_A},
                                                      {{"D", {}, ""}, fake_D}};
  EXPECT_THROW(ovm::run_claims(undeclared, x), std::logic_error);
}

// Every registered part declares its claims; the declarations are acyclic, name known claims,
// and cover the paper's uses: for a claim whose id is a label, every label that label uses
// (blueprint/labels.json) and that some part computes is a declared use. A declared use beyond
// the paper's is documented (the declaration's note says why).
TEST(ClaimGraph, EveryRegisteredPartDeclaresItsClaimsAndThePapersUses) {
  std::set<std::string> computed;
  for (const ovm::PartClaims& pc : ovm::part_claims()) {
    EXPECT_NO_THROW(ovm::claim_order(pc.claims)) << pc.part;
    for (const ClaimDecl& d : pc.claims) computed.insert(d.id);
  }
  for (const ovm::RegisteredProof& rp : ovm::registered_proofs()) {
    EXPECT_NE(ovm::find_part_claims(rp.name), nullptr) << rp.name << " declares no claims";
  }
  std::map<std::string, const ovm::BlueprintLabel*> label;
  for (const ovm::BlueprintLabel& l : ovm::blueprint_labels()) label[l.id] = &l;
  for (const ovm::PartClaims& pc : ovm::part_claims()) {
    for (const ClaimDecl& d : pc.claims) {
      for (const std::string& u : d.uses) {
        EXPECT_TRUE(computed.count(u)) << pc.part << ": " << d.id << " uses unknown " << u;
      }
      const auto it = label.find(d.id);
      if (it == label.end()) continue;
      const std::vector<std::string>& paper = it->second->uses;
      for (const std::string& u : paper) {
        if (!computed.count(u)) continue;
        EXPECT_NE(std::find(d.uses.begin(), d.uses.end(), u), d.uses.end())
            << d.id << " does not declare the paper's use " << u;
      }
      for (const std::string& u : d.uses) {
        if (std::find(paper.begin(), paper.end(), u) != paper.end()) continue;
        EXPECT_NE(d.note.find(u), std::string::npos)
            << d.id << " uses " << u << " beyond the paper without a note";
      }
    }
  }
}

TEST(ClaimGraph, ThePartsComputeWhatTheyDeclare) {
  const ovm::Certificate b = ovm::certify_barrier(ovm::default_scenario());
  const auto decls = ovm::barrier_claim_decls();
  ASSERT_EQ(b.claims.size(), decls.size());
  for (std::size_t i = 0; i < decls.size(); ++i) {
    EXPECT_EQ(b.claims[i].id, decls[i].id);
    EXPECT_EQ(b.claims[i].uses, decls[i].uses);
    EXPECT_EQ(b.claims[i].verdict, Verdict::proved) << b.claims[i].id;
  }
  const nlohmann::json j = b.to_json();
  EXPECT_EQ(j["claims"][1]["uses"],
            nlohmann::json::array({"E:stochasticbarrier", "E:fbound", "E:fprimebound"}));
  EXPECT_EQ(j["claims"][1]["details"]["uses_elsewhere"],
            nlohmann::json::array({"E:fbound", "E:fprimebound"}));
}

// A real dependency failing: the constants part's E:fprimebound tampered to inconclusive; in
// certify-all the barrier claims that use it (and what uses them) are no longer proved, and
// the report's graph has the declared edges.
TEST(ClaimGraph, ADependencyOfAnotherPartFailingDowngradesItsUsers) {
  const ovm::Scenario s = ovm::default_scenario();
  std::vector<ovm::Certificate> parts = {ovm::certify_constants(s), ovm::certify_barrier(s)};
  std::vector<ovm::Certificate> honest = parts;
  ovm::resolve_uses_across_parts(honest);
  for (const Claim& c : honest[1].claims) {
    EXPECT_EQ(c.verdict, Verdict::proved) << c.id;
    EXPECT_FALSE(c.details.contains("uses_elsewhere")) << c.id;
  }
  for (Claim& c : parts[0].claims) {
    if (c.id == "E:fprimebound") c.verdict = Verdict::inconclusive;
  }
  const ovm::Certificate report = ovm::assemble_report(s, parts);
  ovm::resolve_uses_across_parts(parts);
  const auto out = by_id(parts[1].claims);
  EXPECT_EQ(out.at("E:stochasticbarrier").verdict, Verdict::proved);
  EXPECT_EQ(out.at("L:stochasticbarrier").verdict, Verdict::inconclusive);
  EXPECT_EQ(out.at("L:stochasticbarrier").details["why"],
            "it uses E:fprimebound, which is inconclusive");
  for (const char* id : {"E:philowerbound", "E:barrierbounds", "L:phiprops", "E:phibds"}) {
    EXPECT_EQ(out.at(id).verdict, Verdict::inconclusive) << id;
  }
  for (const Claim& c : report.claims) {
    if (c.id == "E:phibds") {
      EXPECT_EQ(c.verdict, Verdict::inconclusive);
    }
  }
  // The graph: the declared uses of each computed claim are edges (bold).
  const std::string dot = ovm::blueprint_dot(report.extra["blueprint"]);
  EXPECT_NE(dot.find("\"E:fprimebound\" -> \"L:stochasticbarrier\" [penwidth=2"),
            std::string::npos);
  EXPECT_NE(dot.find("\"L:stochasticbarrier\" -> \"E:lowerbarrier\" [penwidth=2"),
            std::string::npos);  // declared in the code beyond the paper's uses
}

// E:xbar rests on R:Pstructure (the paper defines xbar by it, and over the 6-D box of issue 9
// its bracket is R:Pstructure's test): declared, so that with R:Pstructure refuted or
// inconclusive E:xbar is not proved (its own verdict kept), nor E:levelsetscompact after it.
TEST(ClaimGraph, PStructureNotProvedDowngradesXbar) {
  // The default scenario (E:xbar by Krawczyk) and the box (by the bracket).
  for (const auto& [file, bracket] :
       {std::pair{"default.json", false}, std::pair{"atlas-box-6d.json", true}}) {
    const ovm::Certificate c = ovm::certify_constants(
        ovm::load_scenario(std::string(OVM_SOURCE_DIR) + "/scenarios/" + file));
    const auto honest = by_id(c.claims);
    EXPECT_EQ(honest.at("E:xbar").uses, std::vector<std::string>{"R:Pstructure"}) << file;
    EXPECT_EQ(honest.at("E:xbar").verdict, Verdict::proved) << file;
    EXPECT_EQ(honest.at("E:xbar").details.contains("bracket"), bracket) << file;
    for (const Verdict v : {Verdict::refuted, Verdict::inconclusive}) {
      std::vector<ovm::Certificate> parts = {c};
      for (Claim& cl : parts[0].claims) {
        if (cl.id == "R:Pstructure") cl.verdict = v;
      }
      ovm::resolve_uses_across_parts(parts);
      const auto out = by_id(parts[0].claims);
      const Claim& xbar = out.at("E:xbar");
      EXPECT_EQ(xbar.verdict, Verdict::inconclusive) << file;
      EXPECT_EQ(xbar.details["why"], "it uses R:Pstructure, which is " + to_string(v)) << file;
      EXPECT_EQ(xbar.details["verdict_before_uses"], "proved") << file;
      EXPECT_EQ(out.at("E:levelsetscompact").verdict, Verdict::inconclusive) << file;
    }
  }
}

TEST(ClaimGraph, TheStochasticPartResolvesTheBarrierClaimsItHolds) {
  ovm::StochasticOptions o = ovm::stochastic_options(ovm::default_scenario());
  o.eps = {1.0};
  o.L = {0.05};
  o.paths = 40;
  const ovm::Certificate c = ovm::check_stochastic(ovm::default_scenario(), o);
  const auto out = by_id(c.claims);
  const Claim& lc = out.at("P:longcollision");
  EXPECT_EQ(lc.uses, (std::vector<std::string>{"E:phibds", "L:phiprops", "E:digammaclaim"}));
  EXPECT_EQ(lc.details["uses_elsewhere"], nlohmann::json::array({"E:digammaclaim"}));
  EXPECT_EQ(lc.verdict, Verdict::consistent);
  EXPECT_EQ(out.at("T:main").verdict, Verdict::consistent);
}

// check-rare: each bound claim rests on the AMS/brute-force validation (declared), recorded on
// the claims of a real run; when the validation fails, a consistent bound check is no longer
// consistent (inconclusive, with the reason), and a refutation stays.
TEST(ClaimGraph, RareBoundChecksRestOnTheBruteForceValidation) {
  ovm::RareOptions o;
  o.eps = {0.8};
  o.L = 0.5;
  o.dt = 0.002;
  o.particles = 10;
  o.replicas = 3;
  o.mc_paths = 500;
  o.rates = false;
  o.r = {0.5};  // X < phi_lower/2 by L = 0.5 goes extinct: AMS/brute-force would start inconclusive
  ovm::Certificate c = ovm::check_rare(ovm::default_scenario(), o);
  const auto decls = ovm::rare_claim_decls();
  ASSERT_EQ(c.claims.size(), decls.size());
  for (std::size_t i = 0; i < decls.size(); ++i) {
    EXPECT_EQ(c.claims[i].id, decls[i].id);
    EXPECT_EQ(c.claims[i].uses, decls[i].uses);
  }
  ASSERT_EQ(c.claims[0].id, "AMS/brute-force");
  for (std::size_t i = 1; i < c.claims.size(); ++i) {
    EXPECT_EQ(c.claims[i].uses, (std::vector<std::string>{"AMS/brute-force"}));
    c.claims[i].verdict = i == 1 ? Verdict::consistent : Verdict::refuted;
  }
  c.claims[0].verdict = Verdict::refuted;
  std::vector<ovm::Certificate> parts = {c};
  ovm::resolve_uses_across_parts(parts);
  const auto out = by_id(parts[0].claims);
  const Claim& exceed = out.at("T:Hbounded/exponential (AMS)");
  EXPECT_EQ(exceed.verdict, Verdict::inconclusive);
  EXPECT_EQ(exceed.details["why"], "it uses AMS/brute-force, which is refuted");
  EXPECT_EQ(exceed.details["verdict_before_uses"], "consistent");
  EXPECT_EQ(out.at("T:main/near-collision (AMS)").verdict, Verdict::refuted);
}

// certify-sharpness: both brackets use L:stochasticbarrier of the barrier part; with it not
// proved, neither is reported proved.
TEST(ClaimGraph, SharpnessClaimsRestOnTheBarrierPart) {
  const ovm::Scenario s = ovm::default_scenario();
  ovm::SharpnessOptions o;
  o.bracket.rel_tol = 1e-2;
  o.figure_points = 0;
  const ovm::Certificate sharp = ovm::certify_sharpness(s, o);
  const auto decls = ovm::sharpness_claim_decls();
  ASSERT_EQ(sharp.claims.size(), decls.size());
  for (std::size_t i = 0; i < decls.size(); ++i) {
    EXPECT_EQ(sharp.claims[i].id, decls[i].id);
    EXPECT_EQ(sharp.claims[i].uses, (std::vector<std::string>{"L:stochasticbarrier"}));
    EXPECT_EQ(sharp.claims[i].verdict, Verdict::proved) << sharp.claims[i].id;
    EXPECT_EQ(sharp.claims[i].details["uses_elsewhere"],
              nlohmann::json::array({"L:stochasticbarrier"}));
  }
  std::vector<ovm::Certificate> honest = {ovm::certify_barrier(s), sharp};
  std::vector<ovm::Certificate> tampered = honest;
  ovm::resolve_uses_across_parts(honest);
  for (const Claim& c : honest[1].claims) {
    EXPECT_EQ(c.verdict, Verdict::proved) << c.id;
    EXPECT_FALSE(c.details.contains("uses_elsewhere")) << c.id;
  }
  for (Claim& c : tampered[0].claims) {
    if (c.id == "L:stochasticbarrier") c.verdict = Verdict::inconclusive;
  }
  ovm::resolve_uses_across_parts(tampered);
  for (const Claim& c : tampered[1].claims) {
    EXPECT_EQ(c.verdict, Verdict::inconclusive) << c.id;
    EXPECT_EQ(c.details["why"], "it uses L:stochasticbarrier, which is inconclusive");
    EXPECT_EQ(c.details["verdict_before_uses"], "proved");
  }
}
