// The atlas: exact piece bounds, the split rule, the d-scaling symmetry (against the model in
// double, independently of the provers), and end to end: certify-atlas on a narrow box,
// check-atlas accepting it and rejecting each kind of tampering, resumption from a
// checkpoint, independence of the thread and MPI rank counts, and refusal to prove.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "ovm/certificates/atlas.hpp"
#include "ovm/certificates/atlas_claims.hpp"
#include "ovm/certificates/part_claims.hpp"
#include "ovm/certificates/stochastic.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;
using namespace ovm;
using testing_support::run;

namespace {

TEST(Atlas, ExactDecimalIsTheDouble) {
  for (double x : {0.1, 1.0 / 3.0, -2.5, 1e-300, 5e-324, 1.7976931348623157e308, 0.0}) {
    const Interval e = Interval::from_decimal(atlas::exact_decimal(x));
    EXPECT_EQ(e.lo(), x) << atlas::exact_decimal(x);
    EXPECT_EQ(e.hi(), x);
  }
  // A piece's scenario encloses exactly the piece.
  atlas::Box b = atlas::box_of(default_scenario().enclosure());
  b[0] = Interval(0.1, 0.7);
  const atlas::Box back = atlas::box_of(atlas::scenario_of(b, "t").enclosure());
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(back[k].lo(), b[k].lo());
    EXPECT_EQ(back[k].hi(), b[k].hi());
  }
  EXPECT_EQ(atlas::box_from_json(atlas::box_json(b))[0].hi(), 0.7);
}

TEST(Atlas, SplitsTheWidestSideRelativeToTheRoot) {
  atlas::Box root = atlas::box_of(default_scenario().enclosure());
  root[0] = Interval(0.5, 2.0);  // width 1.5
  root[4] = Interval(1.0, 1.5);  // width 0.5
  double at = 0;
  EXPECT_EQ(atlas::split_choice(root, root, &at), 0);
  EXPECT_EQ(at, 1.25);
  atlas::Box b = root;
  b[0] = Interval(0.5, 0.875);  // a quarter of alpha, all of x0: x0 is relatively wider
  EXPECT_EQ(atlas::split_choice(root, b, &at), 4);
  const auto [l, r] = atlas::split_box(b, 4, at);
  EXPECT_EQ(l[4].hi(), r[4].lo());
  EXPECT_EQ(l[4].lo(), 1.0);
  EXPECT_EQ(r[4].hi(), 1.5);
  const atlas::Box point = atlas::box_of(default_scenario().enclosure());
  EXPECT_EQ(atlas::split_choice(point, point, &at), -1);
}

// The tree's split: the side whose halving narrows the open parts' driving closed forms most,
// not the side widest relative to the root. Here y0 in [-0.5, 0] is relatively the widest
// (a quarter of the root's [-2, 0]) but moves y0^2/2, hence ybar, hardly at all: the
// constants (alpha, beta, x_inf, ybar) halve alpha, the barrier (its constants, varpi_dagger
// most) halves beta.
TEST(Atlas, SplitsTheSideTheOpenPartsDependOnMost) {
  const atlas::Box root = {Interval(0.5, 2),   Interval(0.5, 2), Interval(0.5, 2),
                           Interval(0.5, 1.5), Interval(0.5, 2), Interval(-2, 0)};
  atlas::Box b = {Interval(1, 1.2), Interval(1, 1.2), Interval(1, 1.1),
                  Interval(1, 1.1), Interval(1, 1.1), Interval(-0.5, 0)};
  double at = 0;
  EXPECT_EQ(atlas::split_choice(root, b, &at), 5);
  EXPECT_EQ(atlas::split_for(root, b, {"constants"}, &at), 0);
  EXPECT_EQ(at, 1.1);
  EXPECT_EQ(atlas::split_for(root, b, {"barrier", "flow"}, &at), 1);
  // beta enters no driver of the constants but itself: its score is its relative width.
  EXPECT_NEAR(atlas::split_scores(b, {"constants"})[1], 0.2 / 1.1, 1e-12);
  // A side that is a point scores nothing and is never chosen; with no open part the rule is
  // the widest relative to the root.
  b[1] = Interval(1.1);
  EXPECT_EQ(atlas::split_scores(b, {"barrier"})[1], 0.0);
  EXPECT_NE(atlas::split_for(root, b, {"barrier"}, &at), 1);
  EXPECT_EQ(atlas::split_for(root, b, {}, &at), 5);
}

// The symmetry behind --reduce-d, checked on the model in double at random-ish points: the
// constants transform as claimed and digamma is invariant, so each claim of the image is the
// claim of the original.
TEST(Atlas, DScalingMapsTheModelToItself) {
  for (double d : {0.5, 0.8, 1.7, 2.0}) {
    for (double y0 : {-2.0, -0.3}) {
      const Params<double> p = make_params(1.3, 0.7, d, 1.1, 0.9, y0);
      const Params<double> q = make_params(1.3 * d, 0.7 / d, 1.0, 1.1, 0.9 / d, y0);
      EXPECT_NEAR(x_inf(q), x_inf(p) / d, 1e-12);
      EXPECT_NEAR(h0(q), h0(p), 1e-12);
      EXPECT_NEAR(ybar(q), ybar(p), 1e-12);
      EXPECT_NEAR(phi_lower(q), phi_lower(p) / d, 1e-12);
      EXPECT_NEAR(varpi_dagger(q), varpi_dagger(p), 1e-12);
      EXPECT_NEAR(fprime_bound_paper(q), fprime_bound_paper(p), 1e-12);
      // The flow lemmas of the atlas are sign statements that the scaling keeps: dy/dt and
      // xi' are multiplied by d, x_-/2 divided by it.
      EXPECT_NEAR(x_minus(q), x_minus(p) / d, 1e-12);
      for (double y : {-1.5, -0.2}) {
        for (double Phi : {0.1, 0.4}) {
          EXPECT_NEAR(xi_prime(q, y, Phi / d), d * xi_prime(p, y, Phi),
                      1e-9 * (1 + std::fabs(xi_prime(p, y, Phi))));
        }
        EXPECT_NEAR(B(q, 0.3 / d, y)[1], d * B(p, 0.3, y)[1], 1e-9);
      }
      const BarrierConstants<double> bp = barrier_constants(p), bq = barrier_constants(q);
      for (double y : {-1.0, 0.3 * bp.varpi, 0.8 * bp.varpi, 1.5}) {
        EXPECT_NEAR(phi(q, bq, y), phi(p, bp, y) / d, 1e-9);
        for (double s : {0.6, 0.9}) {
          const double x = bp.phi_lower / 2 + s * (phi(p, bp, y) - bp.phi_lower / 2);
          EXPECT_NEAR(digamma(q, bq, x / d, y), digamma(p, bp, x, y),
                      1e-9 * (1 + std::fabs(digamma(p, bp, x, y))));
        }
      }
    }
  }
  // The reduced box contains the image of every corner.
  atlas::Box b = atlas::box_of(default_scenario().enclosure());
  b[0] = Interval(0.5, 2.0);
  b[1] = Interval(0.5, 2.0);
  b[2] = Interval(0.5, 2.0);
  b[4] = Interval(0.5, 2.0);
  const atlas::Box r = atlas::reduce_d(b);
  EXPECT_TRUE(r[2].is_point() && r[2].lo() == 1.0);
  for (double a : {0.5, 2.0}) {
    for (double d : {0.5, 2.0}) {
      EXPECT_TRUE(r[0].contains(a * d));
      EXPECT_TRUE(r[1].contains(a / d));
      EXPECT_TRUE(r[4].contains(a / d));
    }
  }
}

// The flow part and the P:longcollision factor on a piece: the lemmas are proved for every
// parameter of a small box, and the factor over the box overlaps the factor at its centre
// (both enclose the same true value there), computed from the point's own barrier constants.
TEST(Atlas, FlowLemmasAndTheLongcollisionFactorOnAPiece) {
  atlas::Box b = atlas::box_of(default_scenario().enclosure());
  b[1] = Interval(0.9, 1.1);
  atlas::Options o;
  const nlohmann::json r = atlas::evaluate_piece(b, {"barrier", "flow", "longcollision"}, o);
  ASSERT_FALSE(r["parts"]["flow"].contains("error")) << r.dump();
  ASSERT_EQ(r["parts"]["flow"]["claims"].size(), 3u);
  for (const auto& c : r["parts"]["flow"]["claims"]) EXPECT_EQ(c["verdict"], "proved") << c;
  const auto interval = [](const nlohmann::json& j) {
    return Interval(std::strtod(j["lo_hex"].get<std::string>().c_str(), nullptr),
                    std::strtod(j["hi_hex"].get<std::string>().c_str(), nullptr));
  };
  const Interval box_factor =
      interval(r["parts"]["longcollision"]["constants"]["longcollision_factor"]);
  const nlohmann::json c = atlas::evaluate_piece(atlas::box_of(default_scenario().enclosure()),
                                                 {"barrier", "longcollision"}, o);
  const auto& k = c["parts"]["barrier"]["constants"];
  const Params<Interval> p = default_scenario().enclosure();
  const Interval centre = 4.0 *
                          (x_dagger(p) * interval(k["K_phi_2"]) + sqr(interval(k["K_phi_1"]))) /
                          sqr(phi_lower(p));
  EXPECT_TRUE(box_factor.overlaps(centre));
  EXPECT_TRUE(
      interval(c["parts"]["longcollision"]["constants"]["longcollision_factor"]).overlaps(centre));
  EXPECT_GT(box_factor.lo(), 0.0);
  EXPECT_LT(box_factor.hi(), 1e6);
}

// The P:longcollision factor of a piece is computed on the piece's own box (issue 9): it
// encloses the factor at sampled points of the piece, computed independently in double from
// the floating-point barrier of check-stochastic (sup |phi'|, sup |phi''| on a fine grid of
// [-ybar, ybar], lower estimates of the sups), and it is narrower than the root's.
// Over a piece wide in d the flow lemmas are read off its image under the d-scaling (where
// x_-/2d and d are tied as V(x/d) at x = x_-/2 needs): proved on issue 9's box, with the
// margin inf dy/dt = -P'(x_-/2) of the piece itself, which holds every corner's value.
TEST(Atlas, FlowLemmasOnAWideBoxComeFromItsImageUnderTheDScaling) {
  const atlas::Box b = {Interval(0.5, 2),   Interval(0.5, 2), Interval(0.5, 2),
                        Interval(0.5, 1.5), Interval(0.5, 2), Interval(-2, 0)};
  const nlohmann::json r = atlas::evaluate_piece(b, {"flow"}, atlas::Options{});
  const nlohmann::json& flow = r["parts"]["flow"];
  for (const auto& c : flow["claims"]) EXPECT_EQ(c["verdict"], "proved") << c["id"];
  const nlohmann::json& m = flow["constants"]["upperinvariant_margin"];
  for (int corner = 0; corner < 64; ++corner) {
    double v[6];
    for (int i = 0; i < 6; ++i) v[i] = (corner >> i) & 1 ? b[i].hi() : b[i].lo();
    const Params<double> p = make_params(v[0], v[1], v[2], v[3], v[4], v[5]);
    const double margin = -potential_prime(p, x_minus(p) / 2);
    EXPECT_GE(margin, m["lo"].get<double>()) << corner;
    EXPECT_LE(margin, m["hi"].get<double>()) << corner;
  }
}

TEST(Atlas, EachPieceEnclosesTheLongcollisionFactorOnItsOwnBox) {
  atlas::Box root = atlas::box_of(default_scenario().enclosure());
  root[1] = Interval(0.7, 1.4);
  atlas::Box piece = root;
  piece[1] = Interval(0.7, 0.875);
  atlas::Options o;
  const auto factor = [&](const atlas::Box& b) {
    const nlohmann::json r = atlas::evaluate_piece(b, {"longcollision"}, o);
    const nlohmann::json& f = r["parts"]["longcollision"]["constants"]["longcollision_factor"];
    return Interval(std::strtod(f["lo_hex"].get<std::string>().c_str(), nullptr),
                    std::strtod(f["hi_hex"].get<std::string>().c_str(), nullptr));
  };
  const Interval f_root = factor(root), f_piece = factor(piece);
  EXPECT_LT(f_piece.width(), 0.5 * f_root.width())
      << fmt_interval(f_piece) << " against " << fmt_interval(f_root);
  for (const double beta : {0.7, 0.75, 0.8125, 0.875}) {
    const Params<double> p = make_params(1.0, beta, 1.0, 1.0, 1.0, -1.0);
    const double yb = ybar(p);
    double k1 = 0, k2 = 0;
    const int n = 20000;
    for (int i = 0; i <= n; ++i) {
      const BarrierPoint q = barrier_phi(p, -yb + 2 * yb * i / n);
      k1 = std::max(k1, std::fabs(q.dphi));
      k2 = std::max(k2, std::fabs(q.d2phi));
    }
    const double at = 4 * (x_dagger(p) * k2 + k1 * k1) / (phi_lower(p) * phi_lower(p));
    EXPECT_LE(at, f_piece.hi() * (1 + 1e-12)) << beta;
    EXPECT_LE(f_piece.lo(), at * (1 + 1e-3)) << beta;
  }
}

// The atlas's claims declare their parts' uses: each use, looked up here in the part's own
// declaration, is the use on the box; a claim is then proved on the box only when what it uses
// is, transitively (E:fprimebound open makes L:stochasticbarrier, and through it E:digammaclaim,
// inconclusive), while claims that do not rest on it keep their verdict.
TEST(Atlas, BoxClaimsDeclareTheirPartsUsesAndRestOnThem) {
  const auto decls = atlas::atlas_claim_decls(nlohmann::json::array());
  ASSERT_EQ(decls.size(), 19u);
  for (const auto& d : decls) {
    const PartClaims* pc = find_part_claims(d.part);
    ASSERT_NE(pc, nullptr) << d.part;
    bool found = false;
    for (const ClaimDecl& c : pc->claims) {
      if (c.id != d.decl.id) continue;
      found = true;
      EXPECT_EQ(c.uses, d.decl.uses) << d.decl.id;
    }
    EXPECT_TRUE(found) << d.decl.id << " is not a claim of " << d.part;
  }
  std::vector<Claim> claims;
  for (const auto& d : decls) {
    Claim c;
    c.id = d.decl.id;
    c.verdict = c.id == "E:fprimebound" ? Verdict::inconclusive : Verdict::proved;
    c.details = nlohmann::json::object();
    claims.push_back(c);
  }
  atlas::apply_box_uses(claims, decls);
  auto verdict = [&](const std::string& id) {
    for (const Claim& c : claims) {
      if (c.id == id) return c.verdict;
    }
    ADD_FAILURE() << id << " absent";
    return Verdict::refuted;
  };
  for (const char* id : {"L:stochasticbarrier", "E:barrierbounds", "E:philowerbound", "L:phiprops",
                         "E:phibarder", "E:phibds", "E:digammaclaim"}) {
    EXPECT_EQ(verdict(id), Verdict::inconclusive) << id;
  }
  for (const char* id : {"E:equil", "E:fbound", "E:stochasticbarrier", "L:upperinvariant", "L:yinc",
                         "L:collision_avoid/xi_prime"}) {
    EXPECT_EQ(verdict(id), Verdict::proved) << id;
  }
  for (const Claim& c : claims) {
    if (c.id == "L:stochasticbarrier") {
      EXPECT_EQ(c.details["why"], "it uses E:fprimebound, which is inconclusive");
    }
    if (c.id == "L:yinc") {
      EXPECT_EQ(c.details["uses_elsewhere"], nlohmann::json({"L:bottombox"}));
    }
  }
}

class AtlasCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-atlas-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // beta in [0.7, 1.4]: every claim is proved on the whole box; --min-depth 1 splits it
    // once and runs every part on both halves, the tree the checks below tamper with.
    scenario_ = (dir_ / "box.json").string();
    std::ofstream(scenario_) << R"({"name": "narrow", "alpha": "1", "beta": ["0.7", "1.4"],
      "d": "1", "v0": "1", "x0": "1", "y0": "-1"})";
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string exe(const std::string& name) {
    return (fs::path(OVM_BINARY_DIR) / name).string();
  }
  std::string certify(const std::string& out, const std::string& extra = "") const {
    return exe("certify-atlas") + " --box " + scenario_ + " --out " + (dir_ / out).string() +
           " --max-depth 4 --min-depth 1 --region-boxes 300 --samples 1 -q " + extra;
  }
  int check(const nlohmann::json& atlas, const std::string& scenario = "") const {
    const fs::path f = dir_ / "atlas-under-test.json";
    std::ofstream(f) << atlas.dump();
    return run(exe("check-atlas") + " --scenario " + (scenario.empty() ? scenario_ : scenario) +
               " --atlas " + f.string() + " --out " + (dir_ / "check").string() + " -q")
        .status;
  }
  nlohmann::json read(const std::string& file) const {
    std::ifstream in(dir_ / file);
    return nlohmann::json::parse(in);
  }
  std::string witness(const std::string& claim) const {
    const nlohmann::json report = read("check/check-atlas.json");
    for (const auto& c : report["claims"]) {
      if (c["id"] == claim) return c["verdict"].get<std::string>() + ": " + c["witness"].dump();
    }
    return "(absent)";
  }
  // The tree without the times.
  static nlohmann::json tree(nlohmann::json a) {
    nlohmann::json t = a["atlas"];
    for (auto& n : t["nodes"]) {
      if (!n["result"].is_null()) n["result"].erase("seconds");
    }
    for (auto& s : t["samples"]) s["result"].erase("seconds");
    return t;
  }
  fs::path dir_;
  std::string scenario_;
};

TEST_F(AtlasCli, ProvesANarrowBoxAndTheCheckerRejectsEachTampering) {
  const auto r = run(certify("a"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json a = read("a/atlas.json");
  ASSERT_GE(a["atlas"]["nodes"].size(), 3u);  // the root was split
  EXPECT_EQ(a["verdict"], "proved");
  EXPECT_TRUE(fs::exists(dir_ / "a" / "atlas.md"));
  EXPECT_FALSE(fs::exists(dir_ / "a.checkpoint"));  // removed once nothing is pending

  ASSERT_EQ(check(a), 0);
  EXPECT_EQ(witness("atlas:cover").rfind("proved", 0), 0u);
  EXPECT_EQ(witness("atlas:pieces").rfind("proved", 0), 0u);

  // The flow lemmas that are parameter statements are atlas claims, proved on the box, and
  // the P:longcollision factor is one of its constants (issue 9).
  for (const std::string id : {"L:upperinvariant", "L:yinc", "L:collision_avoid/xi_prime"}) {
    bool seen = false;
    for (const auto& c : a["claims"]) {
      if (c["id"] == id) {
        seen = true;
        EXPECT_EQ(c["verdict"], "proved") << id;
      }
    }
    EXPECT_TRUE(seen) << id;
  }
  ASSERT_TRUE(a["constants"].contains("longcollision_factor")) << a["constants"].dump();
  // Each piece encloses the factor on its own box: the range over the box lies inside the
  // root's enclosure and is narrower than it (an inherited root bound would equal it).
  const auto& lc = a["atlas"]["overestimation"]["longcollision_factor"];
  const double hull_lo = lc["hull_over_pieces"]["lo"], hull_hi = lc["hull_over_pieces"]["hi"];
  const double root_lo = lc["whole_box"]["lo"], root_hi = lc["whole_box"]["hi"];
  EXPECT_LE(root_lo, hull_lo);
  EXPECT_LE(hull_hi, root_hi);
  EXPECT_LT(hull_hi - hull_lo, 0.9 * (root_hi - root_lo)) << lc.dump();
  // A changed factor is caught like any other constant.
  nlohmann::json f = a;
  f["atlas"]["nodes"][0]["result"]["parts"]["longcollision"]["constants"]["longcollision_factor"]
   ["hi_hex"] = "0x1p+40";
  EXPECT_EQ(check(f), 1);
  EXPECT_EQ(witness("atlas:pieces").rfind("refuted", 0), 0u) << witness("atlas:pieces");

  // A piece removed: a gap.
  nlohmann::json t = a;
  t["atlas"]["nodes"].erase(t["atlas"]["nodes"].size() - 1);
  EXPECT_EQ(check(t), 1);
  EXPECT_NE(witness("atlas:cover").find("missing"), std::string::npos) << witness("atlas:cover");

  // A leaf's bound changed (its box no longer its half of the parent).
  t = a;
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] == "1") n["box"][1][0] = "0x1.02p+0";
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_EQ(witness("atlas:cover").rfind("refuted", 0), 0u);

  // The lower half's upper bound lowered: a gap between the halves.
  t = a;
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] == "0") n["box"][1][1] = "0x1.fep-1";
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_EQ(witness("atlas:cover").rfind("refuted", 0), 0u);

  // A leaf's enclosure of a constant changed (a leaf's region result is what its verdict
  // rests on).
  t = a;
  std::string leaf;
  for (const auto& n : t["atlas"]["nodes"]) {
    const std::string path = n["path"];
    bool has_child = false;
    for (const auto& m : t["atlas"]["nodes"]) {
      has_child = has_child || m["path"] == path + "0";
    }
    if (!has_child && !n["result"].is_null() && n["result"]["parts"].contains("region")) {
      leaf = path;
    }
  }
  ASSERT_FALSE(leaf.empty());
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] == leaf)
      n["result"]["parts"]["region"]["constants"]["digamma_max"]["hi_hex"] = "-0x1p-6";
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_NE(witness("atlas:pieces").find("piece '" + leaf + "'"), std::string::npos)
      << witness("atlas:pieces");

  // A leaf of the stored E:digammaclaim cover removed (check-atlas re-verifies that claim from
  // the cover, without search), and the cover dropped (a re-run of the piece has one).
  t = a;
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] == leaf) {
      ASSERT_TRUE(n["result"]["parts"]["region"].contains("cover"));
      n["result"]["parts"]["region"]["cover"]["transition"][0] = "0:";
    }
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_NE(witness("atlas:pieces").find("cover"), std::string::npos) << witness("atlas:pieces");
  t = a;
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] == leaf) n["result"]["parts"]["region"].erase("cover");
  }
  EXPECT_EQ(check(t), 1);

  // A second, contradicting E:digammaclaim record beside a covered piece's own (a review made
  // check-atlas read the first for the cover and the last for the tally).
  t = a;
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] == leaf) {
      nlohmann::json& claims = n["result"]["parts"]["region"]["claims"];
      claims.push_back(claims[0]);
      claims.back()["verdict"] = "refuted";
    }
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_NE(witness("atlas:pieces").find("piece '" + leaf + "'"), std::string::npos)
      << witness("atlas:pieces");
  // A covered piece's digamma_max raised above 0, its verdict and margin made to follow: the
  // cover proves no such thing.
  t = a;
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] != leaf) continue;
    nlohmann::json& region = n["result"]["parts"]["region"];
    region["constants"]["digamma_max"] = {
        {"lo", 0.0625}, {"lo_hex", "0x1p-4"}, {"hi", 0.125}, {"hi_hex", "0x1p-3"}};
    region["claims"][0]["verdict"] = "refuted";
    region["claims"][0]["margin"] = {
        {"lo", -0.125}, {"lo_hex", "-0x1p-3"}, {"hi", -0.0625}, {"hi_hex", "-0x1p-4"}};
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_NE(witness("atlas:pieces").find("piece '" + leaf + "'"), std::string::npos)
      << witness("atlas:pieces");
  // A whole-box range of a constant that is not the hull of the pieces'.
  t = a;
  ASSERT_TRUE(t["constants"].contains("phi_lower"));
  t["constants"]["phi_lower"]["lo_hex"] = "0x1.ecp+6";
  t["constants"]["phi_lower"]["lo"] = 123.0;
  EXPECT_EQ(check(t), 1);
  EXPECT_EQ(witness("atlas:summary").rfind("refuted", 0), 0u) << witness("atlas:summary");
  EXPECT_EQ(witness("atlas:pieces").rfind("proved", 0), 0u) << witness("atlas:pieces");

  // The whole-box claims are checked as written, not by the last copy of each id: a first,
  // contradicting copy, and a changed margin.
  t = a;
  const nlohmann::json first = t["claims"][0];
  t["claims"].insert(t["claims"].begin(), first);
  t["claims"][0]["verdict"] = "refuted";
  EXPECT_EQ(check(t), 1);
  EXPECT_EQ(witness("atlas:summary").rfind("refuted", 0), 0u) << witness("atlas:summary");
  t = a;
  for (auto& c : t["claims"]) {
    if (c["id"] == "E:digammaclaim") {
      c["margin"] = {{"lo", 123.0}, {"hi", 124.0}, {"lo_hex", "0x1.ecp+6"}, {"hi_hex", "0x1.fp+6"}};
    }
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_EQ(witness("atlas:summary").rfind("refuted", 0), 0u) << witness("atlas:summary");
  // A constant planted in a record no leaf rests on (the root's, shadowed by its children's)
  // and the whole-box range widened to take it in.
  t = a;
  ASSERT_TRUE(t["constants"].contains("upperinvariant_margin"));
  t["atlas"]["nodes"][0]["result"]["parts"]["constants"]["constants"]["upperinvariant_margin"] = {
      {"lo", 123.0}, {"hi", 124.0}, {"lo_hex", "0x1.ecp+6"}, {"hi_hex", "0x1.fp+6"}};
  t["constants"]["upperinvariant_margin"]["hi_hex"] = "0x1.fp+6";
  t["constants"]["upperinvariant_margin"]["hi"] = 124.0;
  EXPECT_EQ(check(t), 1);
  EXPECT_EQ(witness("atlas:summary").rfind("refuted", 0), 0u) << witness("atlas:summary");

  // A recorded whole-box verdict that the pieces do not give.
  t = a;
  for (auto& n : t["atlas"]["nodes"]) {
    if (n["path"] == "1") n["result"]["parts"]["region"]["claims"][0]["verdict"] = "inconclusive";
  }
  EXPECT_EQ(check(t), 1);
  EXPECT_EQ(witness("atlas:pieces").rfind("refuted", 0), 0u);

  // An atlas of a smaller box does not prove a wider one.
  const std::string wider = (dir_ / "wider.json").string();
  std::ofstream(wider) << R"({"name": "wider", "alpha": "1", "beta": ["0.6", "1.4"],
    "d": "1", "v0": "1", "x0": "1", "y0": "-1"})";
  EXPECT_EQ(check(a, wider), 1);
  EXPECT_NE(witness("atlas:cover").find("beta"), std::string::npos);
}

TEST_F(AtlasCli, ResumesFromTheCheckpointAndDoesNotDependOnThreadsOrRanks) {
  // Stopped after one piece (deterministically: the first in breadth-first order). The root
  // proves every claim, so the box is proved (exit 0), but the halves that --min-depth asks
  // for are pending: the checkpoint is kept.
  auto r = run(certify("b", "--max-pieces 1"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "b.checkpoint"));
  const nlohmann::json stopped = read("b/atlas.json");
  EXPECT_EQ(stopped["verdict"], "proved");
  EXPECT_EQ(stopped["atlas"]["nodes"].size(), 3u);
  EXPECT_TRUE(stopped["atlas"]["nodes"][1]["result"].is_null());
  const nlohmann::json root = stopped["atlas"]["nodes"][0]["result"];
  // Continued without the limit: the finished root is taken from the checkpoint (its time
  // too), not evaluated again.
  r = run(certify("b", "--threads 2"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json resumed = read("b/atlas.json");
  EXPECT_EQ(resumed["atlas"]["nodes"][0]["result"], root);
  r = run(certify("c"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json fresh = read("c/atlas.json");
  EXPECT_EQ(tree(resumed), tree(fresh));
  // A checkpoint of another box is refused (exit 2), not silently mixed in.
  std::ofstream(dir_ / "b.checkpoint") << R"({"key": {"root": []}, "results": {}})";
  EXPECT_EQ(run(certify("b")).status, 2);
#ifdef OVM_MPIEXEC
  r = run(std::string(OVM_MPIEXEC) +
          " --allow-run-as-root --oversubscribe --mca btl self,vader "
          "-np 2 " +
          certify("m", "--mpi"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(tree(read("m/atlas.json")), tree(fresh));
#endif
}

// Issue 9's six-dimensional box (scenarios/atlas-box-6d.json) is proved as one piece: the
// brackets and the alpha, beta scaling of the constants, the barrier integrated where its ODE
// has no parameters, E:digammaclaim without search, the flow lemmas on the image under the
// d-scaling. check-atlas re-runs the piece and still rejects a changed verdict.
TEST_F(AtlasCli, ProvesTheSixDimensionalBoxInOnePiece) {
  const std::string six = (fs::path(OVM_SOURCE_DIR) / "scenarios" / "atlas-box-6d.json").string();
  const auto r = run(exe("certify-atlas") + " --box " + six + " --out " + (dir_ / "six").string() +
                     " --max-depth 0 --region-boxes 300 --samples 0 -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json a = read("six/atlas.json");
  ASSERT_EQ(a["atlas"]["nodes"].size(), 1u);
  for (const auto& c : a["claims"]) EXPECT_EQ(c["verdict"], "proved") << c["id"];
  // E:digammaclaim rests on the bound without search (no cover), which the checker re-runs.
  const nlohmann::json& region = a["atlas"]["nodes"][0]["result"]["parts"]["region"];
  EXPECT_FALSE(region.contains("cover"));
  EXPECT_LT(region["constants"]["digamma_max"]["hi"].get<double>(), 0.0);
  EXPECT_EQ(check(a, six), 0);
  nlohmann::json t = a;
  t["atlas"]["nodes"][0]["result"]["parts"]["flow"]["claims"][0]["verdict"] = "inconclusive";
  EXPECT_EQ(check(t, six), 1);
  EXPECT_EQ(witness("atlas:pieces").rfind("refuted", 0), 0u) << witness("atlas:pieces");
}

TEST_F(AtlasCli, RefusesToProveWhatItCannot) {
  // Too wide for one piece and no splitting allowed: v0 down to 1e-3 leaves the margin of
  // L:upperinvariant, alpha (v0 - V(x_-/2d)), below the width of its enclosure (d is a point,
  // so the d-scaling does not apply): nothing is proved of it.
  const std::string wide = (dir_ / "wide.json").string();
  std::ofstream(wide) << R"({"name": "wide", "alpha": "1", "beta": "1", "d": "1",
    "v0": ["0.001", "1.5"], "x0": "1", "y0": "-1"})";
  const auto r = run(exe("certify-atlas") + " --box " + wide + " --out " + (dir_ / "w").string() +
                     " --max-depth 0 --region-boxes 300 --samples 0 -q");
  ASSERT_EQ(r.status, 1) << r.output;
  const nlohmann::json w = read("w/atlas.json");
  for (const auto& c : w["claims"]) {
    if (c["id"] == "L:upperinvariant") {
      EXPECT_EQ(c["verdict"], "inconclusive");
      EXPECT_EQ(c["details"]["fraction_proved"], 0.0);
      EXPECT_FALSE(c["witness"]["box"].is_null());  // the undecided piece with its bounds
    }
  }
  EXPECT_EQ(run(exe("certify-atlas") + " --box " + wide + " --out " + (dir_ / "x").string() +
                " --max-depth -1")
                .status,
            2);
  EXPECT_FALSE(fs::exists(dir_ / "x" / "atlas.json"));
}

}  // namespace
