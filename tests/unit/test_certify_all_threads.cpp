// certify-all end to end: the report and every part's certificate do not depend on --threads
// (the parts and the tasks inside them share one pool); the barrier certificate that the
// stochastic part computes for its K, which certify-all writes as its barrier part, is the one
// certify-barrier computes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "ovm/certificates/barrier.hpp"
#include "ovm/certificates/stochastic.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using testing_support::run;
using testing_support::RunResult;

// The certificate without what depends on the run: timings and provenance.
nlohmann::json timeless(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      const bool timing = k.size() >= 7 && k.compare(k.size() - 7, 7, "seconds") == 0;
      if (!timing && k != "provenance") out[k] = timeless(it.value());
    }
    return out;
  }
  if (j.is_array()) {
    for (auto& v : j) v = timeless(v);
  }
  return j;
}

std::string text(const fs::path& p) {
  std::ostringstream s;
  s << std::ifstream(p).rdbuf();
  return s.str();
}

class CertifyAllThreads : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ovm-all-threads-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path certify(const std::string& exe, const std::string& name, const std::string& args) {
    const fs::path out = dir_ / name;
    const RunResult r =
        run((fs::path(OVM_BINARY_DIR) / exe).string() + " -q --scenario " + OVM_SOURCE_DIR +
            "/scenarios/default.json --out " + out.string() + " " + args);
    EXPECT_EQ(r.status, 0) << exe << " " << args << ": " << r.output;
    return out;
  }
  fs::path dir_;
};

TEST_F(CertifyAllThreads, TheReportDoesNotDependOnTheThreads) {
  const fs::path one = certify("certify-all", "t1", "--threads 1");
  int compared = 0;
  for (const char* threads : {"2", "3"}) {
    const fs::path other =
        certify("certify-all", std::string("t") + threads, std::string("--threads ") + threads);
    for (const auto& e : fs::directory_iterator(one)) {
      const fs::path f = e.path().filename();
      const std::string ext = f.extension().string();
      ASSERT_TRUE(fs::exists(other / f)) << f;
      if (ext == ".json") {
        EXPECT_EQ(timeless(nlohmann::json::parse(text(one / f))),
                  timeless(nlohmann::json::parse(text(other / f))))
            << f << " with --threads " << threads;
        ++compared;
      } else if (ext == ".dat" || ext == ".gp" || ext == ".tex" || ext == ".dot") {
        EXPECT_EQ(text(one / f), text(other / f)) << f << " with --threads " << threads;
      }
    }
  }
  EXPECT_EQ(compared, 12);  // the report and the five parts, twice
}

// In process, before certify-all resolves the uses across parts: the same claims, constants
// and figure data.
TEST(CertifyAllHeld, TheStochasticPartsBarrierCertificateIsCertifyBarriers) {
  const ovm::Scenario s = ovm::default_scenario();
  ovm::StochasticOptions o = ovm::stochastic_options(s);
  o.paths = 64;
  const ovm::StochasticParts held = ovm::check_stochastic_with_barrier(s, o);
  const ovm::Certificate own = ovm::certify_barrier(s);
  EXPECT_EQ(held.barrier.proof, "barrier");
  EXPECT_EQ(timeless(held.barrier.to_json()), timeless(own.to_json()));
  EXPECT_EQ(held.barrier.claims.size(), 8u);
  EXPECT_GT(held.barrier.seconds, 0.0);
}

}  // namespace
