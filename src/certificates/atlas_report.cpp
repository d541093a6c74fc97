// The atlas as a certificate: atlas.json (the tree with every node's bounds and verdicts),
// atlas.md (per claim the verdict over the box and the fraction of the volume proved, the
// constants' ranges and their overestimation) and the figures.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "ovm/certificates/atlas.hpp"
#include "ovm/certificates/atlas_claims.hpp"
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

// The enclosure of constant `name` on leaf `path`: from the record of a part on the nearest
// node (the leaf or an ancestor) that evaluated that part, the record the leaf's verdicts rest
// on and check-atlas re-verifies (the parts in their fixed order; no other record counts).
std::optional<Interval> constant_at(const nlohmann::json& nodes, const std::string& leaf,
                                    const std::string& name) {
  std::vector<std::string> parts = part_names();
  parts.push_back(factor_part());
  for (const std::string& part : parts) {
    for (std::string path = leaf;; path.pop_back()) {
      const nlohmann::json& r = nodes[path]["result"];
      if (!r.is_null() && r["parts"].contains(part)) {
        const nlohmann::json& k = r["parts"][part]["constants"];
        if (k.contains(name)) return interval_of(k[name]);
        break;
      }
      if (path.empty()) break;
    }
  }
  return std::nullopt;
}

// The P:longcollision factor on leaf `path`: the intersection of the enclosures of the leaf
// and of its ancestors (factor_part(): each node encloses it on its own box, which contains
// the leaf's).
std::optional<Interval> factor_at(const nlohmann::json& nodes, std::string path) {
  std::optional<Interval> out;
  for (;;) {
    const nlohmann::json& r = nodes[path]["result"];
    if (!r.is_null() && r["parts"].contains(factor_part())) {
      const nlohmann::json& k = r["parts"][factor_part()]["constants"];
      if (k.contains("longcollision_factor")) {
        const Interval v = interval_of(k["longcollision_factor"]);
        out = out ? intersect(*out, v) : v;
      }
    }
    if (path.empty()) return out;
    path.pop_back();
  }
}

std::string code_of(const std::string& verdict) {
  return verdict == "proved" ? "0" : verdict == "refuted" ? "2" : "1";
}

// The tree as atlas.json records it: every node breadth first, by path, and the leaves.
struct Tree {
  nlohmann::json by_path = nlohmann::json::object();
  nlohmann::json nodes = nlohmann::json::array();
  std::vector<std::string> leaves;
};

nlohmann::json node_json(const Atlas& a, const std::string& p) {
  const Node& n = a.nodes.at(p);
  nlohmann::json j = {{"path", p}, {"box", box_json(n.box)}};
  j["split"] = n.split_param < 0 ? nlohmann::json()
                                 : nlohmann::json{{"param", param_names()[n.split_param]},
                                                  {"at", hex(n.split_at)}};
  j["fate"] = fate(a, p);
  j["result"] = n.result ? *n.result : nlohmann::json();
  return j;
}

Tree tree_of(const Atlas& a) {
  std::vector<std::string> paths;
  for (const auto& [p, n] : a.nodes) paths.push_back(p);
  std::sort(paths.begin(), paths.end(), bfs_less);
  Tree t;
  for (const std::string& p : paths) {
    const nlohmann::json j = node_json(a, p);
    if (a.nodes.at(p).split_param < 0) t.leaves.push_back(p);
    t.by_path[p] = j;
    t.nodes.push_back(j);
  }
  return t;
}

// The claims node `path` recorded for `part` (empty when it has none).
const nlohmann::json& part_claims_at(const Tree& t, const std::string& path,
                                     const std::string& part) {
  static const nlohmann::json none = nlohmann::json::array();
  const nlohmann::json& r = t.by_path.at(path).at("result");
  if (r.is_null() || !r.at("parts").contains(part)) return none;
  return r["parts"][part].at("claims");
}

std::string intro_md(const Atlas& a, std::size_t leaves) {
  std::ostringstream md;
  md << "## The atlas\n\n"
     << leaves << " pieces (leaves of a binary-split tree of the box, " << a.nodes.size()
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
  return md.str();
}

// One claim over the leaves: the pieces proving, refuting and leaving it open, the volume
// proved, the first refuting and open pieces, and the hull of the margins.
struct Tally {
  double volume = 0;
  long proved = 0, refuted = 0, open = 0;
  std::optional<std::string> refuted_at, open_at;
  std::optional<Interval> margin;
};

Tally tally(const Atlas& a, const Tree& t, const std::string& part, const std::string& id) {
  Tally y;
  for (const std::string& leaf : t.leaves) {
    const auto [v, at] = claim_at(t.by_path, leaf, part, id);
    if (v == "proved") {
      ++y.proved;
      y.volume += relative_volume(a.root, a.nodes.at(leaf).box);
    } else if (v == "refuted") {
      ++y.refuted;
      if (!y.refuted_at) y.refuted_at = leaf;
    } else {
      ++y.open;
      if (!y.open_at) y.open_at = leaf;
    }
    for (const auto& cl : part_claims_at(t, at, part)) {
      if (cl["id"] == id && !cl["margin"].is_null()) {
        const Interval m = interval_of(cl["margin"]);
        y.margin = y.margin ? Interval::hull(*y.margin, m) : m;
      }
    }
  }
  return y;
}

// The largest node (relative volume) on which the claim was proved without splitting.
double largest_proving(const Atlas& a, const Tree& t, const std::string& part,
                       const std::string& id) {
  double largest = 0;
  for (const auto& n : t.nodes) {
    for (const auto& x : part_claims_at(t, n["path"].get<std::string>(), part)) {
      if (x["id"] == id && x["verdict"] == "proved") {
        largest = std::max(largest, relative_volume(a.root, box_from_json(n["box"])));
      }
    }
  }
  return largest;
}

// The first refuting piece with its witness, or else the first undecided piece.
nlohmann::json box_witness(const Tree& t, const Tally& y, const std::string& part,
                           const std::string& id) {
  if (y.refuted_at) {
    nlohmann::json w;
    for (const auto& x : part_claims_at(t, *y.refuted_at, part)) {
      if (x["id"] == id) w = x.value("witness", nlohmann::json());
    }
    return {{"piece", *y.refuted_at}, {"box", t.by_path[*y.refuted_at]["box"]}, {"witness", w}};
  }
  if (y.open_at) return {{"undecided_piece", *y.open_at}, {"box", t.by_path[*y.open_at]["box"]}};
  return nlohmann::json();
}

// Claim `id` of `part` over the box: proved only when every piece proved it (and, applied
// afterwards, every claim it uses is proved on the box: atlas_claims.hpp).
Claim box_claim(const Atlas& a, const Tree& t, const std::string& part, const std::string& id) {
  const Tally y = tally(a, t, part, id);
  const double largest = largest_proving(a, t, part, id);
  Claim cl;
  cl.id = id;
  cl.statement = "holds for every parameter of the box (" + std::to_string(t.leaves.size()) +
                 " pieces; proved on " + std::to_string(y.proved) + ", fraction " +
                 fmt_short(y.volume) + " of the volume)";
  cl.method = "the " + part +
              " certificate's prover on every piece of a binary-split tree of the box "
              "(certify-atlas); a claim proved on a piece holds on its sub-pieces";
  cl.verdict = y.refuted > 0 ? Verdict::refuted
               : y.open > 0  ? Verdict::inconclusive
                             : Verdict::proved;
  cl.margin = y.margin;
  cl.details = {{"part", part},
                {"fraction_proved", y.volume},
                {"pieces_proved", y.proved},
                {"pieces_refuted", y.refuted},
                {"pieces_open", y.open},
                {"largest_piece_proving", largest}};
  cl.witness = box_witness(t, y, part, id);
  return cl;
}

std::string claim_row_md(const Claim& cl) {
  const nlohmann::json& d = cl.details;
  std::ostringstream md;
  md << "| " << cl.id << " | " << d["part"].get<std::string>() << " | **" << to_string(cl.verdict)
     << "** | " << fmt_short(d["fraction_proved"].get<double>()) << " | "
     << d["pieces_proved"].get<long>() << " / " << d["pieces_refuted"].get<long>() << " / "
     << d["pieces_open"].get<long>() << " | " << fmt_short(d["largest_piece_proving"].get<double>())
     << " |\n";
  return md.str();
}

// Every constant some node recorded, part by part in the order found.
std::vector<std::string> constant_names(const Tree& t) {
  std::vector<std::string> names;
  std::vector<std::string> parts = part_names();
  parts.push_back(factor_part());
  for (const std::string& part : parts) {
    for (const auto& n : t.nodes) {
      const nlohmann::json& r = n["result"];
      if (r.is_null() || !r["parts"].contains(part)) continue;
      for (const auto& [name, v] : r["parts"][part]["constants"].items()) {
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
      }
    }
  }
  return names;
}

std::string constants_intro_md(std::size_t samples) {
  std::ostringstream md;
  md << "\n## Ranges of the constants over the box, and their overestimation\n\n"
     << "*hull over pieces*: the hull of every piece's enclosure (valid for every parameter of "
        "the box); *whole box*: the enclosure from one evaluation on the whole box; *sampled*: "
        "the hull of the enclosures at "
     << samples
     << " sampled parameter points (the centre and a Halton sequence), an inner estimate of "
        "the true range. The ratios are widths relative to the sampled hull.\n\n"
     << "| constant | hull over pieces | whole box | sampled | pieces / sampled | whole / "
        "sampled |\n|---|---|---|---|---|---|\n";
  return md.str();
}

// A constant over the box: the hull over the pieces (a range only when every piece has an
// enclosure), the root's enclosure and the hull at the sampled points.
struct Range {
  std::optional<Interval> hull, whole, sampled;
  std::size_t known = 0;
};

std::optional<Interval> sampled_hull(const Atlas& a, const std::string& name) {
  std::optional<Interval> sampled;
  for (const auto& smp : a.samples) {
    if (smp.is_null()) continue;
    for (const auto& [part, pr] : smp["result"]["parts"].items()) {
      if (!pr["constants"].contains(name)) continue;
      const Interval v = interval_of(pr["constants"][name]);
      sampled = sampled ? Interval::hull(*sampled, v) : v;
    }
  }
  return sampled;
}

// The hull of the leaves' enclosures of `name` (each leaf's own or its nearest ancestor's),
// and on how many leaves it is known.
Range leaf_hull(const Tree& t, const std::string& name) {
  Range g;
  for (const std::string& leaf : t.leaves) {
    const auto v = name == "longcollision_factor" ? factor_at(t.by_path, leaf)
                                                  : constant_at(t.by_path, leaf, name);
    if (v) g.hull = g.hull ? Interval::hull(*g.hull, *v) : *v;
    g.known += v ? 1 : 0;
  }
  return g;
}

// The constants whose range over the box the atlas states: those known on every leaf.
std::vector<Constant> whole_box_constants(const Tree& t) {
  std::vector<Constant> out;
  for (const std::string& name : constant_names(t)) {
    const Range g = leaf_hull(t, name);
    if (g.hull && g.known == t.leaves.size()) {
      out.push_back({name, *g.hull, "range over the box: hull of the pieces' enclosures"});
    }
  }
  return out;
}

Range constant_range(const Atlas& a, const Tree& t, const std::string& name) {
  Range g = leaf_hull(t, name);
  g.whole = constant_at(t.by_path, "", name);
  g.sampled = sampled_hull(a, name);
  return g;
}

std::string constant_row_md(const std::string& name, const Range& g, std::size_t leaves) {
  auto ratio = [&](const std::optional<Interval>& x) {
    if (!x || !g.sampled || !(g.sampled->width() > 0)) return std::string("-");
    return fmt_short(x->width() / g.sampled->width());
  };
  std::ostringstream md;
  md << "| " << name << " | " << fmt_interval(*g.hull)
     << (g.known == leaves ? std::string()
                           : " (on " + std::to_string(g.known) + " of " + std::to_string(leaves) +
                                 " pieces only: not a range over the box)")
     << " | " << (g.whole ? fmt_interval(*g.whole) : "-") << " | "
     << (g.sampled ? fmt_interval(*g.sampled) : "-") << " | " << ratio(g.hull) << " | "
     << ratio(g.whole) << " |\n";
  return md.str();
}

nlohmann::json range_json(const Range& g) {
  return {{"hull_over_pieces", interval_json(*g.hull)},
          {"pieces_with_enclosure", g.known},
          {"whole_box", g.whole ? interval_json(*g.whole) : nlohmann::json()},
          {"sampled", g.sampled ? interval_json(*g.sampled) : nlohmann::json()}};
}

// The constants' section: each constant with a range over the box into c.constants, every
// constant some piece has into the table and `over` (atlas.json's "overestimation").
std::string add_constant_ranges(const Atlas& a, const Tree& t, Certificate& c,
                                nlohmann::json& over) {
  std::string md = constants_intro_md(a.samples.size());
  const std::vector<Constant> whole = whole_box_constants(t);
  c.constants.insert(c.constants.end(), whole.begin(), whole.end());
  for (const std::string& name : constant_names(t)) {
    const Range g = constant_range(a, t, name);
    if (!g.hull) continue;
    md += constant_row_md(name, g, t.leaves.size());
    over[name] = range_json(g);
  }
  return md;
}

// Undecided pieces (the first 20), with their bounds on the sides that are boxes.
std::string open_pieces_md(const Atlas& a, const Tree& t) {
  std::ostringstream open;
  int shown = 0;
  for (const std::string& leaf : t.leaves) {
    const std::string f = t.by_path[leaf]["fate"].get<std::string>();
    if (f == "proved" || shown >= 20) continue;
    ++shown;
    open << "| `" << (leaf.empty() ? "(root)" : leaf) << "` | " << f << " |";
    for (int k = 0; k < 6; ++k) {
      if (!a.root[k].is_point()) open << " " << fmt_interval(a.nodes.at(leaf).box[k]) << " |";
    }
    open << "\n";
  }
  if (shown == 0) return "";
  std::ostringstream md;
  md << "\n## Pieces not proved (first " << shown << ")\n\n| piece | fate |";
  for (int k = 0; k < 6; ++k) {
    if (!a.root[k].is_point()) md << " " << param_names()[k] << " |";
  }
  md << "\n|---|---|";
  for (int k = 0; k < 6; ++k) {
    if (!a.root[k].is_point()) md << "---|";
  }
  md << "\n" << open.str();
  return md.str();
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
  const Tree t = tree_of(a);
  std::string md = intro_md(a, t.leaves.size());
  const std::vector<BoxClaimDecl> decls = atlas_claim_decls(t.by_path);
  for (const BoxClaimDecl& d : decls) c.claims.push_back(box_claim(a, t, d.part, d.decl.id));
  apply_box_uses(c.claims, decls);
  for (const Claim& cl : c.claims) md += claim_row_md(cl);
  nlohmann::json over = nlohmann::json::object();
  md += add_constant_ranges(a, t, c, over);
  md += open_pieces_md(a, t) + "\n";
  c.markdown_extra = md;
  c.extra["atlas"] = {{"schema", "ovmcert/atlas/1"},
                      {"params", param_names()},
                      {"parts", part_names()},
                      {"root", box_json(a.root)},
                      {"options", a.options.to_json()},
                      {"stopped", a.stopped},
                      {"nodes", t.nodes},
                      {"samples", a.samples},
                      {"overestimation", over}};
  return c;
}

namespace {

// The sides of the root that are boxes, and the pairs of them drawn as maps: consecutive
// sides (alpha-beta, d-v0, x0-y0 for the full box), a lone side against the piece index.
std::vector<std::pair<int, int>> map_sides(const Box& root) {
  std::vector<int> sides;
  for (int k = 0; k < 6; ++k) {
    if (!root[k].is_point()) sides.push_back(k);
  }
  std::vector<std::pair<int, int>> out;
  for (std::size_t q = 0; q + 1 < sides.size() || (q == 0 && sides.size() == 1); q += 2) {
    out.push_back({sides[q], q + 1 < sides.size() ? sides[q + 1] : -1});
  }
  return out;
}

// The lower end of E:digammaclaim's margin on a leaf (NaN when it has none).
double digamma_margin(const nlohmann::json& n) {
  double margin = NAN;
  const nlohmann::json& r = n["result"];
  if (!r.is_null() && r["parts"].contains("region")) {
    for (const auto& cl : r["parts"]["region"]["claims"]) {
      if (!cl["margin"].is_null()) margin = cl["margin"]["lo"].get<double>();
    }
  }
  return margin;
}

// The map's data: one row per leaf, its projection onto sides kx and ky (ky < 0: [0, 1]),
// its verdict code and margin; refuted and open pieces last, drawn over the proved ones they
// share a projection with.
std::string map_data(const nlohmann::json& at, int kx, int ky, const std::string& nx,
                     const std::string& ny) {
  std::vector<std::pair<std::string, std::string>> rows;
  for (const auto& n : at["nodes"]) {
    if (!n["split"].is_null()) continue;
    const Box b = box_from_json(n["box"]);
    const std::string code = code_of(n["fate"].get<std::string>());
    const double margin = digamma_margin(n);
    std::ostringstream row;
    row.precision(17);
    row << b[kx].lo() << " " << b[kx].hi() << " " << (ky >= 0 ? b[ky].lo() : 0.0) << " "
        << (ky >= 0 ? b[ky].hi() : 1.0) << " " << code << " ";
    if (std::isnan(margin)) {
      row << "NaN";
    } else {
      row << margin;
    }
    rows.push_back({code, row.str()});
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::ostringstream d;
  d << "# " << nx << "_lo " << nx << "_hi " << ny << "_lo " << ny
    << "_hi verdict(0 proved, 1 open, 2 refuted) margin_digammaclaim_lo\n";
  for (const auto& r : rows) d << r.second << "\n";
  return d.str();
}

std::string map_script(const std::string& stem, const Box& root, int kx, int ky,
                       const std::string& nx, const std::string& ny) {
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
  return gp.str();
}

// One map (data, script, figure) in `dir`, and its section of atlas.md.
std::string write_map(const std::filesystem::path& dir, const nlohmann::json& at, const Box& root,
                      int kx, int ky) {
  const std::string nx = param_names()[kx], ny = ky >= 0 ? param_names()[ky] : "piece";
  const std::string stem = "atlas-" + nx + "-" + ny;
  write_file_atomic(dir / (stem + ".dat"), map_data(at, kx, ky, nx, ny));
  write_file_atomic(dir / (stem + ".gp"), map_script(stem, root, kx, ky, nx, ny));
  const FigureOutcome fig = run_gnuplot(dir, stem + ".gp", stem + ".png");
  std::ostringstream md;
  md << "### " << nx << " and " << ny << "\n\n";
  if (fig.drawn) {
    md << "![verdicts and margins over " << nx << ", " << ny << "](" << stem << ".png)\n\n";
  } else {
    md << fig.note << "\n\n";
  }
  md << "Data: `" << stem << ".dat` (projections of the pieces onto these two parameters); "
     << "script: `" << stem << ".gp`.\n\n";
  return md.str();
}

}  // namespace

void write_atlas(const Certificate& c, const std::filesystem::path& dir) {
  Certificate out = c;
  const nlohmann::json& at = c.extra.at("atlas");
  const Box root = box_from_json(at["root"]);
  std::string md = "## Figures\n\n";
  const auto maps = map_sides(root);
  for (const auto& [kx, ky] : maps) md += write_map(dir, at, root, kx, ky);
  if (maps.empty()) md += "The scenario is a point: one piece, no map.\n\n";
  out.markdown_extra += md;
  write_certificate(out, dir);
}

}  // namespace ovm::atlas
