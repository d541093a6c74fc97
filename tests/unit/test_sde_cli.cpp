// check-stochastic end to end: bad options exit 2 and write nothing; a small run writes the
// rows; the rows do not depend on --threads; a wrong scheme is refuted (exit 1).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using testing_support::run;
using testing_support::RunResult;

class CheckStochastic : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-stochastic-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string exe() const { return (fs::path(OVM_BINARY_DIR) / "check-stochastic").string(); }
  std::string scenario(const nlohmann::json& extra = nlohmann::json::object(),
                       const std::string& name = "s.json") const {
    nlohmann::json j = {{"name", "t"}, {"alpha", "1"}, {"beta", "1"}, {"d", "1"},
                        {"v0", "1"},   {"x0", "1"},    {"y0", "-1"}};
    for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
    const fs::path p = dir_ / name;
    std::ofstream(p) << j.dump();
    return p.string();
  }
  RunResult check(const std::string& args, const std::string& out) const {
    return run(exe() + " --quiet --scenario " + scenario() + " --out " + (dir_ / out).string() +
               " " + args);
  }
  nlohmann::json rows(const std::string& out) const {
    std::ifstream in(dir_ / out / "stochastic.json");
    return nlohmann::json::parse(in)["rows"];
  }
  fs::path dir_;
};

TEST_F(CheckStochastic, BadOptionsExitTwoAndWriteNothing) {
  for (const char* args :
       {"--eps -1", "--eps 1,x", "--eps ''", "--L 0.0001", "--L 0", "--dt 0", "--dt 2", "--paths 0",
        "--threads 0", "--threads 1000", "--scheme euler", "--r -1", "--dt 0.001 --L 0.0025"}) {
    const RunResult r = check(args, "out");
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("check-stochastic"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
  }
  for (const nlohmann::json& bad :
       {nlohmann::json{{"eps", "x"}}, nlohmann::json{{"L", {-1}}}, nlohmann::json{{"paths", 0}},
        nlohmann::json{{"paths", "many"}}}) {
    const RunResult r = run(exe() + " --quiet --scenario " + scenario(bad, "bad.json") + " --out " +
                            (dir_ / "out").string());
    EXPECT_EQ(r.status, 2) << bad.dump() << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << bad.dump();
  }
}

TEST_F(CheckStochastic, SmallRunWritesRowsIndependentOfThreads) {
  const std::string grid = "--eps 4,1 --L 0.0025,0.025 --paths 300 --r 0.3 ";
  const RunResult a = check(grid + "--threads 1", "a");
  ASSERT_EQ(a.status, 0) << a.output;
  const RunResult b = check(grid + "--threads 2", "b");
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_TRUE(fs::exists(dir_ / "a" / "stochastic.md"));
  const nlohmann::json ra = rows("a"), rb = rows("b");
  EXPECT_EQ(ra, rb);
  int hbounded = 0, near = 0;
  for (const nlohmann::json& r : ra) {
    for (const char* key : {"claim", "eps", "L", "dt", "scheme", "paths", "events", "estimate",
                            "ci", "ci_level", "bound", "verdict"}) {
      EXPECT_TRUE(r.contains(key)) << key;
    }
    EXPECT_LE(r["ci"][0].get<double>(), r["estimate"].get<double>());
    EXPECT_GE(r["ci"][1].get<double>(), r["estimate"].get<double>());
    if (r["claim"] == "T:Hbounded") ++hbounded;
    if (r["claim"] == "X<r") ++near;
    if (r["claim"] == "T:main" && r["scheme"] == "default") {
      EXPECT_EQ(r["events"], 0);
    }
  }
  EXPECT_EQ(hbounded, 4);
  EXPECT_EQ(near, 4);
  std::ifstream in(dir_ / "a" / "stochastic.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["verdict"], "consistent");
  EXPECT_EQ(j["proof"], "stochastic");
}

// The naive scheme collides where the SDE cannot: T:main is refuted for it (exit 1).
TEST_F(CheckStochastic, NaiveSchemeIsRefuted) {
  const std::string s = scenario({{"x0", "0.1"}, {"y0", "-10"}}, "stress.json");
  const RunResult r = run(exe() + " --quiet --scenario " + s + " --out " + (dir_ / "n").string() +
                          " --scheme naive --dt 0.005 --eps 1 --L 0.05 --paths 100");
  EXPECT_EQ(r.status, 1) << r.output;
  std::ifstream in(dir_ / "n" / "stochastic.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["verdict"], "refuted");
  bool refuted_main = false;
  for (const nlohmann::json& c : j["claims"]) {
    if (c["id"] == "T:main") refuted_main = c["verdict"] == "refuted";
  }
  EXPECT_TRUE(refuted_main);
}

}  // namespace
