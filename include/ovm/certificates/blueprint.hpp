// The paper's blueprint: every \label of the paper with its kind, a one-line statement, the
// labels its proof uses and how ovmcert covers it (blueprint/labels.json, embedded at build
// time). Each report derives every label's status from its claims' verdicts and the statuses
// of the labels it uses, and keys the certificates' findings (errata) to labels.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"

namespace ovm {

struct BlueprintLabel {
  std::string id;                   // the paper's \label, e.g. "E:philowerbound"
  std::string kind;                 // section, figure, equation, theorem, lemma, ...
  std::string statement;            // one line, in our own words
  std::vector<std::string> uses;    // labels the proof uses (logical dependencies)
  std::string coverage;             // declared: proved, argument, empirical, definition, ...
  std::vector<std::string> claims;  // claim ids whose verdicts decide the status
  std::vector<std::string> checks;  // optional claims: they count when a report has them
  std::string argument;             // for "argument": the argument, in a sentence
  std::string planned;              // the part that is to cover it, e.g. "flow"
  std::string note;                 // a remark on the paper's text, if any
};

// Parses and checks blueprint data (unique ids, known coverage values, every `uses` entry a
// label, no dependency cycle); throws std::runtime_error naming what is wrong.
std::vector<BlueprintLabel> parse_blueprint(const nlohmann::json& data);
// The embedded blueprint/labels.json, parsed once.
const std::vector<BlueprintLabel>& blueprint_labels();
// A dependency cycle as a list of labels (first == last), or empty when there is none.
std::vector<std::string> blueprint_cycle(const std::vector<BlueprintLabel>& labels);

// The "blueprint" section of report.json: per label its derived status, the reason, the
// claims with their verdicts and proofs (read from details.proof), and the counts. A label
// that names claims present in the report is proved only when every one of them is proved
// and every label it uses is proved, argued, a definition or structural; otherwise its
// declared coverage stands (a planned label lights up once its part reports the claims). An
// argued label whose claims are checked empirically stays argued (the check does not weaken
// the argument), unless a check fails. Optional `checks` count like claims when the report has
// them (so an undecided one blocks "proved") and are ignored when it has not.
nlohmann::json blueprint_json(const std::vector<BlueprintLabel>& labels,
                              const std::vector<Claim>& claims);
// The findings of the parts keyed by the first label each mentions ("general" when none):
// [{label, labels, proof, kind: "erratum" | "remark", text}].
nlohmann::json blueprint_errata(const std::vector<BlueprintLabel>& labels,
                                const std::vector<Certificate>& parts);

std::string blueprint_summary_markdown(const nlohmann::json& blueprint);  // for report.md
std::string blueprint_markdown(const nlohmann::json& blueprint, const std::string& figure);
std::string blueprint_dot(const nlohmann::json& blueprint);  // Graphviz, nodes by status
std::string errata_markdown(const nlohmann::json& errata);
std::string errata_tex(const nlohmann::json& errata);  // \ovmErratum{label}{text} per finding

// Writes blueprint.md, blueprint.dot (and blueprint.svg when Graphviz `dot` is on PATH),
// errata.md and errata.tex from report.extra["blueprint"] and report.extra["errata"].
void write_blueprint(const Certificate& report, const std::filesystem::path& dir);

}  // namespace ovm
