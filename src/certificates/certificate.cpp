#include "ovm/certificates/certificate.hpp"

#include <mpfr.h>
#include <unistd.h>

#include <algorithm>
#include <boost/version.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <system_error>

#include "ovm/build_info.hpp"
#include "ovm/io/output.hpp"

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
  std::tm utc{};
  gmtime_r(&now, &utc);  // certify-all writes its parts side by side: not std::gmtime's buffer
  std::strftime(created, sizeof created, "%Y-%m-%dT%H:%M:%SZ", &utc);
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

// Whether |x| is exactly the decimal of its first `digits` significant digits.
bool exact_in_digits(double x, int digits) {
  const auto [m, e] = truncated_digits(x, digits);
  mpfr_t v;
  mpfr_init2(v, 4096);  // a decimal of 17 digits and a double's range need far fewer bits
  const std::string text = "0." + m + "e" + std::to_string(e);
  const bool parsed_exactly = mpfr_set_str(v, text.c_str(), 10, MPFR_RNDN) == 0;
  const bool equal = mpfr_cmp_d(v, std::fabs(x)) == 0;
  mpfr_clear(v);
  return parsed_exactly && equal;
}

// x rounded in direction `rnd` to `digits` significant decimal digits, as "d.ddde-N".
std::string decimal_directed_string(double x, int digits, mpfr_rnd_t rnd) {
  if (x == 0) return "0";
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  mpfr_t v;
  mpfr_init2(v, 53);
  mpfr_set_d(v, x, MPFR_RNDN);
  mpfr_exp_t e = 0;
  char* raw = mpfr_get_str(nullptr, &e, 10, digits, v, rnd);
  std::string m(raw);
  mpfr_free_str(raw);
  mpfr_clear(v);
  const bool negative = m.front() == '-';
  if (negative) m.erase(0, 1);
  while (m.size() > 1 && m.back() == '0') m.pop_back();
  std::string out;
  const long point = static_cast<long>(e);  // digits before the decimal point
  if (point >= -4 && point <= 7) {
    // Positional: 0.00123, 12.5, 1985.
    if (point <= 0) {
      out = "0." + std::string(static_cast<std::size_t>(-point), '0') + m;
    } else {
      while (static_cast<long>(m.size()) < point) m += "0";
      out = m.substr(0, static_cast<std::size_t>(point));
      if (static_cast<long>(m.size()) > point) out += "." + m.substr(point);
    }
  } else {
    out =
        m.substr(0, 1) + (m.size() > 1 ? "." + m.substr(1) : "") + "e" + std::to_string(point - 1);
  }
  return (negative ? "-" : "") + out;
}

}  // namespace

std::string fmt_lower(double x, int digits) {
  return decimal_directed_string(x, digits, MPFR_RNDD);
}
std::string fmt_upper(double x, int digits) {
  return decimal_directed_string(x, digits, MPFR_RNDU);
}

std::string fmt_interval(const Interval& x) {
  // Appending (rather than "[" + ...) avoids a GCC 12 -Wrestrict false positive.
  std::string s("[");
  s += fmt_lower(x.lo());
  s += ", ";
  s += fmt_upper(x.hi());
  s += "]";
  return s;
}

ShortBounds short_bounds(const Interval& x, int digits) {
  ShortBounds b;
  b.lo = decimal_directed_string(x.lo(), digits, MPFR_RNDD);
  b.hi = decimal_directed_string(x.hi(), digits, MPFR_RNDU);
  if (!std::isfinite(x.lo()) || !std::isfinite(x.hi())) {
    b.mid = "0";  // an unbounded enclosure: no finite radius contains it
    b.rad = "inf";
    return b;
  }
  // mid +- rad: mid is the decimal midpoint to `digits` digits; rad the larger distance to an
  // endpoint, computed exactly and rounded up to two digits, so [mid - rad, mid + rad]
  // contains [lo, hi].
  mpfr_t lo, hi, mid, mid_up, d1, d2;
  for (mpfr_ptr v : {lo, hi, mid, mid_up, d1, d2}) mpfr_init2(v, 4096);
  mpfr_set_d(lo, x.lo(), MPFR_RNDN);
  mpfr_set_d(hi, x.hi(), MPFR_RNDN);
  mpfr_add(mid, lo, hi, MPFR_RNDN);  // exact at 4096 bits
  mpfr_div_2ui(mid, mid, 1, MPFR_RNDN);
  // Two digits more than the enclosure's certain ones, so that rad is about its half-width.
  const double m = mpfr_get_d(mid, MPFR_RNDN);
  const double rel = m == 0 ? 1.0 : x.width() / std::fabs(m);
  const int mid_digits =
      rel <= 0 ? 17 : std::clamp(static_cast<int>(std::ceil(-std::log10(rel))) + 2, 1, 17);
  b.mid = decimal_directed_string(m, mid_digits, MPFR_RNDN);
  // The decimal mid need not be a binary number: bracket it.
  mpfr_set_str(mid, b.mid.c_str(), 10, MPFR_RNDD);
  mpfr_set_str(mid_up, b.mid.c_str(), 10, MPFR_RNDU);
  mpfr_sub(d1, hi, mid, MPFR_RNDU);
  mpfr_sub(d2, mid_up, lo, MPFR_RNDU);
  mpfr_max(d1, d1, d2, MPFR_RNDU);
  b.rad = mpfr_zero_p(d1) ? "0" : decimal_directed_string(mpfr_get_d(d1, MPFR_RNDU), 2, MPFR_RNDU);
  for (mpfr_ptr v : {lo, hi, mid, mid_up, d1, d2}) mpfr_clear(v);
  return b;
}

std::string latex_number(const std::string& decimal) {
  if (decimal == "inf") return "\\infty";
  if (decimal == "-inf") return "-\\infty";
  if (decimal == "nan") return "\\text{undefined}";
  const std::size_t e = decimal.find('e');
  if (e == std::string::npos) return decimal;
  return decimal.substr(0, e) + "\\times 10^{" + decimal.substr(e + 1) + "}";
}

std::string latex_escape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '{':
      case '}':
      case '%':
      case '$':
      case '&':
      case '#':
      case '_':
        out += '\\';
        out += ch;
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      default:
        out += static_cast<unsigned char>(ch) < 0x20 ? ' ' : ch;
    }
  }
  return out;
}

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
  // A point interval is exact only when its double is exactly these digits (0.1 is not).
  const bool exact = n == a.size() && x.lo() == x.hi() && exact_in_digits(x.lo(), kDigits);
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
                  {"details", c.details},
                  {"uses", c.uses}});
  }
  nlohmann::json j = {
      {"schema", "ovmcert/1"},      {"proof", proof},      {"scenario", scenario.to_json()},
      {"provenance", provenance()}, {"constants", consts}, {"claims", cl},
      {"findings", findings},       {"seconds", seconds},  {"verdict", to_string(verdict())}};
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

namespace {

// The report's sections: constants, claims (with their witnesses) and provenance.
void md_constants(std::ostream& md, const std::vector<Constant>& constants) {
  if (constants.empty()) return;
  md << "## Constants\n\nEach enclosure contains the exact value; for a supremum `lo` is a "
        "rigorously evaluated point and `hi` a proved bound.\n\n";
  md << "| constant | lo | hi | certain digits | what |\n|---|---|---|---|---|\n";
  for (const Constant& c : constants) {
    md << "| `" << c.name << "` | " << fmt_lower(c.value.lo()) << " | " << fmt_upper(c.value.hi())
       << " | $" << certain_digits_latex(c.value) << "$ | " << md_cell(c.note) << " |\n";
  }
  md << "\n";
}

void md_claims(std::ostream& md, const std::vector<Claim>& claims) {
  if (claims.empty()) return;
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

void md_provenance(std::ostream& md) {
  const nlohmann::json p = provenance();
  md << "## Provenance\n\novmcert " << p["version"].get<std::string>() << " (git "
     << p["git"].get<std::string>() << "), " << p["compiler"].get<std::string>() << ", flags `"
     << p["flags"].get<std::string>() << "`, Boost " << p["boost"].get<std::string>() << ", MPFR "
     << p["mpfr"].get<std::string>() << ", created " << p["created"].get<std::string>() << ".\n";
}

}  // namespace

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
  md_constants(md, constants);
  md_claims(md, claims);
  if (!findings.empty()) {
    md << "## Findings\n\n";
    for (const std::string& f : findings) md << "- " << f << "\n";
    md << "\n";
  }
  md << markdown_extra;
  md_provenance(md);
  return md.str();
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp =
      path.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot write " + tmp.string() + ": " + std::strerror(errno));
    out << content;
    out.flush();
    out.close();
    if (!out) {
      const int err = errno;
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw IoError("cannot write " + path.string() + ": " + std::strerror(err));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError("cannot write " + path.string() + ": " + ec.message());
}

void write_certificate(const Certificate& c, const std::filesystem::path& dir) {
  write_file_atomic(dir / (c.proof + ".json"), c.to_json().dump(2) + "\n");
  write_file_atomic(dir / (c.proof + ".md"), c.to_markdown());
}

}  // namespace ovm
