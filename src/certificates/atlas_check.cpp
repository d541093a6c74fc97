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
  for (const auto& cl : recorded.at("claims")) {
    if (cl.at("id") != "E:digammaclaim") continue;
    const nlohmann::json margin = comparable(interval_json(-value));
    if (cl.at("verdict") != to_string(verdict_le(value, Interval(0.0))) ||
        comparable(cl.at("margin")) != margin) {
      return "the recorded E:digammaclaim verdict or margin does not follow from digamma_max";
    }
    return "";
  }
  return "no E:digammaclaim recorded beside its cover";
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

Certificate check_atlas(const nlohmann::json& file, const Scenario& s, int threads) {
  Certificate c;
  c.proof = "check-atlas";
  c.scenario = s;
  std::string cover_why, pieces_why, summary_why;
  Rebuilt tree;
  std::map<std::string, const nlohmann::json*> recorded;
  nlohmann::json nodes;
  Box root{};
  try {
    const nlohmann::json& at = file.at("atlas");
    if (at.at("schema") != "ovmcert/atlas/1") throw Mismatch("unknown atlas schema");
    nodes = at.at("nodes");
    for (const auto& n : nodes) {
      const std::string p = n.at("path").get<std::string>();
      if (p.find_first_not_of("01") != std::string::npos) throw Mismatch("bad piece path " + p);
      if (!recorded.emplace(p, &n).second) throw Mismatch("piece '" + p + "' recorded twice");
    }
    root = box_from_json(at.at("root"));
    // The root must contain the box of the theorem, read from the scenario here.
    const bool reduced = at.at("options").value("reduce_d", false);
    const Box want = reduced ? reduce_d(box_of(s.enclosure())) : box_of(s.enclosure());
    for (int k = 0; k < 6; ++k) {
      if (!(root[k].lo() <= want[k].lo() && want[k].hi() <= root[k].hi())) {
        throw Mismatch("the atlas's root does not contain the scenario's " + param_names()[k]);
      }
    }
    tree = rebuild(recorded, root);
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
  // Which (node, part) evaluations the leaves rely on.
  const nlohmann::json& options = file["atlas"].at("options");
  Options o;
  o.region_boxes = options.at("region_boxes").get<long>();
  std::set<std::pair<std::string, std::string>> jobs_set;
  auto result_of = [&](const std::string& p) -> const nlohmann::json& {
    return recorded.at(p)->at("result");
  };
  // The node whose result of `part` serves leaf `leaf`: itself, or the nearest ancestor that
  // ran the part when that one proved every claim of it.
  auto source = [&](const std::string& leaf, const std::string& part) -> std::string {
    for (std::string p = leaf;; p.pop_back()) {
      const nlohmann::json& r = result_of(p);
      if (!r.is_null() && r.at("parts").contains(part)) return p;
      if (p.empty()) return "-";
    }
  };
  for (const std::string& leaf : tree.leaves) {
    for (const std::string& part : part_names()) {
      const std::string p = source(leaf, part);
      if (p != "-") jobs_set.insert({p, part});
    }
  }
  std::vector<std::pair<std::string, std::string>> jobs(jobs_set.begin(), jobs_set.end());
  std::vector<std::string> found(jobs.size());
  std::size_t next = 0;
  std::mutex m;
  std::atomic<long> covers{0};
  bool failed = false;  // stop at the first discrepancy
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) {
    pool.emplace_back([&] {
      for (;;) {
        std::size_t i;
        {
          std::lock_guard<std::mutex> lk(m);
          if (failed || next >= jobs.size()) return;
          i = next++;
        }
        const auto& [p, part] = jobs[i];
        const nlohmann::json& recorded = result_of(p)["parts"][part];
        std::string why;
        if (part == "region" && recorded.contains("cover")) {
          ++covers;
          try {
            why = check_region_cover(tree.boxes.at(p), recorded);
          } catch (const std::exception& e) {  // a malformed record
            why = e.what();
          }
          if (!why.empty()) why = "piece '" + p + "': E:digammaclaim from its cover: " + why;
        } else {
          const nlohmann::json again = evaluate_piece(tree.boxes.at(p), {part}, o);
          if (comparable(again["parts"][part]) != comparable(recorded)) {
            why = "piece '" + p + "': the " + part +
                  " verdicts, margins or constants recorded differ from a re-run on its box";
          }
        }
        if (!why.empty()) {
          std::lock_guard<std::mutex> lk(m);
          found[i] = why;
          failed = true;
        }
      }
    });
  }
  for (auto& t : pool) t.join();
  for (const std::string& f : found) {
    if (!f.empty() && pieces_why.empty()) pieces_why = f;
  }
  c.claims.push_back(verdict_claim(
      "atlas:pieces",
      "every piece's recorded verdicts, margins and constants hold on the box the checker "
      "rebuilt: E:digammaclaim from the piece's stored cover, leaf by leaf without search (" +
          std::to_string(covers.load()) + " covers), the other parts re-run (" +
          std::to_string(jobs.size() - static_cast<std::size_t>(covers.load())) + " evaluations)",
      pieces_why));
  // Per claim: proved only when every leaf proved it, from the source node's verdict.
  const auto keys = atlas_claim_keys(nodes);
  const nlohmann::json& claims = file.at("claims");
  for (const auto& [part, id] : keys) {
    long proved = 0, refuted = 0;
    for (const std::string& leaf : tree.leaves) {
      const std::string p = source(leaf, part);
      std::string v = "inconclusive";
      if (p != "-") {
        for (const auto& cl : result_of(p)["parts"][part]["claims"]) {
          if (cl.at("id") == id) v = cl.at("verdict").get<std::string>();
        }
      }
      if (p != leaf && v != "proved") v = "inconclusive";  // an undecided ancestor
      proved += v == "proved";
      refuted += v == "refuted";
    }
    const long n = static_cast<long>(tree.leaves.size());
    const std::string verdict = refuted > 0 ? "refuted" : proved == n ? "proved" : "inconclusive";
    std::string recorded_verdict = "(absent)";
    for (const auto& cl : claims) {
      if (cl.at("id") == id) recorded_verdict = cl.at("verdict").get<std::string>();
    }
    if (recorded_verdict != verdict && summary_why.empty()) {
      summary_why =
          "claim " + id + " is recorded " + recorded_verdict + " but the pieces give " + verdict;
    }
    Claim cl;
    cl.id = id;
    cl.statement = "holds for every parameter of the box: " + std::to_string(proved) + " of " +
                   std::to_string(n) + " pieces proved it";
    cl.method = "check-atlas: the re-verified pieces of the rebuilt cover";
    cl.verdict = !pieces_why.empty()    ? Verdict::inconclusive
                 : verdict == "proved"  ? Verdict::proved
                 : verdict == "refuted" ? Verdict::refuted
                                        : Verdict::inconclusive;
    c.claims.push_back(cl);
  }
  c.claims.insert(
      c.claims.begin() + 2,
      verdict_claim("atlas:summary", "the recorded whole-box verdicts are those the pieces give",
                    summary_why));
  return c;
}

}  // namespace ovm::atlas
