// Certificates (DESIGN.md, "Certificates"): constants as enclosures, claims with verdicts,
// provenance; written as JSON and Markdown, atomically.
#pragma once

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/io/scenario.hpp"

namespace ovm {

// "proved" / "refuted" / "inconclusive" for proofs; "consistent" / "refuted" for empirical
// checks.
enum class Verdict { proved, consistent, refuted, inconclusive };
std::string to_string(Verdict v);
bool passes(Verdict v);  // proved or consistent

struct Constant {
  std::string name;  // as in MATH.md's table
  Interval value;    // encloses the exact value (for a sup: lo evaluated, hi proved)
  std::string note;  // what it is, in a few words
};

struct Claim {
  std::string id;         // the paper's label, e.g. "E:fbound"
  std::string statement;  // what exactly is claimed, with numbers
  Verdict verdict = Verdict::inconclusive;
  std::string method;              // how the verdict was reached
  std::optional<Interval> margin;  // slack of the inequality, when there is one
  double seconds = 0.0;
  nlohmann::json witness;         // null, or a point that refutes the claim / an undecided box
  nlohmann::json details;         // anything else worth recording (null when nothing)
  std::vector<std::string> uses;  // the claims its verdict rests on (claim_graph.hpp)
};

struct Certificate {
  std::string proof;  // "constants", "barrier", ...
  Scenario scenario;
  std::vector<Constant> constants;
  std::vector<Claim> claims;
  std::vector<std::string> findings;                // errata, sharpness remarks (Markdown text)
  nlohmann::json extra = nlohmann::json::object();  // proof-specific sections of the JSON
  std::string markdown_extra;                       // proof-specific sections of the page
  double seconds = 0.0;

  Verdict verdict() const;  // proved only when every claim is proved
  const Constant* constant(const std::string& name) const;
  nlohmann::json to_json() const;
  std::string to_markdown() const;
};

// Times a claim: sets seconds from the time the callable takes.
template <class F>
Claim timed_claim(F&& make) {
  const auto start = std::chrono::steady_clock::now();
  Claim c = make();
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return c;
}

nlohmann::json interval_json(const Interval& x);  // {lo, hi, lo_hex, hi_hex}
nlohmann::json interval_pair(const Interval& x);  // [lo, hi]
nlohmann::json provenance();

// The digits of an enclosure that are certain, e.g. "1.985145031234\ldots"; or a LaTeX
// interval "[lo, hi]" when not even the leading digit is shared.
std::string certain_digits_latex(const Interval& x);
// Short outward-rounded decimal bounds of an enclosure (lo rounded down, hi up, to `digits`
// significant digits) and a decimal mid +- rad whose interval contains the enclosure.
struct ShortBounds {
  std::string lo, hi, mid, rad;
};
ShortBounds short_bounds(const Interval& x, int digits = 6);
// "2.1e-16" -> "2.1\times 10^{-16}" (math mode); plain decimals unchanged.
std::string latex_number(const std::string& decimal);
// Text safe inside LaTeX (and inside a LaTeX comment): special characters escaped, control
// characters (a newline would end a comment) replaced by spaces.
std::string latex_escape(const std::string& text);
// "ybar" -> "ovmYbar", "K_phi_dagger_0" -> "ovmKPhiDaggerZero".
std::string latex_macro_name(const std::string& constant);

// Write `content` to `path` via a temporary file in the same folder and a rename.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
// Writes <dir>/<proof>.json and <dir>/<proof>.md.
void write_certificate(const Certificate& c, const std::filesystem::path& dir);

// Markdown helpers shared by the reports.
// "[lo, hi]" with 17 significant digits, rounded outward: the printed interval contains x.
std::string fmt_interval(const Interval& x);
// A bound as a reader may cite it: rounded down (fmt_lower) or up (fmt_upper) to `digits`
// significant digits, so "<= fmt_upper(b)" is implied by "<= b". Non-finite: "inf", "-inf", "nan".
std::string fmt_lower(double x, int digits = 17);
std::string fmt_upper(double x, int digits = 17);
std::string fmt_double(double x);
std::string fmt_seconds(double s);
std::string fmt_short(double x);  // 6 significant digits, rounded to nearest: estimates only
std::string md_cell(const std::string& text);  // escapes | for a Markdown table cell

}  // namespace ovm
