// Bad input to every executable: one clear message naming what is wrong, exit status 2, and
// no output written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using testing_support::run;
using testing_support::RunResult;

std::vector<std::string> executables() {
  std::vector<std::string> out;
  for (const char* name : {"certify-constants", "certify-all", "certify-barrier", "certify-region",
                           "check-stochastic", "certify-flow", "certify-sharpness"}) {
    const fs::path p = fs::path(OVM_BINARY_DIR) / name;
    if (fs::exists(p)) out.push_back(p.string());
  }
  return out;
}

nlohmann::json default_json() {
  return {{"name", "t"}, {"alpha", "1"}, {"beta", "1"}, {"d", "1"},
          {"v0", "1"},   {"x0", "1"},    {"y0", "-1"}};
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-bad-input-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write_scenario(const std::string& text) {
    const fs::path p = dir_ / "scenario.json";
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path out() const { return dir_ / "out"; }

  // Every executable rejects the input with status 2, names `expect` and writes nothing.
  void expect_rejected(const std::string& args, const std::vector<std::string>& expect) {
    const auto exes = executables();
    ASSERT_FALSE(exes.empty());
    for (const std::string& exe : exes) {
      const RunResult r = run(exe + " " + args);
      EXPECT_EQ(r.status, 2) << exe << " " << args << "\n" << r.output;
      for (const std::string& e : expect) {
        EXPECT_NE(r.output.find(e), std::string::npos)
            << exe << ": message does not name \"" << e << "\":\n"
            << r.output;
      }
      EXPECT_FALSE(fs::exists(out())) << exe << " left " << out() << " behind";
      fs::remove_all(out());
    }
  }
  void expect_scenario_rejected(const nlohmann::json& j, const std::vector<std::string>& expect) {
    expect_rejected("--scenario " + write_scenario(j.dump()) + " --out " + out().string(), expect);
  }

  fs::path dir_;
};

TEST_F(BadInput, OutOfRangeValuesNameTheKeyAndTheRange) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"alpha", "0"},
      {"alpha", "-1"},
      {"beta", "0"},
      {"d", "-2"},
      {"x0", "0"},
      {"v0", "0"},
      {"v0", "-0.5"},
      {"v0", "1.97"},
      {"v0", "1.9640275800758169"},  // just above 1 + tanh 2 = 1.96402758007581688...
  };
  for (const auto& [key, value] : cases) {
    nlohmann::json j = default_json();
    j[key] = value;
    expect_scenario_rejected(j, {"\"" + key + "\"", "allowed"});
  }
}

TEST_F(BadInput, NonNumericAndWrongTypes) {
  for (const nlohmann::json& v :
       {nlohmann::json("abc"), nlohmann::json(1.5), nlohmann::json("1.5.2"), nlohmann::json("inf"),
        nlohmann::json("nan"), nlohmann::json(nullptr)}) {
    nlohmann::json j = default_json();
    j["beta"] = v;
    expect_scenario_rejected(j, {"\"beta\""});
  }
}

TEST_F(BadInput, MissingKey) {
  for (const char* key : {"alpha", "beta", "d", "v0", "x0", "y0"}) {
    nlohmann::json j = default_json();
    j.erase(key);
    expect_scenario_rejected(j, {std::string("missing key \"") + key + "\""});
  }
}

TEST_F(BadInput, Boxes) {
  nlohmann::json j = default_json();
  j["beta"] = {"2", "1"};
  expect_scenario_rejected(j, {"\"beta\"", "lo > hi"});
  j["beta"] = {"1"};
  expect_scenario_rejected(j, {"\"beta\"", "two-element"});
  j["beta"] = {"0", "1"};
  expect_scenario_rejected(j, {"\"beta\"", "allowed"});
}

TEST_F(BadInput, MalformedJson) {
  expect_rejected("--scenario " + write_scenario("{\"alpha\": \"1\",") + " --out " + out().string(),
                  {"not valid JSON"});
  expect_rejected("--scenario " + write_scenario("[1, 2]") + " --out " + out().string(),
                  {"JSON object"});
}

TEST_F(BadInput, UsageErrors) {
  const std::string s = write_scenario(default_json().dump());
  expect_rejected("--scenario " + s + " --out " + out().string() + " --no-such-option",
                  {"no-such-option"});
  expect_rejected("--out " + out().string(), {"--scenario"});
  expect_rejected("--scenario " + s, {"--out"});
  expect_rejected("--scenario " + (dir_ / "missing.json").string() + " --out " + out().string(),
                  {"missing.json"});
}

TEST_F(BadInput, UnwritableOutputDirectory) {
  const std::string s = write_scenario(default_json().dump());
  std::ofstream(dir_ / "a-file") << "x";
  for (const std::string& exe : executables()) {
    const fs::path target = dir_ / "a-file" / "sub";
    const RunResult r = run(exe + " --scenario " + s + " --out " + target.string());
    EXPECT_EQ(r.status, 2) << exe << "\n" << r.output;
    EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  }
}

TEST_F(BadInput, MalformedClaimOfCertifyConstants) {
  const std::string s = write_scenario(default_json().dump());
  const std::string exe = (fs::path(OVM_BINARY_DIR) / "certify-constants").string();
  for (const char* claim : {"ybar 2", "nosuch < 1", "ybar < x"}) {
    const RunResult r =
        run(exe + " --scenario " + s + " --out " + out().string() + " --claim '" + claim + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--claim"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out()));
  }
}

TEST_F(BadInput, OutOfRangeOptionsOfTheProvers) {
  const std::string s = write_scenario(default_json().dump());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"certify-barrier", "--order 50"},
      {"certify-barrier", "--tol 0"},
      {"certify-barrier", "--min-step -1"},
      {"certify-barrier", "--order x"},
      {"certify-region", "--max-parameter-boxes 0"},
  };
  for (const auto& [name, option] : cases) {
    const std::string exe = (fs::path(OVM_BINARY_DIR) / name).string();
    const RunResult r = run(exe + " --scenario " + s + " --out " + out().string() + " " + option);
    EXPECT_EQ(r.status, 2) << name << " " << option << "\n" << r.output;
    EXPECT_NE(r.output.find(option.substr(0, option.find(' '))), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out())) << name << " " << option;
  }
}

TEST(GoodInput, HelpExitsZeroAndDescribesTheOptions) {
  for (const std::string& exe : executables()) {
    const RunResult r = run(exe + " --help");
    EXPECT_EQ(r.status, 0) << exe;
    EXPECT_NE(r.output.find("--scenario"), std::string::npos) << exe;
    EXPECT_NE(r.output.find("--out"), std::string::npos) << exe;
  }
}

TEST(GoodInput, CertifyConstantsWritesBothFilesAndExitsZero) {
  const fs::path out = fs::temp_directory_path() / ("ovm-good-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const RunResult r =
      run((fs::path(OVM_BINARY_DIR) / "certify-constants").string() + " --scenario " +
          OVM_SOURCE_DIR + "/scenarios/default.json --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "constants.json"));
  EXPECT_TRUE(fs::exists(out / "constants.md"));
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left " << e.path();
  }
  std::ifstream in(out / "constants.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["schema"], "ovmcert/1");
  EXPECT_EQ(j["verdict"], "proved");
  EXPECT_TRUE(j["constants"].contains("ybar"));
  EXPECT_LE(j["constants"]["ybar"]["lo"].get<double>(), 1.9851450312340684);
  EXPECT_GE(j["constants"]["ybar"]["hi"].get<double>(), 1.9851450312340684);
  fs::remove_all(out);
}

TEST(GoodInput, RefutedUserClaimExitsOne) {
  const fs::path out = fs::temp_directory_path() / ("ovm-refuted-" + std::to_string(::getpid()));
  const RunResult r = run((fs::path(OVM_BINARY_DIR) / "certify-constants").string() +
                          " --scenario " + OVM_SOURCE_DIR + "/scenarios/default.json --out " +
                          out.string() + " --claim 'ybar < 1.98' --quiet");
  EXPECT_EQ(r.status, 1) << r.output;
  fs::remove_all(out);
}

}  // namespace
