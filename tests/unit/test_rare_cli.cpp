// check-rare end to end: bad options exit 2 and write nothing; a small run writes rows that do
// not depend on --threads (timings aside) and carry the bound beside the AMS interval.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using testing_support::run;
using testing_support::RunResult;

class CheckRare : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-rare-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  RunResult check(const std::string& args, const std::string& out) const {
    return run((fs::path(OVM_BINARY_DIR) / "check-rare").string() + " --quiet --scenario " +
               (fs::path(OVM_SOURCE_DIR) / "scenarios" / "default.json").string() + " --out " +
               (dir_ / out).string() + " " + args);
  }
  fs::path dir_;
};

TEST_F(CheckRare, BadOptionsExitTwoAndWriteNothing) {
  for (const char* args : {"--eps -1",
                           "--eps 0.5,x",
                           "--eps 1e-200",
                           "--seed 18446744073709551616",
                           "--L 0",
                           "--dt 0",
                           "--dt 2",
                           "--L 0.0011 --dt 0.001",
                           "--particles 1",
                           "--replicas 1",
                           "--threads 0",
                           "--event collision",
                           "--event both,exceedance",
                           "--r 0",
                           "--r 1.5",
                           "--mc-paths -3",
                           "--time-weight -1",
                           "--coordinate energy",
                           "--dt-study 0",
                           "--dt-study-eps -1",
                           "--mc-eps-min nan"}) {
    const RunResult r = check(args, "out");
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("check-rare"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
  }
}

TEST_F(CheckRare, RowsDoNotDependOnThreads) {
  const std::string grid =
      "--eps 0.8,0.5 --dt 0.002 --particles 12 --replicas 4 --mc-paths 3000 --r 0.5 "
      "--skip-rate ";
  const RunResult a = check(grid + "--threads 1", "a");
  ASSERT_EQ(a.status, 0) << a.output;
  const RunResult b = check(grid + "--threads 2", "b");
  ASSERT_EQ(b.status, 0) << b.output;
  auto rows = [&](const char* out) {
    std::ifstream in(dir_ / out / "rare.json");
    nlohmann::json r = nlohmann::json::parse(in)["rows"];
    for (nlohmann::json& row : r) row.erase("seconds"), row.erase("cpu_seconds");
    return r;
  };
  const nlohmann::json ra = rows("a"), rb = rows("b");
  EXPECT_EQ(ra, rb);
  ASSERT_EQ(ra.size(), 4u);  // exceedance and X < 0.5 at two eps
  for (const nlohmann::json& r : ra) {
    EXPECT_LE(r["ci"][0].get<double>(), r["estimate"].get<double>());
    EXPECT_GE(r["ci"][1].get<double>(), r["estimate"].get<double>());
    EXPECT_GT(r["estimate"].get<double>(), 0.0);
    EXPECT_LT(r["estimate"].get<double>(), r["bound"].get<double>());
    EXPECT_EQ(r.contains("mc"), r["eps"].get<double>() >= 0.6);
  }
  EXPECT_TRUE(fs::exists(dir_ / "a" / "rare.md"));
}

// The cost to go is the coordinate where it ranks the start; for X < 0.07 from (1, -1) its
// V(0, x0, y0) is at the cap (the grid cannot rank the start), and that cell says it falls back
// to the simple coordinate instead of letting every replica tie and die.
TEST_F(CheckRare, AGridAtItsCapFallsBackToTheSimpleCoordinate) {
  const RunResult a = check(
      "--event near-collision --r 0.5,0.07 --eps 0.8 --dt 0.002 --particles 12 --replicas 4 "
      "--mc-paths 0 --skip-rate",
      "a");
  ASSERT_EQ(a.status, 0) << a.output;
  std::ifstream in(dir_ / "a" / "rare.json");
  const nlohmann::json rows = nlohmann::json::parse(in)["rows"];
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["coordinate"], "cost-to-go");
  EXPECT_EQ(
      rows[1]["coordinate"].get<std::string>().rfind("simple (the cost to go is at its cap", 0), 0u)
      << rows[1]["coordinate"];
  EXPECT_GT(rows[1]["estimate"].get<double>(), 0.0);
}

}  // namespace
