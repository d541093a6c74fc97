// Scenario parsing: decimal strings are enclosed exactly, boxes are hulls, ranges are the
// paper's.
#include <gtest/gtest.h>

#include "ovm/io/scenario.hpp"

namespace {

nlohmann::json base() {
  return {{"name", "t"}, {"alpha", "1"}, {"beta", "1"}, {"d", "1"},
          {"v0", "1"},   {"x0", "1"},    {"y0", "-1"}};
}

TEST(Scenario, DefaultIsThePaperDefault) {
  const ovm::Scenario s = ovm::default_scenario();
  EXPECT_EQ(s.name, "default");
  EXPECT_FALSE(s.is_box());
  const auto p = s.enclosure();
  EXPECT_EQ(p.alpha.lo(), 1.0);
  EXPECT_EQ(p.alpha.hi(), 1.0);
  EXPECT_EQ(p.y0.lo(), -1.0);
}

TEST(Scenario, DecimalsAreEnclosedNotRounded) {
  nlohmann::json j = base();
  j["v0"] = "0.1";
  const auto p = ovm::parse_scenario(j).enclosure();
  EXPECT_LT(p.v0.lo(), p.v0.hi());
  EXPECT_TRUE(p.v0.contains(0.1));
}

TEST(Scenario, BoxesAreHullsAndReportedAsWritten) {
  nlohmann::json j = base();
  j["beta"] = {"0.9", "1.1"};
  const ovm::Scenario s = ovm::parse_scenario(j);
  EXPECT_TRUE(s.is_box());
  const auto p = s.enclosure();
  EXPECT_LE(p.beta.lo(), 0.9);  // the doubles nearest 0.9 and 1.1 lie above both decimals
  EXPECT_GE(p.beta.hi(), 1.1);
  EXPECT_LT(p.beta.lo(), p.beta.hi());
  EXPECT_EQ(s.to_json()["beta"], nlohmann::json::array({"0.9", "1.1"}));
  // A degenerate box equal as decimals is a point.
  j["beta"] = {"1.50", "1.5"};
  EXPECT_FALSE(ovm::parse_scenario(j).is_box());
}

TEST(Scenario, RangesAreThePapers) {
  auto rejects = [](const char* key, const char* value) {
    nlohmann::json j = base();
    j[key] = value;
    try {
      ovm::parse_scenario(j);
    } catch (const ovm::BadInput& e) {
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(rejects("alpha", "0"));
  EXPECT_TRUE(rejects("beta", "-0.1"));
  EXPECT_TRUE(rejects("d", "0"));
  EXPECT_TRUE(rejects("x0", "-1"));
  EXPECT_TRUE(rejects("v0", "0"));
  EXPECT_TRUE(rejects("v0", "1.9640275800758169"));
  EXPECT_TRUE(rejects("y0", "infinity"));
  EXPECT_FALSE(rejects("v0", "1.9640275800758"));
  EXPECT_FALSE(rejects("y0", "-1e6"));
  EXPECT_FALSE(rejects("alpha", "1e-300"));
}

TEST(Scenario, CompareDecimalIsExact) {
  EXPECT_LT(ovm::compare_decimal("0.3", "0.30000000000000000000001"), 0);
  EXPECT_EQ(ovm::compare_decimal("1.50", "1.5"), 0);
  EXPECT_GT(ovm::compare_decimal("2", "1e0"), 0);
}

}  // namespace
