// check-stochastic --mpi: the paths of every cell split over 2 MPI ranks give the counts,
// intervals and verdicts of one process bit for bit, only rank 0 writes, ranks without --mpi
// are refused, and a build without MPI refuses --mpi with a clear message (exit 2).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "run_command.hpp"

namespace fs = std::filesystem;
using testing_support::run;

namespace {

class StochasticMpi : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-stochastic-mpi-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "s.json") << R"({"name": "t", "alpha": "1", "beta": "1", "d": "1",
      "v0": "1", "x0": "1", "y0": "-1"})";
  }
  void TearDown() override { fs::remove_all(dir_); }
  // 301 paths: not a multiple of a packet, so the ranks' shares are uneven.
  std::string check(const std::string& out, const std::string& extra = "") const {
    return (fs::path(OVM_BINARY_DIR) / "check-stochastic").string() + " --quiet --scenario " +
           (dir_ / "s.json").string() + " --out " + (dir_ / out).string() +
           " --eps 4,1 --L 0.0025,0.025 --paths 301 --r 0.3 --threads 1 " + extra;
  }
  nlohmann::json read(const std::string& out) const {
    std::ifstream in(dir_ / out / "stochastic.json");
    return nlohmann::json::parse(in);
  }
  fs::path dir_;
};

#ifdef OVM_MPIEXEC
std::string mpirun(int ranks) {
  return "timeout 120 " + std::string(OVM_MPIEXEC) +
         " --allow-run-as-root --oversubscribe --mca btl self,vader -np " + std::to_string(ranks) +
         " ";
}

TEST_F(StochasticMpi, TwoRanksCountWhatOneProcessCounts) {
  const auto one = run(check("one"));
  ASSERT_EQ(one.status, 0) << one.output;
  const auto two = run(mpirun(2) + check("two", "--mpi"));
  ASSERT_EQ(two.status, 0) << two.output;
  const nlohmann::json a = read("one"), b = read("two");
  ASSERT_FALSE(a["rows"].empty());
  EXPECT_EQ(a["rows"], b["rows"]);
  EXPECT_EQ(a["pathwise_floor"], b["pathwise_floor"]);
  EXPECT_EQ(a["claims"], b["claims"]);
  EXPECT_EQ(a["verdict"], b["verdict"]);
  long events = 0;
  for (const auto& r : a["rows"]) events += r["events"].get<long>();
  EXPECT_GT(events, 0);  // the comparison covers counted events, not only zeros
  // Only rank 0 wrote: the two outputs and the scenario, no second folder or staging left.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 3);
  // Ranks started without --mpi would each simulate everything: refused.
  const auto plain = run(mpirun(2) + check("plain"));
  EXPECT_EQ(plain.status, 2) << plain.output;
  EXPECT_NE(plain.output.find("--mpi"), std::string::npos) << plain.output;
  // Bad input ends every rank with exit 2 and writes nothing (no rank is left waiting).
  const auto bad = run(mpirun(2) + check("bad", "--mpi --paths 0"));
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
  // A folder rank 0 refuses to replace: it stops before the run and stops the other rank too.
  fs::create_directories(dir_ / "mine");
  std::ofstream(dir_ / "mine" / "notes.txt") << "not an ovmcert output";
  const auto refused = run(mpirun(2) + check("mine", "--mpi"));
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_TRUE(fs::exists(dir_ / "mine" / "notes.txt"));
}
#endif

#ifndef OVM_BUILT_WITH_MPI
TEST_F(StochasticMpi, ABuildWithoutMpiRefusesMpi) {
  const auto r = run(check("x", "--mpi"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no MPI"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}
#endif

// With or without MPI, a single process with --mpi counts what it counts without.
TEST_F(StochasticMpi, OneProcessIsUnchanged) {
  const auto a = run(check("a"));
  ASSERT_EQ(a.status, 0) << a.output;
#ifdef OVM_BUILT_WITH_MPI
  const auto b = run(check("b", "--mpi"));
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_EQ(read("a")["rows"], read("b")["rows"]);
#endif
}

}  // namespace
