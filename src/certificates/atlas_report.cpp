// The atlas as a certificate: atlas.json (the tree with every node's bounds and verdicts),
// atlas.md (per claim the verdict over the box and the fraction of the volume proved, the
// constants' ranges and their overestimation) and the figures.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "ovm/certificates/atlas.hpp"
#include "ovm/io/figure.hpp"

namespace ovm::atlas {

namespace {

Interval interval_of(const nlohmann::json& j) {
  auto d = [](const nlohmann::json& h) {
    return std::strtod(h.get<std::string>().c_str(), nullptr);
  };
  return Interval(d(j.at("lo_hex")), d(j.at("hi_hex")));
}

// Breadth-first order: by depth, then by path.
bool bfs_less(const std::string& a, const std::string& b) {
  return a.size() != b.size() ? a.size() < b.size() : a < b;
}

// The enclosure of constant `name` on leaf `path`: from the nearest evaluated node (the leaf
// or an ancestor) that has it.
std::optional<Interval> constant_at(const nlohmann::json& nodes, std::string path,
                                    const std::string& name) {
  for (;;) {
    const nlohmann::json& r = nodes[path]["result"];
    if (!r.is_null()) {
      for (const auto& [part, pr] : r["parts"].items()) {
        if (pr["constants"].contains(name)) return interval_of(pr["constants"][name]);
      }
    }
    if (path.empty()) return std::nullopt;
    path.pop_back();
  }
}

std::string code_of(const std::string& verdict) {
  return verdict == "proved" ? "0" : verdict == "refuted" ? "2" : "1";
}

}  // namespace

std::pair<std::string, std::string> claim_at(const nlohmann::json& nodes, const std::string& leaf,
                                             const std::string& part, const std::string& id) {
  for (std::string p = leaf;; p.pop_back()) {
    const nlohmann::json& r = nodes[p]["result"];
    if (!r.is_null() && r["parts"].contains(part)) {
      std::string v = "inconclusive";
      for (const auto& c : r["parts"][part]["claims"]) {
        if (c["id"] == id) v = c["verdict"].get<std::string>();
      }
      if (p == leaf || v == "proved") return {v, p};
      return {"inconclusive", p};  // a pending leaf under an undecided ancestor
    }
    if (p.empty()) return {"inconclusive", ""};
  }
}

double relative_volume(const Box& root, const Box& b) {
  double v = 1;
  for (int k = 0; k < 6; ++k) {
    if (!root[k].is_point()) v *= (b[k].hi() - b[k].lo()) / (root[k].hi() - root[k].lo());
  }
  return v;
}

Certificate atlas_certificate(const Atlas& a) {
  Certificate c;
  c.proof = "atlas";
  c.scenario = a.scenario;
  // The tree, breadth first.
  std::vector<std::string> paths;
  for (const auto& [p, n] : a.nodes) paths.push_back(p);
  std::sort(paths.begin(), paths.end(), bfs_less);
  nlohmann::json by_path = nlohmann::json::object();
  nlohmann::json nodes = nlohmann::json::array();
  std::vector<std::string> leaves;
  for (const std::string& p : paths) {
    const Node& n = a.nodes.at(p);
    nlohmann::json j = {{"path", p}, {"box", box_json(n.box)}};
    j["split"] = n.split_param < 0 ? nlohmann::json()
                                   : nlohmann::json{{"param", param_names()[n.split_param]},
                                                    {"at", hex(n.split_at)}};
    j["fate"] = fate(a, p);
    j["result"] = n.result ? *n.result : nlohmann::json();
    if (n.split_param < 0) leaves.push_back(p);
    by_path[p] = j;
    nodes.push_back(j);
  }
  const auto keys = atlas_claim_keys(by_path);
  // Per claim over the leaves.
  std::ostringstream md;
  md << "## The atlas\n\n"
     << leaves.size() << " pieces (leaves of a binary-split tree of the box, " << a.nodes.size()
     << " nodes, maximum depth " << a.options.max_depth << "), " << fmt_seconds(a.seconds) << " s"
     << (a.stopped ? "; **stopped before the end** (time limit or signal): pending pieces are "
                     "inconclusive, run again with the same checkpoint to continue"
                   : "")
     << ".\n\n"
     << (a.options.reduce_d
             ? "The pieces cover the image of the scenario's box under the scaling x = d xi, "
               "t = d tau, (alpha, beta, d, x0) -> (alpha d, beta/d, 1, x0/d) (`--reduce-d`), "
               "which maps every claim below to the same claim of the image; the constants "
               "below are those of the image (x-like constants scale by 1/d, varpi_dagger, "
               "ybar, h0, digamma and the P:longcollision factor are invariant).\n\n"
             : "")
     << "A claim is proved on the box only when every piece proved it (on itself or on an "
        "ancestor piece, which contains it).\n\n"
     << "| claim | part | over the box | volume proved | pieces proved / refuted / open | "
        "largest piece proving it |\n"
     << "|---|---|---|---|---|---|\n";
  for (const auto& [part, id] : keys) {
    double vol = 0;
    long np = 0, nr = 0, no = 0;
    std::optional<std::string> refuted_at, open_at;
    std::optional<Interval> margin;
    for (const std::string& leaf : leaves) {
      const auto [v, at] = claim_at(by_path, leaf, part, id);
      const Box& b = a.nodes.at(leaf).box;
      if (v == "proved") {
        ++np;
        vol += relative_volume(a.root, b);
      } else if (v == "refuted") {
        ++nr;
        if (!refuted_at) refuted_at = leaf;
      } else {
        ++no;
        if (!open_at) open_at = leaf;
      }
      for (const auto& cl : by_path[at]["result"]["parts"][part]["claims"]) {
        if (cl["id"] == id && !cl["margin"].is_null()) {
          const Interval m = interval_of(cl["margin"]);
          margin = margin ? Interval::hull(*margin, m) : m;
        }
      }
    }
    // The largest node (relative volume) on which the claim was proved without splitting.
    double largest = 0;
    for (const auto& n : nodes) {
      const nlohmann::json& r = n["result"];
      if (r.is_null() || !r["parts"].contains(part)) continue;
      for (const auto& x : r["parts"][part]["claims"]) {
        if (x["id"] == id && x["verdict"] == "proved") {
          largest = std::max(largest, relative_volume(a.root, box_from_json(n["box"])));
        }
      }
    }
    Claim cl;
    cl.id = id;
    cl.statement = "holds for every parameter of the box (" + std::to_string(leaves.size()) +
                   " pieces; proved on " + std::to_string(np) + ", fraction " + fmt_short(vol) +
                   " of the volume)";
    cl.method = "the " + part +
                " certificate's prover on every piece of a binary-split tree of the box "
                "(certify-atlas); a claim proved on a piece holds on its sub-pieces";
    cl.verdict = nr > 0 ? Verdict::refuted : no > 0 ? Verdict::inconclusive : Verdict::proved;
    cl.margin = margin;
    cl.details = {{"part", part},        {"fraction_proved", vol},
                  {"pieces_proved", np}, {"pieces_refuted", nr},
                  {"pieces_open", no},   {"largest_piece_proving", largest}};
    if (refuted_at) {
      nlohmann::json w;
      for (const auto& x : by_path[*refuted_at]["result"]["parts"][part]["claims"]) {
        if (x["id"] == id) w = x.value("witness", nlohmann::json());
      }
      cl.witness = {{"piece", *refuted_at}, {"box", by_path[*refuted_at]["box"]}, {"witness", w}};
    } else if (open_at) {
      cl.witness = {{"undecided_piece", *open_at}, {"box", by_path[*open_at]["box"]}};
    }
    md << "| " << id << " | " << part << " | **" << to_string(cl.verdict) << "** | "
       << fmt_short(vol) << " | " << np << " / " << nr << " / " << no << " | " << fmt_short(largest)
       << " |\n";
    c.claims.push_back(cl);
  }
  // Constants: the hull over the leaves, against the root's enclosure and the sampled hull.
  std::vector<std::string> names;
  for (const std::string& part : part_names()) {
    for (const auto& n : nodes) {
      const nlohmann::json& r = n["result"];
      if (r.is_null() || !r["parts"].contains(part)) continue;
      for (const auto& [name, v] : r["parts"][part]["constants"].items()) {
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
      }
    }
  }
  md << "\n## Ranges of the constants over the box, and their overestimation\n\n"
     << "*hull over pieces*: the hull of every piece's enclosure (valid for every parameter of "
        "the box); *whole box*: the enclosure from one evaluation on the whole box; *sampled*: "
        "the hull of the enclosures at "
     << a.samples.size()
     << " sampled parameter points (the centre and a Halton sequence), an inner estimate of "
        "the true range. The ratios are widths relative to the sampled hull.\n\n"
     << "| constant | hull over pieces | whole box | sampled | pieces / sampled | whole / "
        "sampled |\n|---|---|---|---|---|---|\n";
  nlohmann::json over = nlohmann::json::object();
  for (const std::string& name : names) {
    std::optional<Interval> hull;
    std::size_t known = 0;
    for (const std::string& leaf : leaves) {
      const auto v = constant_at(by_path, leaf, name);
      if (v) hull = hull ? Interval::hull(*hull, *v) : *v;
      known += v ? 1 : 0;
    }
    // A range over the box only when every piece has an enclosure.
    const bool complete = known == leaves.size();
    const std::optional<Interval> whole = constant_at(by_path, "", name);
    std::optional<Interval> sampled;
    for (const auto& smp : a.samples) {
      if (smp.is_null()) continue;
      for (const auto& [part, pr] : smp["result"]["parts"].items()) {
        if (!pr["constants"].contains(name)) continue;
        const Interval v = interval_of(pr["constants"][name]);
        sampled = sampled ? Interval::hull(*sampled, v) : v;
      }
    }
    if (!hull) continue;
    if (complete) {
      c.constants.push_back({name, *hull, "range over the box: hull of the pieces' enclosures"});
    }
    auto ratio = [&](const std::optional<Interval>& x) {
      if (!x || !sampled || !(sampled->width() > 0)) return std::string("-");
      return fmt_short(x->width() / sampled->width());
    };
    md << "| " << name << " | " << fmt_interval(*hull)
       << (complete ? std::string()
                    : " (on " + std::to_string(known) + " of " + std::to_string(leaves.size()) +
                          " pieces only: not a range over the box)")
       << " | " << (whole ? fmt_interval(*whole) : "-") << " | "
       << (sampled ? fmt_interval(*sampled) : "-") << " | " << ratio(hull) << " | " << ratio(whole)
       << " |\n";
    over[name] = {{"hull_over_pieces", interval_json(*hull)},
                  {"pieces_with_enclosure", known},
                  {"whole_box", whole ? interval_json(*whole) : nlohmann::json()},
                  {"sampled", sampled ? interval_json(*sampled) : nlohmann::json()}};
  }
  // Undecided pieces, with their bounds.
  std::ostringstream open;
  int shown = 0;
  for (const std::string& leaf : leaves) {
    const std::string f = by_path[leaf]["fate"].get<std::string>();
    if (f == "proved" || shown >= 20) continue;
    ++shown;
    open << "| `" << (leaf.empty() ? "(root)" : leaf) << "` | " << f << " |";
    for (int k = 0; k < 6; ++k) {
      if (!a.root[k].is_point()) open << " " << fmt_interval(a.nodes.at(leaf).box[k]) << " |";
    }
    open << "\n";
  }
  if (shown > 0) {
    md << "\n## Pieces not proved (first " << shown << ")\n\n| piece | fate |";
    for (int k = 0; k < 6; ++k) {
      if (!a.root[k].is_point()) md << " " << param_names()[k] << " |";
    }
    md << "\n|---|---|";
    for (int k = 0; k < 6; ++k) {
      if (!a.root[k].is_point()) md << "---|";
    }
    md << "\n" << open.str();
  }
  md << "\n";
  c.markdown_extra = md.str();
  c.extra["atlas"] = {{"schema", "ovmcert/atlas/1"},
                      {"params", param_names()},
                      {"parts", part_names()},
                      {"root", box_json(a.root)},
                      {"options", a.options.to_json()},
                      {"stopped", a.stopped},
                      {"nodes", nodes},
                      {"samples", a.samples},
                      {"overestimation", over}};
  return c;
}

void write_atlas(const Certificate& c, const std::filesystem::path& dir) {
  Certificate out = c;
  const nlohmann::json& at = c.extra.at("atlas");
  const Box root = box_from_json(at["root"]);
  std::vector<int> sides;
  for (int k = 0; k < 6; ++k) {
    if (!root[k].is_point()) sides.push_back(k);
  }
  std::ostringstream md;
  md << "## Figures\n\n";
  // Maps over each pair of consecutive box sides (alpha-beta, d-v0, x0-y0 for the full box).
  for (std::size_t q = 0; q + 1 < sides.size() || (q == 0 && sides.size() == 1); q += 2) {
    const int kx = sides[q], ky = q + 1 < sides.size() ? sides[q + 1] : -1;
    const std::string nx = param_names()[kx], ny = ky >= 0 ? param_names()[ky] : "piece";
    const std::string stem = "atlas-" + nx + "-" + ny;
    std::ostringstream d;
    d.precision(17);
    d << "# " << nx << "_lo " << nx << "_hi " << ny << "_lo " << ny
      << "_hi verdict(0 proved, 1 open, 2 refuted) margin_digammaclaim_lo\n";
    std::vector<std::pair<std::string, std::string>> rows;
    for (const auto& n : at["nodes"]) {
      if (!n["split"].is_null()) continue;
      const Box b = box_from_json(n["box"]);
      const std::string f = n["fate"].get<std::string>();
      double margin = NAN;
      const nlohmann::json& r = n["result"];
      if (!r.is_null() && r["parts"].contains("region")) {
        for (const auto& cl : r["parts"]["region"]["claims"]) {
          if (!cl["margin"].is_null()) margin = cl["margin"]["lo"].get<double>();
        }
      }
      std::ostringstream row;
      row.precision(17);
      row << b[kx].lo() << " " << b[kx].hi() << " " << (ky >= 0 ? b[ky].lo() : 0.0) << " "
          << (ky >= 0 ? b[ky].hi() : 1.0) << " " << code_of(f) << " ";
      if (std::isnan(margin)) {
        row << "NaN";
      } else {
        row << margin;
      }
      rows.push_back({code_of(f), row.str()});
    }
    // Refuted and open pieces drawn last, over the proved ones they share a projection with.
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& r : rows) d << r.second << "\n";
    write_file_atomic(dir / (stem + ".dat"), d.str());
    std::ostringstream gp;
    gp << "set terminal pngcairo size 1300,560 noenhanced\n"
       << "set output '" << stem << ".png'\n"
       << "set multiplot layout 1,2\n"
       << "set xlabel '" << nx << "'\nset ylabel '" << ny << "'\n"
       << "set xrange [" << root[kx].lo() << ":" << root[kx].hi() << "]\n";
    if (ky >= 0) gp << "set yrange [" << root[ky].lo() << ":" << root[ky].hi() << "]\n";
    gp << "set style fill solid 1.0 border lc rgb 'black'\n"
       << "set title 'Verdict per piece (green: every claim proved, grey: open, red: "
          "refuted)'\n"
       << "set palette defined (0 'forest-green', 1 'grey70', 2 'red')\nset cbrange [0:2]\n"
       << "unset colorbox\n"
       << "plot '" << stem
       << ".dat' u (($1+$2)/2):(($3+$4)/2):(($2-$1)/2):(($4-$3)/2):5 w boxxyerror lc palette "
          "notitle\n"
       << "set title 'Margin of E:digammaclaim per piece (-sup digamma, lower end)'\n"
       << "set palette rgbformulae 33,13,10\nset cbrange [*:*]\nset colorbox\n"
       << "plot '" << stem
       << ".dat' u (($1+$2)/2):(($3+$4)/2):(($2-$1)/2):(($4-$3)/2):6 w boxxyerror lc palette "
          "notitle\n"
       << "unset multiplot\n";
    write_file_atomic(dir / (stem + ".gp"), gp.str());
    const FigureOutcome fig = run_gnuplot(dir, stem + ".gp", stem + ".png");
    md << "### " << nx << " and " << ny << "\n\n";
    if (fig.drawn) {
      md << "![verdicts and margins over " << nx << ", " << ny << "](" << stem << ".png)\n\n";
    } else {
      md << fig.note << "\n\n";
    }
    md << "Data: `" << stem << ".dat` (projections of the pieces onto these two parameters); "
       << "script: `" << stem << ".gp`.\n\n";
  }
  if (sides.empty()) md << "The scenario is a point: one piece, no map.\n\n";
  out.markdown_extra += md.str();
  write_certificate(out, dir);
}

}  // namespace ovm::atlas
