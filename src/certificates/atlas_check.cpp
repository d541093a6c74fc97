#include "ovm/certificates/atlas_check.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "ovm/certificates/atlas.hpp"
#include "ovm/certificates/atlas_claims.hpp"
#include "ovm/provers/prover.hpp"

namespace ovm::atlas {

namespace {

struct Mismatch : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double hex_at(const nlohmann::json& j) {
  if (!j.is_string()) throw Mismatch("expected a hexadecimal double, got " + j.dump());
  char* end = nullptr;
  const std::string s = j.get<std::string>();
  const double x = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') throw Mismatch("not a hexadecimal double: " + s);
  return x;
}

bool same_box(const Box& a, const Box& b) {
  for (int k = 0; k < 6; ++k) {
    if (a[k].lo() != b[k].lo() || a[k].hi() != b[k].hi()) return false;
  }
  return true;
}

// The rebuilt tree: node path -> box, from the root and the split records alone.
struct Rebuilt {
  std::map<std::string, Box> boxes;
  std::vector<std::string> leaves;
};

Rebuilt rebuild(const std::map<std::string, const nlohmann::json*>& recorded, const Box& root) {
  Rebuilt t;
  std::vector<std::pair<std::string, Box>> stack = {{"", root}};
  while (!stack.empty()) {
    auto [path, box] = stack.back();
    stack.pop_back();
    const auto it = recorded.find(path);
    if (it == recorded.end()) {
      throw Mismatch("piece '" + path + "' of the tree is missing (a gap in the cover)");
    }
    const nlohmann::json& n = *it->second;
    if (!same_box(box_from_json(n.at("box")), box)) {
      throw Mismatch("piece '" + path + "' records bounds other than its place in the tree");
    }
    t.boxes[path] = box;
    const nlohmann::json& sp = n.at("split");
    if (sp.is_null()) {
      t.leaves.push_back(path);
      continue;
    }
    int k = -1;
    for (int i = 0; i < 6; ++i) {
      if (param_names()[i] == sp.at("param").get<std::string>()) k = i;
    }
    if (k < 0) throw Mismatch("piece '" + path + "' splits an unknown parameter");
    const double m = hex_at(sp.at("at"));
    if (!(box[k].lo() < m && m < box[k].hi())) {
      throw Mismatch("piece '" + path + "' splits " + param_names()[k] +
                     " at a point not strictly inside its side");
    }
    Box l = box, r = box;
    l[k] = Interval(box[k].lo(), m);
    r[k] = Interval(m, box[k].hi());
    stack.push_back({path + "1", r});
    stack.push_back({path + "0", l});
  }
  if (t.boxes.size() != recorded.size()) {
    throw Mismatch(std::to_string(recorded.size() - t.boxes.size()) +
                   " recorded piece(s) are not in the tree");
  }
  return t;
}

// A result as it reads back from a file (JSON has no infinities: they are written as null).
nlohmann::json comparable(const nlohmann::json& part_result) {
  return nlohmann::json::parse(part_result.dump());
}

Claim verdict_claim(const std::string& id, const std::string& statement, const std::string& why) {
  Claim c;
  c.id = id;
  c.statement = statement;
  c.method = "check-atlas";
  c.verdict = why.empty() ? Verdict::proved : Verdict::refuted;
  if (!why.empty()) c.witness = why;
  return c;
}

constexpr char kDigits[] = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz+/";
constexpr char kLetters[] = "lsxt";

// E:digammaclaim of a piece from its cover, without search: "" when the stored cover bounds
// digamma by the recorded digamma_max on the rebuilt box and the recorded verdict and margin
// follow from that bound; else the first discrepancy.
std::string check_region_cover(const Box& box, const nlohmann::json& recorded) {
  const nlohmann::json& k = recorded.at("constants").at("digamma_max");
  const double lo = hex_at(k.at("lo_hex")), hi = hex_at(k.at("hi_hex"));
  if (!(lo <= hi)) return "the recorded digamma_max is not an interval";
  const Interval value(lo, hi);
  std::string why;
  try {
    why = check_digamma_cover(params_of(box), cover_from_json(recorded.at("cover")), value.hi());
  } catch (const std::invalid_argument& e) {
    why = std::string("a malformed cover: ") + e.what();
  }
  if (!why.empty()) return why;
  // The whole record, claims and constants, must be the one the prover writes for this bound
  // and cover: one E:digammaclaim, proved, with its margin, and nothing else.
  const nlohmann::json expected = proved_region_record(value, recorded.at("cover"));
  if (expected.is_null()) return "a cover is recorded for a bound that does not prove the claim";
  if (comparable(expected) != comparable(recorded)) {
    return "the recorded claims or constants are not those the bound and the cover give";
  }
  return "";
}

}  // namespace

std::string pack_tree(const std::string& letters) {
  std::string out = std::to_string(letters.size()) + ":";
  for (std::size_t i = 0; i < letters.size(); i += 3) {
    int v = 0;
    for (std::size_t j = i; j < i + 3; ++j) {
      const char* at = j < letters.size() ? std::strchr(kLetters, letters[j]) : kLetters;
      if (at == nullptr || *at == '\0') throw std::invalid_argument("not a tree letter");
      v = 4 * v + static_cast<int>(at - kLetters);
    }
    out.push_back(kDigits[v]);
  }
  return out;
}

std::string unpack_tree(const std::string& packed) {
  const std::size_t colon = packed.find(':');
  if (colon == std::string::npos || colon == 0 || colon > 12 ||
      packed.find_first_not_of("0123456789") < colon) {
    throw std::invalid_argument("a packed tree starts with its length and ':'");
  }
  const std::size_t n = std::stoull(packed.substr(0, colon));
  if (packed.size() - colon - 1 != (n + 2) / 3) {
    throw std::invalid_argument("a packed tree's length does not match its letters");
  }
  std::string out;
  for (std::size_t i = colon + 1; i < packed.size(); ++i) {
    const char* at = std::strchr(kDigits, packed[i]);
    if (at == nullptr || *at == '\0') throw std::invalid_argument("not a packed tree character");
    const int v = static_cast<int>(at - kDigits);
    for (int shift = 4; shift >= 0; shift -= 2) out.push_back(kLetters[(v >> shift) & 3]);
  }
  out.resize(n);
  return out;
}

nlohmann::json cover_json(const DigammaCover& c) {
  nlohmann::json t = nlohmann::json::array();
  for (const std::string& s : c.transition) t.push_back(pack_tree(s));
  return {{"left_slopes", pack_tree(c.left_slopes)},
          {"left_values", pack_tree(c.left_values)},
          {"transition", t}};
}

DigammaCover cover_from_json(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("transition") || !j["transition"].is_array()) {
    throw std::invalid_argument("a cover is {left_slopes, left_values, transition}");
  }
  auto text = [](const nlohmann::json& s) {
    if (!s.is_string()) throw std::invalid_argument("a packed tree is a string");
    return unpack_tree(s.get<std::string>());
  };
  DigammaCover c;
  c.left_slopes = text(j.at("left_slopes"));
  c.left_values = text(j.at("left_values"));
  for (const auto& s : j["transition"]) c.transition.push_back(text(s));
  return c;
}

namespace {

// The recorded nodes by path, and the tree rebuilt from the scenario's box; throws Mismatch.
struct Cover {
  std::map<std::string, const nlohmann::json*> recorded;
  Rebuilt tree;
};

Cover read_cover(const nlohmann::json& file, const Scenario& s) {
  Cover v;
  const nlohmann::json& at = file.at("atlas");
  if (at.at("schema") != "ovmcert/atlas/1") throw Mismatch("unknown atlas schema");
  for (const auto& n : at.at("nodes")) {
    const std::string p = n.at("path").get<std::string>();
    if (p.find_first_not_of("01") != std::string::npos) throw Mismatch("bad piece path " + p);
    if (!v.recorded.emplace(p, &n).second) throw Mismatch("piece '" + p + "' recorded twice");
  }
  const Box root = box_from_json(at.at("root"));
  // The root must contain the box of the theorem, read from the scenario here.
  const bool reduced = at.at("options").value("reduce_d", false);
  const Box want = reduced ? reduce_d(box_of(s.enclosure())) : box_of(s.enclosure());
  for (int k = 0; k < 6; ++k) {
    if (!(root[k].lo() <= want[k].lo() && want[k].hi() <= root[k].hi())) {
      throw Mismatch("the atlas's root does not contain the scenario's " + param_names()[k]);
    }
  }
  v.tree = rebuild(v.recorded, root);
  return v;
}

const nlohmann::json& result_of(const Cover& v, const std::string& p) {
  return v.recorded.at(p)->at("result");
}

// The node whose result of `part` serves leaf `leaf`: itself, or the nearest ancestor that
// ran the part when that one proved every claim of it; "-" when none ran it.
std::string source(const Cover& v, const std::string& leaf, const std::string& part) {
  for (std::string p = leaf;; p.pop_back()) {
    const nlohmann::json& r = result_of(v, p);
    if (!r.is_null() && r.at("parts").contains(part)) return p;
    if (p.empty()) return "-";
  }
}

// Which (node, part) evaluations the leaves rely on.
using Job = std::pair<std::string, std::string>;
std::vector<Job> jobs_of(const Cover& v) {
  std::set<Job> jobs;
  for (const std::string& leaf : v.tree.leaves) {
    for (const std::string& part : part_names()) {
      const std::string p = source(v, leaf, part);
      if (p != "-") jobs.insert({p, part});
    }
  }
  // The factor of every node that has one (a leaf's is the intersection along its path).
  for (const auto& [p, n] : v.recorded) {
    const nlohmann::json& r = n->at("result");
    if (!r.is_null() && r.at("parts").contains(factor_part())) jobs.insert({p, factor_part()});
  }
  return {jobs.begin(), jobs.end()};
}

// One evaluation re-verified: "" when it holds, else the discrepancy. `covers` counts the
// E:digammaclaim records checked from their cover.
std::string check_job(const Cover& v, const Job& job, const Options& o, std::atomic<long>& covers) {
  const auto& [p, part] = job;
  const nlohmann::json& recorded = result_of(v, p)["parts"][part];
  if (part == "region" && recorded.contains("cover")) {
    ++covers;
    std::string why;
    try {
      why = check_region_cover(v.tree.boxes.at(p), recorded);
    } catch (const std::exception& e) {  // a malformed record
      why = e.what();
    }
    return why.empty() ? why : "piece '" + p + "': E:digammaclaim from its cover: " + why;
  }
  const nlohmann::json again = evaluate_piece(v.tree.boxes.at(p), {part}, o);
  if (comparable(again["parts"][part]) == comparable(recorded)) return "";
  return "piece '" + p + "': the " + part +
         " verdicts, margins or constants recorded differ from a re-run on its box";
}

// The jobs on `threads` threads, stopping at the first discrepancy; the first in job order
// of those found ("" when none), and the number of covers checked.
std::pair<std::string, long> check_jobs(const Cover& v, const std::vector<Job>& jobs,
                                        const Options& o, int threads) {
  std::vector<std::string> found(jobs.size());
  std::size_t next = 0;
  std::mutex m;
  std::atomic<long> covers{0};
  bool failed = false;
  auto work = [&] {
    for (;;) {
      std::size_t i;
      {
        std::lock_guard<std::mutex> lk(m);
        if (failed || next >= jobs.size()) return;
        i = next++;
      }
      std::string why = check_job(v, jobs[i], o, covers);
      if (why.empty()) continue;
      std::lock_guard<std::mutex> lk(m);
      found[i] = std::move(why);
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  for (const std::string& f : found) {
    if (!f.empty()) return {f, covers.load()};
  }
  return {"", covers.load()};
}

// The verdict of claim `id` of `part` on the box from the source node of every leaf, with
// the number of leaves that proved it.
std::pair<std::string, long> verdict_over_leaves(const Cover& v, const std::string& part,
                                                 const std::string& id) {
  long proved = 0, refuted = 0;
  for (const std::string& leaf : v.tree.leaves) {
    const std::string p = source(v, leaf, part);
    std::string verdict = "inconclusive";
    if (p != "-") {
      for (const auto& cl : result_of(v, p)["parts"][part]["claims"]) {
        if (cl.at("id") == id) verdict = cl.at("verdict").get<std::string>();
      }
    }
    if (p != leaf && verdict != "proved") verdict = "inconclusive";  // an undecided ancestor
    proved += verdict == "proved";
    refuted += verdict == "refuted";
  }
  const long n = static_cast<long>(v.tree.leaves.size());
  return {refuted > 0 ? "refuted" : proved == n ? "proved" : "inconclusive", proved};
}

std::string recorded_verdict(const nlohmann::json& claims, const std::string& id) {
  std::string out = "(absent)";
  for (const auto& cl : claims) {
    if (cl.at("id") == id) out = cl.at("verdict").get<std::string>();
  }
  return out;
}

// The atlas the file records, rebuilt from its checked cover: what certify-atlas would have
// written from these nodes.
Atlas recorded_atlas(const nlohmann::json& file, const Scenario& s, const Cover& v) {
  const nlohmann::json& at = file.at("atlas");
  Atlas a;
  a.scenario = s;
  a.root = box_from_json(at.at("root"));
  const nlohmann::json& o = at.at("options");
  a.options.max_depth = o.at("max_depth").get<int>();
  a.options.min_depth = o.value("min_depth", 0);
  a.options.max_pieces = o.at("max_pieces").get<long>();
  a.options.region_boxes = o.at("region_boxes").get<long>();
  a.options.reduce_d = o.at("reduce_d").get<bool>();
  a.stopped = at.at("stopped").get<bool>();
  for (const auto& smp : at.at("samples")) a.samples.push_back(smp);
  for (const auto& [path, n] : v.recorded) {
    Node node;
    node.box = v.tree.boxes.at(path);
    if (!n->at("result").is_null()) node.result = n->at("result");
    const nlohmann::json& sp = n->at("split");
    if (!sp.is_null()) {
      for (int i = 0; i < 6; ++i) {
        if (param_names()[i] == sp.at("param").get<std::string>()) node.split_param = i;
      }
      node.split_at = hex_at(sp.at("at"));
    }
    a.nodes[path] = node;
  }
  return a;
}

// The claims and constants without their times.
nlohmann::json stated(const nlohmann::json& certificate) {
  nlohmann::json j = {{"claims", certificate.at("claims")},
                      {"constants", certificate.at("constants")}};
  for (auto& c : j["claims"]) c.erase("seconds");
  return comparable(j);
}

// Whether the file's whole-box claims (ids, verdicts, margins, statements) and constant
// ranges are exactly those certify-atlas writes from the recorded pieces.
bool statements_follow(const nlohmann::json& file, const Scenario& s, const Cover& v) {
  try {
    return stated(file) == stated(atlas_certificate(recorded_atlas(file, s, v)).to_json());
  } catch (const std::exception&) {  // a record that is not what certify-atlas writes
    return false;
  }
}

// Per claim: proved only when every leaf proved it and every claim it uses is proved on the
// box (atlas_claims.hpp); inconclusive when a piece failed its re-verification.
// `summary_why` gets the first claim recorded otherwise.
std::vector<Claim> summary_claims(const nlohmann::json& file, const Scenario& s, const Cover& v,
                                  bool pieces_ok, std::string& summary_why) {
  const std::vector<BoxClaimDecl> decls = atlas_claim_decls(file["atlas"].at("nodes"));
  std::vector<Claim> out;
  for (const BoxClaimDecl& d : decls) {
    const auto [verdict, proved] = verdict_over_leaves(v, d.part, d.decl.id);
    Claim cl;
    cl.id = d.decl.id;
    cl.statement = "holds for every parameter of the box: " + std::to_string(proved) + " of " +
                   std::to_string(v.tree.leaves.size()) + " pieces proved it";
    cl.method = "check-atlas: the re-verified pieces of the rebuilt cover";
    cl.verdict = verdict == "proved"    ? Verdict::proved
                 : verdict == "refuted" ? Verdict::refuted
                                        : Verdict::inconclusive;
    out.push_back(cl);
  }
  apply_box_uses(out, decls);
  if (!statements_follow(file, s, v)) {
    summary_why = "the recorded whole-box claims or constant ranges are not those the pieces give";
  }
  for (Claim& cl : out) {
    const std::string recorded = recorded_verdict(file.at("claims"), cl.id);
    if (recorded != to_string(cl.verdict) && summary_why.empty()) {
      summary_why = "claim " + cl.id + " is recorded " + recorded + " but the pieces give " +
                    to_string(cl.verdict);
    }
    if (!pieces_ok) cl.verdict = Verdict::inconclusive;
  }
  return out;
}

}  // namespace

Certificate check_atlas(const nlohmann::json& file, const Scenario& s, int threads) {
  Certificate c;
  c.proof = "check-atlas";
  c.scenario = s;
  std::string cover_why;
  Cover v;
  try {
    v = read_cover(file, s);
  } catch (const std::exception& e) {
    cover_why = e.what();
  }
  c.claims.push_back(verdict_claim(
      "atlas:cover",
      "the pieces tile the scenario's parameter box: a binary-split tree of it, every split "
      "strictly inside its side, every recorded box equal to its place in the tree",
      cover_why));
  if (!cover_why.empty()) {
    c.claims.push_back(verdict_claim("atlas:pieces", "every piece re-verified", "no valid cover"));
    return c;
  }
  Options o;
  o.region_boxes = file["atlas"].at("options").at("region_boxes").get<long>();
  const std::vector<Job> jobs = jobs_of(v);
  const auto [pieces_why, covers] = check_jobs(v, jobs, o, threads);
  c.claims.push_back(verdict_claim(
      "atlas:pieces",
      "every piece's recorded verdicts, margins and constants hold on the box the checker "
      "rebuilt: E:digammaclaim from the piece's stored cover, leaf by leaf without search (" +
          std::to_string(covers) + " covers), the other parts re-run (" +
          std::to_string(jobs.size() - static_cast<std::size_t>(covers)) +
          " evaluations); the lower end of a covered piece's digamma_max, the value at a point "
          "the search found, is not evaluated again",
      pieces_why));
  std::string summary_why;
  const std::vector<Claim> claims = summary_claims(file, s, v, pieces_why.empty(), summary_why);
  c.claims.push_back(
      verdict_claim("atlas:summary",
                    "the recorded whole-box verdicts and constant ranges are those the pieces give",
                    summary_why));
  c.claims.insert(c.claims.end(), claims.begin(), claims.end());
  return c;
}

}  // namespace ovm::atlas
