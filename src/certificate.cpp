#include "ovm/certificate.hpp"

#include <mpfr.h>
#include <unistd.h>

#include <boost/version.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <system_error>

#include "ovm/build_info.hpp"

namespace ovm {

std::string to_string(Verdict v) {
  switch (v) {
    case Verdict::proved:
      return "proved";
    case Verdict::consistent:
      return "consistent";
    case Verdict::refuted:
      return "refuted";
    case Verdict::inconclusive:
      return "inconclusive";
  }
  return "inconclusive";
}

bool passes(Verdict v) {
  return v == Verdict::proved || v == Verdict::consistent;
}

Verdict Certificate::verdict() const {
  bool any_consistent = false;
  bool any_inconclusive = false;
  for (const Claim& c : claims) {
    if (c.verdict == Verdict::refuted) return Verdict::refuted;
    any_inconclusive |= c.verdict == Verdict::inconclusive;
    any_consistent |= c.verdict == Verdict::consistent;
  }
  if (claims.empty() || any_inconclusive) return Verdict::inconclusive;
  return any_consistent ? Verdict::consistent : Verdict::proved;
}

const Constant* Certificate::constant(const std::string& name) const {
  for (const Constant& c : constants) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

nlohmann::json interval_json(const Interval& x) {
  return {{"lo", x.lo()}, {"hi", x.hi()}, {"lo_hex", hex(x.lo())}, {"hi_hex", hex(x.hi())}};
}

nlohmann::json provenance() {
  char created[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(created, sizeof created, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"version", build_info::version},       {"git", build_info::git},
          {"compiler", build_info::compiler},     {"flags", build_info::flags},
          {"build_type", build_info::build_type}, {"boost", BOOST_LIB_VERSION},
          {"mpfr", mpfr_get_version()},           {"created", created}};
}

std::string fmt_double(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

nlohmann::json interval_pair(const Interval& x) {
  return nlohmann::json::array({x.lo(), x.hi()});
}

std::string fmt_short(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", s);
  return buf;
}

std::string md_cell(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|') out += '\\';
    out += ch == '\n' ? ' ' : ch;
  }
  return out;
}

std::string fmt_interval(const Interval& x) {
  // Appending (rather than "[" + ...) avoids a GCC 12 -Wrestrict false positive.
  std::string s("[");
  s += fmt_double(x.lo());
  s += ", ";
  s += fmt_double(x.hi());
  s += "]";
  return s;
}

namespace {

// |x| truncated to `digits` significant decimal digits: the digit string and the exponent.
std::pair<std::string, long> truncated_digits(double x, int digits) {
  mpfr_t v;
  mpfr_init2(v, 53);
  mpfr_set_d(v, std::fabs(x), MPFR_RNDN);
  mpfr_exp_t e = 0;
  char* s = mpfr_get_str(nullptr, &e, 10, digits, v, MPFR_RNDZ);
  std::pair<std::string, long> r{s, static_cast<long>(e)};
  mpfr_free_str(s);
  mpfr_clear(v);
  return r;
}

}  // namespace

std::string certain_digits_latex(const Interval& x) {
  const std::string fallback = fmt_interval(x);
  if (!std::isfinite(x.lo()) || !std::isfinite(x.hi())) return fallback;
  if (x.lo() == 0 && x.hi() == 0) return "0";
  if (x.lo() < 0 && x.hi() > 0) return fallback;
  // Both endpoints have the same sign: truncation toward zero is monotone, so digits on
  // which both truncations agree are digits of every point in between.
  constexpr int kDigits = 17;
  const auto [a, ea] = truncated_digits(x.lo(), kDigits);
  const auto [b, eb] = truncated_digits(x.hi(), kDigits);
  if (ea != eb || x.lo() == 0 || x.hi() == 0) return fallback;
  std::size_t n = 0;
  while (n < a.size() && a[n] == b[n]) ++n;
  if (n == 0) return fallback;
  const bool exact = n == a.size() && x.lo() == x.hi();
  std::string mantissa = a.substr(0, n);
  std::string out;
  if (ea > 0 && ea <= 21) {
    // Certain digits that stop before the decimal point cannot be written as a prefix.
    if (static_cast<long>(n) < ea && !exact) return fallback;
    while (static_cast<long>(mantissa.size()) < ea) mantissa += "0";
    out = mantissa.substr(0, ea);
    if (static_cast<long>(mantissa.size()) > ea || !exact) out += "." + mantissa.substr(ea);
  } else if (ea <= 0 && ea > -8) {
    out = "0." + std::string(static_cast<std::size_t>(-ea), '0') + mantissa;
  } else {
    out = mantissa.substr(0, 1) + (mantissa.size() > 1 ? "." + mantissa.substr(1) : "") +
          "\\times 10^{" + std::to_string(ea - 1) + "}";
  }
  if (exact && out.find('.') != std::string::npos && out.find('\\') == std::string::npos) {
    while (out.back() == '0') out.pop_back();
    if (out.back() == '.') out.pop_back();
  }
  const bool negative = x.hi() < 0;
  return (negative ? "-" : "") + out + (exact ? "" : "\\ldots");
}

std::string latex_macro_name(const std::string& constant) {
  static const char* words[] = {"Zero", "One", "Two",   "Three", "Four",
                                "Five", "Six", "Seven", "Eight", "Nine"};
  std::string out = "ovm";
  bool upper = true;
  for (char ch : constant) {
    if (ch == '_') {
      upper = true;
    } else if (std::isdigit(static_cast<unsigned char>(ch))) {
      out += words[ch - '0'];
      upper = true;
    } else if (std::isalpha(static_cast<unsigned char>(ch))) {
      out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
      upper = false;
    }
  }
  return out;
}

nlohmann::json Certificate::to_json() const {
  nlohmann::json consts = nlohmann::json::object();
  for (const Constant& c : constants) {
    nlohmann::json e = interval_json(c.value);
    e["note"] = c.note;
    consts[c.name] = e;
  }
  nlohmann::json cl = nlohmann::json::array();
  for (const Claim& c : claims) {
    cl.push_back({{"id", c.id},
                  {"statement", c.statement},
                  {"verdict", to_string(c.verdict)},
                  {"method", c.method},
                  {"margin", c.margin ? interval_json(*c.margin) : nlohmann::json()},
                  {"seconds", c.seconds},
                  {"witness", c.witness},
                  {"details", c.details}});
  }
  nlohmann::json j = {
      {"schema", "ovmcert/1"},      {"proof", proof},      {"scenario", scenario.to_json()},
      {"provenance", provenance()}, {"constants", consts}, {"claims", cl},
      {"findings", findings},       {"seconds", seconds},  {"verdict", to_string(verdict())}};
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

std::string Certificate::to_markdown() const {
  std::ostringstream md;
  md << "# ovmcert certificate: " << proof << "\n\n";
  md << "Scenario `" << scenario.name << "`: ";
  const nlohmann::json sj = scenario.to_json();
  bool first = true;
  for (const std::string& k : param_names()) {
    md << (first ? "" : ", ") << k << " = " << sj[k].dump();
    first = false;
  }
  md << ". Overall verdict: **" << to_string(verdict()) << "**.\n\n";
  if (!constants.empty()) {
    md << "## Constants\n\nEach enclosure contains the exact value; for a supremum `lo` is a "
          "rigorously evaluated point and `hi` a proved bound.\n\n";
    md << "| constant | lo | hi | certain digits | what |\n|---|---|---|---|---|\n";
    for (const Constant& c : constants) {
      md << "| `" << c.name << "` | " << fmt_double(c.value.lo()) << " | "
         << fmt_double(c.value.hi()) << " | $" << certain_digits_latex(c.value) << "$ | "
         << md_cell(c.note) << " |\n";
    }
    md << "\n";
  }
  if (!claims.empty()) {
    md << "## Claims\n\n| claim | verdict | statement | margin | method | s |\n"
          "|---|---|---|---|---|---|\n";
    for (const Claim& c : claims) {
      md << "| `" << c.id << "` | **" << to_string(c.verdict) << "** | " << md_cell(c.statement)
         << " | " << (c.margin ? fmt_interval(*c.margin) : std::string("")) << " | "
         << md_cell(c.method) << " | " << fmt_seconds(c.seconds) << " |\n";
    }
    md << "\n";
    for (const Claim& c : claims) {
      if (!c.witness.is_null()) {
        md << "Witness for `" << c.id << "`: `" << c.witness.dump() << "`\n\n";
      }
    }
  }
  if (!findings.empty()) {
    md << "## Findings\n\n";
    for (const std::string& f : findings) md << "- " << f << "\n";
    md << "\n";
  }
  md << markdown_extra;
  const nlohmann::json p = provenance();
  md << "## Provenance\n\novmcert " << p["version"].get<std::string>() << " (git "
     << p["git"].get<std::string>() << "), " << p["compiler"].get<std::string>() << ", flags `"
     << p["flags"].get<std::string>() << "`, Boost " << p["boost"].get<std::string>() << ", MPFR "
     << p["mpfr"].get<std::string>() << ", created " << p["created"].get<std::string>() << ".\n";
  return md.str();
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp =
      path.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  std::filesystem::rename(tmp, path);
}

void write_certificate(const Certificate& c, const std::filesystem::path& dir) {
  write_file_atomic(dir / (c.proof + ".json"), c.to_json().dump(2) + "\n");
  write_file_atomic(dir / (c.proof + ".md"), c.to_markdown());
}

}  // namespace ovm
