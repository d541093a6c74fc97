// Scenario files (DESIGN.md, "Scenario files"): parameters as decimal strings or boxes.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/model/params.hpp"

namespace ovm {

// Bad input from the user: a message naming what is wrong; executables exit with status 2.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One parameter as written: a decimal point value, or a box [lo, hi] of decimals.
struct ParamText {
  std::string lo, hi;
  bool is_box() const { return lo != hi; }
  Interval enclosure() const;  // the hull of the enclosures of lo and hi
  nlohmann::json to_json() const;
};

struct Scenario {
  std::string name;
  ParamText alpha, beta, d, v0, x0, y0;
  nlohmann::json raw;  // the whole file, for the optional keys of the stochastic checks

  bool is_box() const;
  Params<Interval> enclosure() const;
  nlohmann::json to_json() const;  // name and the six parameters as written
};

// Every key a scenario file may have; any other key is bad input (a typo such as "pahts"
// must not be ignored).
const std::vector<std::string>& scenario_keys();
// Scenario files larger than this are refused before they are parsed.
inline constexpr std::size_t kMaxScenarioBytes = 1 << 20;

// The parameter names, in the order of the paper, and their allowed ranges in words.
const std::vector<std::string>& param_names();

// Parse and validate (alpha, beta, d, x0 > 0; v0 in (0, 1 + tanh 2); finite y0; boxes with
// lo <= hi). Throws BadInput naming the key and the allowed range.
Scenario parse_scenario(const nlohmann::json& j, const std::string& source = "scenario");
Scenario load_scenario(const std::filesystem::path& path);

// The built-in default scenario (alpha = beta = d = v0 = x0 = 1, y0 = -1).
Scenario default_scenario();

// Exact comparison of two decimal strings: negative, zero or positive.
int compare_decimal(const std::string& a, const std::string& b);

}  // namespace ovm
