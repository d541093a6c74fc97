#include "ovm/io/scenario.hpp"

#include <algorithm>
#include <fstream>
#include <set>

#include "ovm/arithmetic/decimal.hpp"

namespace ovm {

namespace {

struct Range {
  const char* name;
  const char* allowed;
};

constexpr Range kRanges[] = {
    {"alpha", "(0, inf)"}, {"beta", "(0, inf)"},
    {"d", "(0, inf)"},     {"v0", "(0, 1 + tanh 2) = (0, 1.9640275800758...)"},
    {"x0", "(0, inf)"},    {"y0", "(-inf, inf), finite"},
};

// Long inputs are shown by their ends, so that a message stays readable.
std::string abbreviate(const std::string& text) {
  if (text.size() <= 48) return text;
  return text.substr(0, 24) + "..." + text.substr(text.size() - 12) + " (" +
         std::to_string(text.size()) + " characters)";
}

std::string describe(const nlohmann::json& v) {
  return abbreviate(v.dump());
}

// One end of a parameter (e, in the value v of key r.name): a decimal string that encloses.
std::string decimal_text(const nlohmann::json& e, const nlohmann::json& v, const Range& r,
                         const std::string& src) {
  const std::string key = r.name;
  if (!e.is_string()) {
    throw BadInput(src + ": key \"" + key +
                   "\" must be a decimal string such as \"1.5\" or a "
                   "two-element array of them, got " +
                   describe(v));
  }
  const std::string s = e.get<std::string>();
  try {
    (void)Interval::from_decimal(s);
  } catch (const std::invalid_argument& err) {
    throw BadInput(src + ": key \"" + key + "\": " + err.what() + "; allowed range " + r.allowed);
  }
  return s;
}

// The parameter's enclosure must lie in its allowed range r.allowed.
void check_range(const ParamText& p, const Range& r, const std::string& src) {
  const std::string key = r.name;
  const Interval e = p.enclosure();
  const std::string shown =
      p.is_box() ? "[" + abbreviate(p.lo) + ", " + abbreviate(p.hi) + "]" : abbreviate(p.lo);
  auto out_of_range = [&] {
    throw BadInput(src + ": key \"" + key + "\" = " + shown + " is out of range; allowed " +
                   r.allowed);
  };
  if (key == "v0") {
    const Interval top = 1.0 + tanh(Interval(2.0));
    if (!(e.lo() > 0) || !(e.hi() < top.lo())) out_of_range();
  } else if (key != "y0") {
    if (parse_decimal(p.lo)->sign <= 0) out_of_range();
    if (!(e.lo() > 0)) {
      throw BadInput(src + ": key \"" + key + "\" = " + shown +
                     " is positive but below the smallest positive double (4.9e-324), so it "
                     "cannot be enclosed away from 0");
    }
  }
}

ParamText read_param(const nlohmann::json& j, const Range& r, const std::string& src) {
  const std::string key = r.name;
  if (!j.contains(key)) {
    throw BadInput(src + ": missing key \"" + key + "\" (a decimal string in " + r.allowed + ")");
  }
  const nlohmann::json& v = j.at(key);
  ParamText p;
  if (v.is_array()) {
    if (v.size() != 2) {
      throw BadInput(src + ": key \"" + key + "\": a box is a two-element array [lo, hi], got " +
                     describe(v));
    }
    p.lo = decimal_text(v[0], v, r, src);
    p.hi = decimal_text(v[1], v, r, src);
    if (compare_decimal(p.lo, p.hi) > 0) {
      throw BadInput(src + ": key \"" + key + "\": box has lo > hi (" + abbreviate(p.lo) + " > " +
                     abbreviate(p.hi) + ")");
    }
    if (compare_decimal(p.lo, p.hi) == 0) p.hi = p.lo;
  } else {
    p.lo = p.hi = decimal_text(v, v, r, src);
  }
  check_range(p, r, src);
  return p;
}

}  // namespace

Interval ParamText::enclosure() const {
  return Interval::hull(Interval::from_decimal(lo), Interval::from_decimal(hi));
}

nlohmann::json ParamText::to_json() const {
  if (is_box()) return nlohmann::json::array({lo, hi});
  return lo;
}

const std::vector<std::string>& scenario_keys() {
  static const std::vector<std::string> keys = {"name", "alpha", "beta", "d", "v0",
                                                "x0",   "y0",    "eps",  "L", "paths"};
  return keys;
}

const std::vector<std::string>& param_names() {
  static const std::vector<std::string> names = {"alpha", "beta", "d", "v0", "x0", "y0"};
  return names;
}

bool Scenario::is_box() const {
  return alpha.is_box() || beta.is_box() || d.is_box() || v0.is_box() || x0.is_box() || y0.is_box();
}

Params<Interval> Scenario::enclosure() const {
  return make_params(alpha.enclosure(), beta.enclosure(), d.enclosure(), v0.enclosure(),
                     x0.enclosure(), y0.enclosure());
}

nlohmann::json Scenario::to_json() const {
  return {{"name", name},      {"alpha", alpha.to_json()}, {"beta", beta.to_json()},
          {"d", d.to_json()},  {"v0", v0.to_json()},       {"x0", x0.to_json()},
          {"y0", y0.to_json()}};
}

Scenario parse_scenario(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw BadInput(source + ": the scenario must be a JSON object");
  for (const auto& [key, value] : j.items()) {
    const auto& known = scenario_keys();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw BadInput(source + ": unknown key \"" + key + "\" (known keys: " + list + ")");
    }
  }
  Scenario s;
  s.raw = j;
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw BadInput(source + ": key \"name\" must be a string");
    s.name = j["name"].get<std::string>();
  } else {
    s.name = "unnamed";
  }
  ParamText* fields[] = {&s.alpha, &s.beta, &s.d, &s.v0, &s.x0, &s.y0};
  for (std::size_t i = 0; i < 6; ++i) *fields[i] = read_param(j, kRanges[i], source);
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw BadInput("scenario file " + path.string() + " is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput("cannot read scenario file " + path.string());
  std::string text(kMaxScenarioBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxScenarioBytes) {
    throw BadInput("scenario file " + path.string() + " is larger than " +
                   std::to_string(kMaxScenarioBytes / 1024) + " KiB; a scenario is a few lines");
  }
  // Duplicate keys would silently keep the last value: refuse them, naming the key.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const auto callback = [&](int /*depth*/, nlohmann::json::parse_event_t event,
                            nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty() && duplicate.empty()) {
      const std::string k = parsed.get<std::string>();
      if (!keys.back().insert(k).second) duplicate = k;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, callback);
  } catch (const nlohmann::json::parse_error& e) {
    throw BadInput("scenario file " + path.string() + " is not valid JSON: " + e.what());
  }
  if (!duplicate.empty()) {
    throw BadInput("scenario file " + path.string() + ": key \"" + duplicate +
                   "\" appears more than once");
  }
  return parse_scenario(j, path.string());
}

Scenario default_scenario() {
  return parse_scenario({{"name", "default"},
                         {"alpha", "1"},
                         {"beta", "1"},
                         {"d", "1"},
                         {"v0", "1"},
                         {"x0", "1"},
                         {"y0", "-1"}},
                        "default scenario");
}

int compare_decimal(const std::string& a, const std::string& b) {
  const auto x = parse_decimal(a);
  const auto y = parse_decimal(b);
  if (!x || !y) throw std::invalid_argument("compare_decimal: not decimals: " + a + ", " + b);
  return compare(*x, *y);
}

}  // namespace ovm
