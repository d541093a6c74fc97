// The paper's blueprint (issue 11, items 11 and 14): the label list kept in the repository
// matches the paper's source, its dependency graph is acyclic, statuses are derived from the
// claims' verdicts and the statuses of the labels used, and the errata are escaped for LaTeX.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "ovm/certificates/blueprint.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> ids(const std::vector<ovm::BlueprintLabel>& labels) {
  std::set<std::string> out;
  for (const auto& l : labels) out.insert(l.id);
  return out;
}

// Every claim the blueprint names, with the given verdict (empirical-only labels consistent).
std::vector<ovm::Claim> all_claims(ovm::Verdict v) {
  std::vector<ovm::Claim> out;
  std::set<std::string> seen;
  for (const auto& l : ovm::blueprint_labels()) {
    for (const std::string& id : l.claims) {
      if (!seen.insert(id).second) continue;
      ovm::Claim c;
      c.id = id;
      c.verdict = l.coverage == "empirical" ? ovm::Verdict::consistent : v;
      c.details = {{"proof", "test"}};
      out.push_back(c);
    }
  }
  return out;
}

void set_verdict(std::vector<ovm::Claim>& claims, const std::string& id, ovm::Verdict v) {
  for (auto& c : claims) {
    if (c.id == id) c.verdict = v;
  }
}

std::string status(const nlohmann::json& bp, const std::string& id) {
  for (const auto& e : bp["labels"]) {
    if (e["id"] == id) return e["status"];
  }
  return "absent";
}

}  // namespace

TEST(Blueprint, LabelsEqualThoseOfThePaperSource) {
  const fs::path paper = fs::path(OVM_SOURCE_DIR) / ".." / "shared" / "paper";
  std::string tex;
  if (fs::is_directory(paper)) {
    for (const auto& e : fs::directory_iterator(paper)) {
      if (e.path().extension() == ".tex") tex += slurp(e.path());
    }
  }
  if (tex.empty()) GTEST_SKIP() << "the paper's source is not at " << paper;
  std::set<std::string> in_paper;
  const std::regex label_re(R"(\\label\{([^}]*)\})");
  for (auto it = std::sregex_iterator(tex.begin(), tex.end(), label_re);
       it != std::sregex_iterator(); ++it) {
    in_paper.insert((*it)[1].str());
  }
  EXPECT_GE(in_paper.size(), 90u);
  EXPECT_EQ(ids(ovm::blueprint_labels()), in_paper);
}

TEST(Blueprint, EmbeddedDataIsTheRepositoryFile) {
  const auto file = ovm::parse_blueprint(
      nlohmann::json::parse(slurp(fs::path(OVM_SOURCE_DIR) / "blueprint" / "labels.json")));
  EXPECT_EQ(ids(file), ids(ovm::blueprint_labels()));
  EXPECT_EQ(file.size(), ovm::blueprint_labels().size());
}

TEST(Blueprint, EveryUseNamesALabelAndTheGraphHasNoCycle) {
  const auto& labels = ovm::blueprint_labels();
  const std::set<std::string> known = ids(labels);
  for (const auto& l : labels) {
    for (const std::string& u : l.uses) EXPECT_TRUE(known.count(u)) << l.id << " uses " << u;
    if (l.coverage == "argument") {
      EXPECT_FALSE(l.argument.empty()) << l.id;
    }
  }
  EXPECT_TRUE(ovm::blueprint_cycle(labels).empty());
}

TEST(Blueprint, BadDataIsRefused) {
  nlohmann::json unknown_use = {{"labels",
                                 {{{"id", "A"},
                                   {"kind", "lemma"},
                                   {"statement", "a"},
                                   {"coverage", "definition"},
                                   {"uses", {"B"}}}}}};
  EXPECT_THROW(ovm::parse_blueprint(unknown_use), std::runtime_error);
  nlohmann::json cycle = {{"labels",
                           {{{"id", "A"},
                             {"kind", "lemma"},
                             {"statement", "a"},
                             {"coverage", "definition"},
                             {"uses", {"B"}}},
                            {{"id", "B"},
                             {"kind", "lemma"},
                             {"statement", "b"},
                             {"coverage", "definition"},
                             {"uses", {"A"}}}}}};
  EXPECT_THROW(ovm::parse_blueprint(cycle), std::runtime_error);
  std::vector<ovm::BlueprintLabel> raw(2);
  raw[0].id = "A";
  raw[0].uses = {"B"};
  raw[1].id = "B";
  raw[1].uses = {"A"};
  const auto c = ovm::blueprint_cycle(raw);
  ASSERT_GE(c.size(), 3u);
  EXPECT_EQ(c.front(), c.back());
  nlohmann::json bad_coverage = {
      {"labels",
       {{{"id", "A"}, {"kind", "lemma"}, {"statement", "a"}, {"coverage", "obviously"}}}}};
  EXPECT_THROW(ovm::parse_blueprint(bad_coverage), std::runtime_error);
}

TEST(Blueprint, StatusFollowsTheClaimsAndTheLabelsUsed) {
  const auto& labels = ovm::blueprint_labels();
  std::vector<ovm::Claim> claims = all_claims(ovm::Verdict::proved);
  nlohmann::json bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "E:philowerbound"), "proved");
  EXPECT_EQ(status(bp, "E:digammaclaim"), "proved");
  EXPECT_EQ(status(bp, "T:absorbing"), "proved");  // the planned flow claims light it up
  EXPECT_EQ(status(bp, "T:Hbounded"), "empirical");
  EXPECT_EQ(status(bp, "S:PSPD"), "structural");
  EXPECT_EQ(bp["counts"]["conditional"], 0) << bp["labels"].dump(1);

  // One inconclusive claim: the label is not proved, and neither is what uses it.
  set_verdict(claims, "L:stochasticbarrier", ovm::Verdict::inconclusive);
  bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "L:stochasticbarrier"), "inconclusive");
  EXPECT_EQ(status(bp, "E:philowerbound"), "conditional");
  EXPECT_EQ(status(bp, "L:phiprops"), "conditional");  // transitively, via E:philowerbound
  EXPECT_EQ(status(bp, "E:fbound"), "proved");

  set_verdict(claims, "E:philowerbound", ovm::Verdict::refuted);
  bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "E:philowerbound"), "refuted");

  // Without the flow part its labels are planned, and the arguments that use them conditional.
  claims = all_claims(ovm::Verdict::proved);
  std::erase_if(claims, [](const ovm::Claim& c) {
    return c.id == "T:absorbing" || c.id == "L:upperinvariant" || c.id == "P:decreasing";
  });
  bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "T:absorbing"), "planned");
  EXPECT_EQ(status(bp, "L:upperdriftright"), "conditional");

  // A proved label whose claim is missing from the report is not covered; users are not proved.
  claims = all_claims(ovm::Verdict::proved);
  std::erase_if(claims, [](const ovm::Claim& c) { return c.id == "E:fbound"; });
  bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "E:fbound"), "not covered");
  EXPECT_EQ(status(bp, "L:stochasticbarrier"), "conditional");

  // Optional checks: absent they change nothing; present and undecided they block "proved".
  claims = all_claims(ovm::Verdict::proved);
  EXPECT_EQ(status(ovm::blueprint_json(labels, claims), "E:stochasticbarrier"), "proved");
  ovm::Claim check;
  check.id = "E:stochasticbarrier/closed-form";
  check.verdict = ovm::Verdict::inconclusive;
  claims.push_back(check);
  bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "E:stochasticbarrier"), "inconclusive");
  EXPECT_EQ(status(bp, "L:stochasticbarrier"), "conditional");

  // Of two claims one missing: not proved.
  claims = all_claims(ovm::Verdict::proved);
  std::erase_if(claims, [](const ovm::Claim& c) { return c.id == "E:xbar"; });
  bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "E:levelsetscompact"), "inconclusive");
}

// A computation never raises a label above its declared coverage: an argued label whose claims
// are all proved stays argued (a residual bound checks the argument, it is not the identity).
TEST(Blueprint, AnArguedLabelStaysArguedWhenItsClaimsAreProved) {
  const auto& labels = ovm::blueprint_labels();
  const nlohmann::json bp = ovm::blueprint_json(labels, all_claims(ovm::Verdict::proved));
  int argued_with_claims = 0;
  for (const auto& l : labels) {
    if (l.coverage != "argument" || l.claims.empty()) continue;
    ++argued_with_claims;
    const std::string st = status(bp, l.id);
    EXPECT_TRUE(st == "argument" || st == "conditional") << l.id << ": " << st;
  }
  EXPECT_GT(argued_with_claims, 0);
}

// A definition rests on the labels it uses: when one of them is refuted, the definition and
// everything proved through it are no longer settled.
TEST(Blueprint, ADefinitionUsingARefutedLabelIsNotSettled) {
  const auto& labels = ovm::blueprint_labels();
  std::vector<ovm::Claim> claims = all_claims(ovm::Verdict::proved);
  EXPECT_EQ(status(ovm::blueprint_json(labels, claims), "E:philowerbound"), "proved");
  set_verdict(claims, "R:Pstructure", ovm::Verdict::refuted);
  const nlohmann::json bp = ovm::blueprint_json(labels, claims);
  EXPECT_EQ(status(bp, "R:Pstructure"), "refuted");
  bool some_definition_conditional = false;
  for (const auto& l : labels) {
    if (l.coverage == "definition" && status(bp, l.id) == "conditional") {
      some_definition_conditional = true;
    }
  }
  EXPECT_TRUE(some_definition_conditional);
  EXPECT_NE(status(bp, "E:philowerbound"), "proved");
}

TEST(Blueprint, ErrataAreKeyedByLabelAndEscapedForLatex) {
  ovm::Certificate part;
  part.proof = "constants";
  part.findings = {"Erratum (E:fbound): 50% & $x_1$ #3 {a} \\end{document} ~ ^ done",
                   "Sharpness of E:fprimebound and E:fbound.", "No label here."};
  const nlohmann::json errata = ovm::blueprint_errata(ovm::blueprint_labels(), {part});
  ASSERT_EQ(errata.size(), 3u);
  EXPECT_EQ(errata[0]["label"], "E:fbound");
  EXPECT_EQ(errata[0]["kind"], "erratum");
  EXPECT_EQ(errata[1]["label"], "E:fprimebound");
  EXPECT_EQ(errata[1]["kind"], "remark");
  EXPECT_EQ(errata[2]["label"], "general");
  const std::string tex = ovm::errata_tex(errata);
  const std::string line = tex.substr(tex.find("\\ovmErratum{E:fbound}{"));
  const std::string body = line.substr(0, line.find('\n'));
  EXPECT_NE(body.find("50\\% \\& \\$x\\_1\\$ \\#3 \\{a\\} \\textbackslash{}end\\{document\\}"),
            std::string::npos)
      << body;
  for (std::size_t i = 0; i < body.size(); ++i) {
    if (body[i] == '%' || body[i] == '#' || body[i] == '&' || body[i] == '$') {
      EXPECT_EQ(body[i - 1], '\\') << body;
    }
  }
  EXPECT_NE(tex.find("\\ovmRemark{E:fprimebound}{"), std::string::npos);
  EXPECT_EQ(tex.find("No label here"), std::string::npos);  // no label to attach it to
  EXPECT_NE(ovm::errata_markdown(errata).find("No label here"), std::string::npos);
}

TEST(Blueprint, CertifyAllWritesTheBlueprintAndErrata) {
  const fs::path dir = fs::temp_directory_path() / ("ovm-blueprint-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const nlohmann::json s = {{"name", "t"}, {"alpha", "1"}, {"beta", "1"}, {"d", "1"},
                            {"v0", "1"},   {"x0", "1"},    {"y0", "-1"},  {"paths", 200},
                            {"eps", {1}},  {"L", {0.25}}};
  std::ofstream(dir / "s.json") << s.dump();
  const testing_support::RunResult r =
      testing_support::run((fs::path(OVM_BINARY_DIR) / "certify-all").string() + " -q --scenario " +
                           (dir / "s.json").string() + " --out " + (dir / "out").string());
  ASSERT_LE(r.status, 1) << r.output;
  for (const char* f : {"blueprint.md", "blueprint.dot", "errata.md", "errata.tex"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  }
  const nlohmann::json report = nlohmann::json::parse(slurp(dir / "out" / "report.json"));
  ASSERT_TRUE(report.contains("blueprint"));
  EXPECT_EQ(report["blueprint"]["labels"].size(), ovm::blueprint_labels().size());
  EXPECT_EQ(status(report["blueprint"], "E:digammaclaim"), "proved");
  EXPECT_NE(slurp(dir / "out" / "report.md").find("## Blueprint"), std::string::npos);
  EXPECT_NE(slurp(dir / "out" / "blueprint.md").find("`E:philowerbound`"), std::string::npos);
  EXPECT_NE(slurp(dir / "out" / "blueprint.dot").find("\"L:stochasticbarrier\" -> "),
            std::string::npos);
  EXPECT_NE(slurp(dir / "out" / "errata.tex").find("\\ovmErratum{L:collision_avoid}"),
            std::string::npos);
  fs::remove_all(dir);
}
