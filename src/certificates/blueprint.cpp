#include "ovm/certificates/blueprint.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ovm/blueprint_labels.hpp"
#include "ovm/certificates/dependency_cycle.hpp"
#include "ovm/io/figure.hpp"

namespace ovm {

namespace {

const std::vector<std::string>& coverage_values() {
  static const std::vector<std::string> v = {"proved",     "argument", "empirical",  "definition",
                                             "structural", "planned",  "not covered"};
  return v;
}

// Statuses a label may use and still be shown proved (or argued).
bool settled(const std::string& status) {
  return status == "proved" || status == "argument" || status == "definition" ||
         status == "structural";
}

std::string str_field(const nlohmann::json& j, const char* key, bool required) {
  if (!j.contains(key)) {
    if (required) throw std::runtime_error(std::string("blueprint: a label lacks \"") + key + "\"");
    return "";
  }
  if (!j.at(key).is_string()) {
    throw std::runtime_error(std::string("blueprint: \"") + key + "\" is not a string");
  }
  return j.at(key).get<std::string>();
}

std::vector<std::string> list_field(const nlohmann::json& j, const char* key) {
  std::vector<std::string> out;
  if (!j.contains(key)) return out;
  for (const nlohmann::json& e : j.at(key)) {
    if (!e.is_string()) {
      throw std::runtime_error(std::string("blueprint: \"") + key + "\" holds a non-string");
    }
    out.push_back(e.get<std::string>());
  }
  return out;
}

std::string color_of(const std::string& status) {
  static const std::map<std::string, std::string> colors = {
      {"proved", "#66bb6a"},     {"argument", "#90caf9"},    {"definition", "#e0e0e0"},
      {"structural", "#ffffff"}, {"empirical", "#fff176"},   {"conditional", "#ffcc80"},
      {"planned", "#ce93d8"},    {"not covered", "#ef9a9a"}, {"inconclusive", "#ff8a65"},
      {"refuted", "#e53935"}};
  const auto it = colors.find(status);
  return it == colors.end() ? "#ffffff" : it->second;
}

const std::vector<std::string>& status_order() {
  static const std::vector<std::string> v = {
      "proved",     "conditional", "argument",    "empirical",    "definition",
      "structural", "planned",     "not covered", "inconclusive", "refuted"};
  return v;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

}  // namespace

std::vector<BlueprintLabel> parse_blueprint(const nlohmann::json& data) {
  if (!data.is_object() || !data.contains("labels") || !data.at("labels").is_array()) {
    throw std::runtime_error("blueprint: expected an object with a \"labels\" array");
  }
  std::vector<BlueprintLabel> labels;
  std::set<std::string> ids;
  for (const nlohmann::json& j : data.at("labels")) {
    BlueprintLabel l;
    l.id = str_field(j, "id", true);
    l.kind = str_field(j, "kind", true);
    l.statement = str_field(j, "statement", true);
    l.coverage = str_field(j, "coverage", true);
    l.argument = str_field(j, "argument", false);
    l.planned = str_field(j, "planned", false);
    l.note = str_field(j, "note", false);
    l.uses = list_field(j, "uses");
    l.claims = list_field(j, "claims");
    l.checks = list_field(j, "checks");
    const auto& cv = coverage_values();
    if (std::find(cv.begin(), cv.end(), l.coverage) == cv.end()) {
      throw std::runtime_error("blueprint: " + l.id + " has unknown coverage \"" + l.coverage +
                               "\"");
    }
    if (l.coverage == "argument" && l.argument.empty()) {
      throw std::runtime_error("blueprint: " + l.id + " is argued but names no argument");
    }
    if (!ids.insert(l.id).second) throw std::runtime_error("blueprint: duplicate label " + l.id);
    labels.push_back(std::move(l));
  }
  for (const BlueprintLabel& l : labels) {
    for (const std::string& u : l.uses) {
      if (!ids.count(u)) throw std::runtime_error("blueprint: " + l.id + " uses unknown " + u);
    }
  }
  const std::vector<std::string> cycle = blueprint_cycle(labels);
  if (!cycle.empty())
    throw std::runtime_error("blueprint: dependency cycle " + join(cycle, " -> "));
  return labels;
}

const std::vector<BlueprintLabel>& blueprint_labels() {
  static const std::vector<BlueprintLabel> labels =
      parse_blueprint(nlohmann::json::parse(generated::blueprint_labels_json));
  return labels;
}

std::vector<std::string> blueprint_cycle(const std::vector<BlueprintLabel>& labels) {
  return dependency_cycle(labels);
}

namespace {

// What the claims a label names say: one row per claim, and whether any is present, refuted,
// undecided (inconclusive or missing) or only checked on simulated paths.
struct ClaimsSeen {
  nlohmann::json named = nlohmann::json::array();
  bool any_present = false, refuted = false, open = false, empirical = false;
  std::vector<std::string> undecided;
};

// The status of each label, derived from its claims' verdicts and the labels it uses
// (derived first: the uses are acyclic, checked on parse).
class LabelDeriver {
 public:
  LabelDeriver(const std::vector<BlueprintLabel>& labels, const std::vector<Claim>& claims) {
    for (const Claim& c : claims) by_id_[c.id].push_back(&c);
    for (const BlueprintLabel& l : labels) label_of_[l.id] = &l;
    for (const BlueprintLabel& l : labels) {
      for (const std::string& id : l.claims) label_of_claim_.emplace(id, l.id);
      for (const std::string& id : l.checks) label_of_claim_.emplace(id, l.id);
    }
  }

  const nlohmann::json& derive(const BlueprintLabel& l) {
    if (const auto it = done_.find(l.id); it != done_.end()) return it->second;
    for (const std::string& u : l.uses) derive(*label_of_.at(u));  // acyclic: checked on parse
    std::vector<std::pair<std::string, bool>> wanted;              // (claim id, required)
    for (const std::string& id : l.claims) wanted.emplace_back(id, true);
    for (const std::string& id : l.checks) wanted.emplace_back(id, false);
    const ClaimsSeen seen = claims_seen(wanted);
    auto [status, reason] = own_status(l, seen);
    if (status == "proved" || status == "argument" || status == "definition") {
      make_conditional(l, status, reason);
    }
    nlohmann::json e = {
        {"id", l.id},           {"kind", l.kind},      {"statement", l.statement},
        {"status", status},     {"reason", reason},    {"declared", l.coverage},
        {"claims", seen.named}, {"uses", l.uses},      {"code_uses", code_uses(l, wanted)},
        {"note", l.note},       {"planned", l.planned}};
    return done_.emplace(l.id, std::move(e)).first->second;
  }

 private:
  // The label of a claim id: the label that names it (as a claim or a check), else the label
  // of that id.
  std::string label_for(const std::string& id) const {
    const auto it = label_of_claim_.find(id);
    return it != label_of_claim_.end() ? it->second : label_of_.count(id) ? id : std::string();
  }

  ClaimsSeen claims_seen(const std::vector<std::pair<std::string, bool>>& wanted) const {
    ClaimsSeen s;
    for (const auto& [id, required] : wanted) {
      const auto it = by_id_.find(id);
      if (it == by_id_.end()) {
        s.named.push_back(
            {{"id", id}, {"verdict", required ? "missing" : "not run"}, {"proof", nullptr}});
        if (required) {
          s.undecided.push_back(id + " (missing)");
          s.open = true;
        }
        continue;
      }
      s.any_present = true;
      for (const Claim* c : it->second) {
        const std::string proof = c->details.is_object() && c->details.contains("proof")
                                      ? c->details["proof"].get<std::string>()
                                      : std::string();
        s.named.push_back({{"id", id}, {"verdict", to_string(c->verdict)}, {"proof", proof}});
        if (c->verdict == Verdict::refuted) s.refuted = true;
        if (c->verdict == Verdict::inconclusive) {
          s.open = true;
          s.undecided.push_back(id + " (inconclusive)");
        }
        if (c->verdict == Verdict::consistent) s.empirical = true;
      }
    }
    return s;
  }

  // The code's declared uses (claim_graph.hpp) of the label's claims, as labels.
  nlohmann::json code_uses(const BlueprintLabel& l,
                           const std::vector<std::pair<std::string, bool>>& wanted) const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [id, required] : wanted) {
      const auto it = by_id_.find(id);
      if (it == by_id_.end()) continue;
      for (const Claim* c : it->second) {
        for (const std::string& u : c->uses) {
          const std::string ul = label_for(u);
          const nlohmann::json e = ul.empty() ? nlohmann::json(u) : nlohmann::json(ul);
          if (ul != l.id && std::find(out.begin(), out.end(), e) == out.end()) out.push_back(e);
        }
      }
    }
    return out;
  }

  // The status from the label's own claims (or, with none in the report, its declaration).
  static std::pair<std::string, std::string> own_status(const BlueprintLabel& l,
                                                        const ClaimsSeen& s) {
    if (s.any_present) {
      if (s.refuted) return {"refuted", "a claim is refuted"};
      if (s.open) return {"inconclusive", "undecided: " + join(s.undecided, ", ")};
      if (l.coverage == "argument") {
        // True by the argument; a computation never raises a label above what it is declared
        // (a residual bound or a simulation only checks the argument).
        return {"argument", l.argument + (s.empirical ? " Also checked on simulated paths."
                                                      : " Also checked by interval computation.")};
      }
      if (s.empirical) return {"empirical", "checked on simulated paths"};
      return {"proved", "every claim proved by interval computation"};
    }
    if (l.coverage == "proved" || l.coverage == "empirical") {
      return {"not covered", "none of its claims (" + join(l.claims, ", ") + ") is in this report"};
    }
    return {l.coverage, l.coverage == "argument"  ? l.argument
                        : l.coverage == "planned" ? "to be covered by the " + l.planned + " part"
                                                  : ""};
  }

  // Proved, argued or a definition, but using a label that is not settled: conditional.
  void make_conditional(const BlueprintLabel& l, std::string& status, std::string& reason) const {
    std::vector<std::string> unsettled;
    for (const std::string& u : l.uses) {
      const std::string us = done_.at(u)["status"].get<std::string>();
      if (!settled(us)) unsettled.push_back(u + " (" + us + ")");
    }
    if (unsettled.empty()) return;
    reason = (status == "proved"       ? "its claims are proved, but it uses "
              : status == "definition" ? "a definition, but it uses "
                                       : "argued (" + l.argument + "), but it uses ") +
             join(unsettled, ", ");
    status = "conditional";
  }

  std::map<std::string, std::vector<const Claim*>> by_id_;
  std::map<std::string, const BlueprintLabel*> label_of_;
  std::map<std::string, std::string> label_of_claim_;
  std::map<std::string, nlohmann::json> done_;
};

// The claims that no label names (as a claim or a check).
nlohmann::json unkeyed_claims(const std::vector<BlueprintLabel>& labels,
                              const std::vector<Claim>& claims) {
  std::set<std::string> keyed;
  for (const BlueprintLabel& l : labels) {
    keyed.insert(l.claims.begin(), l.claims.end());
    keyed.insert(l.checks.begin(), l.checks.end());
  }
  nlohmann::json unkeyed = nlohmann::json::array();
  for (const Claim& c : claims) {
    if (keyed.count(c.id)) continue;
    unkeyed.push_back(
        {{"id", c.id},
         {"verdict", to_string(c.verdict)},
         {"statement", c.statement},
         {"proof", c.details.is_object() && c.details.contains("proof") ? c.details["proof"]
                                                                        : nlohmann::json()}});
  }
  return unkeyed;
}

}  // namespace

nlohmann::json blueprint_json(const std::vector<BlueprintLabel>& labels,
                              const std::vector<Claim>& claims) {
  LabelDeriver deriver(labels, claims);
  nlohmann::json rows = nlohmann::json::array();
  std::map<std::string, int> counts;
  for (const std::string& s : status_order()) counts[s] = 0;
  for (const BlueprintLabel& l : labels) {
    const nlohmann::json& e = deriver.derive(l);
    counts[e["status"].get<std::string>()] += 1;
    rows.push_back(e);
  }
  nlohmann::json count_json = nlohmann::json::object();
  for (const std::string& s : status_order()) count_json[s] = counts[s];
  return {
      {"labels", rows}, {"counts", count_json}, {"unkeyed_claims", unkeyed_claims(labels, claims)}};
}

nlohmann::json blueprint_errata(const std::vector<BlueprintLabel>& labels,
                                const std::vector<Certificate>& parts) {
  std::set<std::string> ids;
  for (const BlueprintLabel& l : labels) ids.insert(l.id);
  static const std::regex label_re("[A-Za-z]+:[A-Za-z0-9_]+");
  nlohmann::json out = nlohmann::json::array();
  for (const Certificate& c : parts) {
    for (const std::string& f : c.findings) {
      std::vector<std::string> named;
      for (auto it = std::sregex_iterator(f.begin(), f.end(), label_re);
           it != std::sregex_iterator(); ++it) {
        const std::string m = it->str();
        if (ids.count(m) && std::find(named.begin(), named.end(), m) == named.end()) {
          named.push_back(m);
        }
      }
      const bool erratum = f.find("rratum") != std::string::npos;
      out.push_back({{"label", named.empty() ? std::string("general") : named.front()},
                     {"labels", named},
                     {"proof", c.proof},
                     {"kind", erratum ? "erratum" : "remark"},
                     {"text", f}});
    }
  }
  return out;
}

std::string blueprint_summary_markdown(const nlohmann::json& bp) {
  std::ostringstream md;
  md << "## Blueprint\n\nHow each of the paper's " << bp["labels"].size()
     << " labels is covered (derived from the claims' verdicts; a label is proved only when "
        "the labels it uses are settled). Full matrix and dependency graph: "
        "[blueprint.md](blueprint.md); errata keyed by label: [errata.md](errata.md) and "
        "`errata.tex`.\n\n| status | labels |\n|---|---|\n";
  for (const std::string& s : status_order()) {
    const int n = bp["counts"].value(s, 0);
    if (n > 0) md << "| " << s << " | " << n << " |\n";
  }
  md << "\n";
  return md.str();
}

namespace {

// One row of the matrix: the label, its claims with their parts, its uses (the code's
// declared ones marked) and how it is covered.
void matrix_row(std::ostringstream& md, const nlohmann::json& e) {
  std::vector<std::string> claims;
  for (const nlohmann::json& c : e["claims"]) {
    const std::string proof = c["proof"].is_string() ? c["proof"].get<std::string>() : "";
    claims.push_back("`" + c["id"].get<std::string>() + "` " + c["verdict"].get<std::string>() +
                     (proof.empty() ? "" : " ([" + proof + "](" + proof + ".md))"));
  }
  std::vector<std::string> uses;
  for (const nlohmann::json& u : e["uses"]) uses.push_back("`" + u.get<std::string>() + "`");
  for (const nlohmann::json& u : e.value("code_uses", nlohmann::json::array())) {
    if (std::find(e["uses"].begin(), e["uses"].end(), u) != e["uses"].end()) continue;
    uses.push_back("`" + u.get<std::string>() + "` (code)");
  }
  std::string how = e["reason"].get<std::string>();
  if (!e["planned"].get<std::string>().empty() && e["status"] != "proved") {
    how += (how.empty() ? "" : "; ") + std::string("planned: ") + e["planned"].get<std::string>();
  }
  if (!e["note"].get<std::string>().empty()) {
    how += (how.empty() ? "" : " ") + std::string("Note: ") + e["note"].get<std::string>();
  }
  md << "| `" << e["id"].get<std::string>() << "` | " << e["kind"].get<std::string>() << " | "
     << md_cell(e["statement"].get<std::string>()) << " | **" << e["status"].get<std::string>()
     << "** | " << md_cell(join(claims, "; ")) << " | " << join(uses, ", ") << " | " << md_cell(how)
     << " |\n";
}

}  // namespace

std::string blueprint_markdown(const nlohmann::json& bp, const std::string& figure) {
  std::ostringstream md;
  md << "# ovmcert blueprint\n\nEvery `\\label` of the paper: its kind, what it says (in our "
        "words), how ovmcert covers it and which labels its proof uses. Statuses: **proved** "
        "(every claim named is proved by interval computation and every label used is "
        "settled), **conditional** (proved, argued or a definition, but a label it uses is not "
        "settled), "
        "**argument** (true by the argument given), **empirical** (checked on simulated "
        "paths), **definition**, **structural** (a section or figure), **planned** (a part "
        "that is to cover it), **not covered**, **inconclusive**, **refuted**.\n\n";
  md << "| status | labels |\n|---|---|\n";
  for (const std::string& s : status_order()) {
    md << "| " << s << " | " << bp["counts"].value(s, 0) << " |\n";
  }
  md << "\n## Matrix\n\n| label | kind | statement | status | claims | uses | how |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const nlohmann::json& e : bp["labels"]) matrix_row(md, e);
  if (!bp["unkeyed_claims"].empty()) {
    md << "\n## Claims not keyed to a label\n\n| claim | verdict | part | statement |\n"
          "|---|---|---|---|\n";
    for (const nlohmann::json& c : bp["unkeyed_claims"]) {
      md << "| `" << c["id"].get<std::string>() << "` | " << c["verdict"].get<std::string>()
         << " | " << (c["proof"].is_string() ? c["proof"].get<std::string>() : "") << " | "
         << md_cell(c["statement"].get<std::string>()) << " |\n";
    }
  }
  md << "\n## Dependency graph\n\nAn arrow A -> B means that the proof of B uses A; nodes are "
        "coloured by status. Bold arrows are the uses the code declares for the claims it "
        "computes (a claim is proved only when the claims it uses are); grey arrows are the "
        "paper's other uses (blueprint/labels.json). Graphviz source: "
        "[blueprint.dot](blueprint.dot).\n\n"
     << figure << "\n";
  return md.str();
}

std::string blueprint_dot(const nlohmann::json& bp) {
  std::ostringstream dot;
  dot << "// ovmcert blueprint: an edge A -> B means that the proof of B uses A.\n"
         "digraph blueprint {\n  rankdir=LR;\n  node [shape=box, style=filled, "
         "fontname=\"Helvetica\", fontsize=10];\n";
  for (const nlohmann::json& e : bp["labels"]) {
    const std::string status = e["status"].get<std::string>();
    dot << "  \"" << e["id"].get<std::string>() << "\" [fillcolor=\"" << color_of(status)
        << "\", tooltip=\"" << e["kind"].get<std::string>() << ": " << status << "\"];\n";
  }
  // Edges: the uses the code declares for the claims it computes (bold), and the paper's uses
  // of labels.json that no code declaration covers (grey).
  std::set<std::string> ids;
  for (const nlohmann::json& e : bp["labels"]) ids.insert(e["id"].get<std::string>());
  for (const nlohmann::json& e : bp["labels"]) {
    const std::string to = e["id"].get<std::string>();
    std::set<std::string> code;
    for (const nlohmann::json& u : e.value("code_uses", nlohmann::json::array())) {
      const std::string from = u.get<std::string>();
      if (!ids.count(from) || !code.insert(from).second) continue;
      dot << "  \"" << from << "\" -> \"" << to
          << "\" [penwidth=2, tooltip=\"declared in the code\"];\n";
    }
    for (const nlohmann::json& u : e["uses"]) {
      if (code.count(u.get<std::string>())) continue;
      dot << "  \"" << u.get<std::string>() << "\" -> \"" << to << "\" [color=\"#9e9e9e\"];\n";
    }
  }
  dot << "  subgraph cluster_legend {\n    label=\"status\";\n";
  for (const std::string& s : status_order()) {
    dot << "    \"legend: " << s << "\" [label=\"" << s << "\", fillcolor=\"" << color_of(s)
        << "\"];\n";
  }
  dot << "  }\n}\n";
  return dot.str();
}

std::string errata_markdown(const nlohmann::json& errata) {
  std::ostringstream md;
  md << "# ovmcert errata and remarks, keyed by the paper's labels\n\nGenerated from the "
        "findings of the certificates; each names the part that found it. `errata.tex` holds "
        "the same as LaTeX marginal notes.\n\n";
  for (const char* kind : {"erratum", "remark"}) {
    md << (std::string(kind) == "erratum" ? "## Errata\n\n" : "## Remarks (sharpness, notes)\n\n");
    bool any = false;
    for (const nlohmann::json& e : errata) {
      if (e["kind"] != kind) continue;
      any = true;
      md << "- **`" << e["label"].get<std::string>() << "`** (" << e["proof"].get<std::string>()
         << "): " << e["text"].get<std::string>() << "\n";
    }
    md << (any ? "\n" : "None.\n\n");
  }
  return md.str();
}

std::string errata_tex(const nlohmann::json& errata) {
  std::ostringstream tex;
  tex << "% ovmcert errata keyed by the paper's labels; generated, do not edit.\n"
         "% \\input this file after \\begin{document}. Each \\ovmErratum{label}{text} (and\n"
         "% \\ovmRemark) stores its text; \\ovmErrataAt{label} puts the notes of one label in\n"
         "% the margin (place it beside that \\label), and \\ovmErrataList lists them all.\n"
         "% Define \\ovmErrataNote{text} before \\input to restyle the margin notes.\n"
         "\\makeatletter\n"
         "\\providecommand{\\ovmErrataNote}[1]{\\marginpar{\\tiny\\raggedright #1}}\n"
         "\\providecommand*{\\ovmErrata@all}{}\n"
         "\\providecommand{\\ovm@store}[3]{%\n"
         "  \\expandafter\\ifx\\csname ovmErrata@#2\\endcsname\\relax\n"
         "    \\expandafter\\gdef\\csname ovmErrata@#2\\endcsname{\\textbf{#1 (ovmcert):} #3}%\n"
         "  \\else\n"
         "    \\expandafter\\g@addto@macro\\csname ovmErrata@#2\\endcsname{\\par\\textbf{#1 "
         "(ovmcert):} #3}%\n"
         "  \\fi\n"
         "  \\g@addto@macro\\ovmErrata@all{\\item[\\texttt{\\detokenize{#2}} (\\ref{#2})] "
         "\\textbf{#1:} #3}}\n"
         "\\providecommand{\\ovmErratum}[2]{\\ovm@store{Erratum}{#1}{#2}}\n"
         "\\providecommand{\\ovmRemark}[2]{\\ovm@store{Remark}{#1}{#2}}\n"
         "\\providecommand{\\ovmErrataAt}[1]{\\expandafter\\ifx\\csname ovmErrata@#1\\endcsname"
         "\\relax\\else\\ovmErrataNote{\\csname ovmErrata@#1\\endcsname}\\fi}\n"
         "\\providecommand{\\ovmErrataList}{\\ifx\\ovmErrata@all\\@empty No errata.\\else"
         "\\begin{description}\\ovmErrata@all\\end{description}\\fi}\n"
         "\\makeatother\n";
  for (const nlohmann::json& e : errata) {
    const std::string label = e["label"].get<std::string>();
    if (label == "general") continue;  // no label to attach a note to; see errata.md
    tex << (e["kind"] == "erratum" ? "\\ovmErratum{" : "\\ovmRemark{") << label << "}{"
        << latex_escape("(" + e["proof"].get<std::string>() + ") " + e["text"].get<std::string>())
        << "}\n";
  }
  return tex.str();
}

void write_blueprint(const Certificate& report, const std::filesystem::path& dir) {
  const nlohmann::json& bp = report.extra.at("blueprint");
  write_file_atomic(dir / "blueprint.dot", blueprint_dot(bp));
  std::string figure;
  if (!find_on_path("dot").empty()) {
    const FigureOutcome fig = run_figure_program(
        dir, "dot", {"-Tsvg", "-o", "blueprint.svg", "blueprint.dot"}, "blueprint.svg");
    figure = fig.drawn ? "![dependency graph](blueprint.svg)\n" : fig.note + "\n";
  } else {
    figure =
        "Graphviz `dot` was not found on PATH, so no picture was drawn: run `dot -Tsvg -o "
        "blueprint.svg blueprint.dot` in this folder, or read the source below.\n";
  }
  figure += "\n```dot\n" + blueprint_dot(bp) + "```\n";
  write_file_atomic(dir / "blueprint.md", blueprint_markdown(bp, figure));
  write_file_atomic(dir / "errata.md", errata_markdown(report.extra.at("errata")));
  write_file_atomic(dir / "errata.tex", errata_tex(report.extra.at("errata")));
}

}  // namespace ovm
