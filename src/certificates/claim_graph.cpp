#include "ovm/certificates/claim_graph.hpp"

#include <algorithm>
#include <functional>

#include "ovm/certificates/dependency_cycle.hpp"

namespace ovm {

std::vector<std::string> claim_cycle(const std::vector<ClaimDecl>& decls) {
  return dependency_cycle(decls);
}

std::vector<std::size_t> claim_order(const std::vector<ClaimDecl>& decls) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < decls.size(); ++i) {
    if (!index.emplace(decls[i].id, i).second) {
      throw std::logic_error("claim " + decls[i].id + " is declared twice");
    }
  }
  const std::vector<std::string> cycle = claim_cycle(decls);
  if (!cycle.empty()) {
    std::string text;
    for (const std::string& id : cycle) text += (text.empty() ? "" : " -> ") + id;
    throw std::logic_error("claims use each other in a cycle: " + text);
  }
  // Depth first from each claim in table order: its uses first.
  std::vector<std::size_t> order;
  std::vector<bool> placed(decls.size(), false);
  std::function<void(std::size_t)> place = [&](std::size_t i) {
    if (placed[i]) return;
    placed[i] = true;
    for (const std::string& u : decls[i].uses) {
      if (const auto it = index.find(u); it != index.end()) place(it->second);
    }
    order.push_back(i);
  };
  for (std::size_t i = 0; i < decls.size(); ++i) place(i);
  return order;
}

bool apply_uses(Claim& c, const std::vector<std::vector<const Claim*>>& found) {
  nlohmann::json elsewhere = nlohmann::json::array();
  std::string failing;
  for (std::size_t i = 0; i < c.uses.size() && i < found.size(); ++i) {
    if (found[i].empty()) elsewhere.push_back(c.uses[i]);
    for (const Claim* u : found[i]) {
      const bool enough = u->verdict == Verdict::proved ||
                          (c.verdict == Verdict::consistent && u->verdict == Verdict::consistent);
      if (!enough && failing.empty()) failing = c.uses[i] + ", which is " + to_string(u->verdict);
    }
  }
  if (c.details.is_null() && (!elsewhere.empty() || !failing.empty())) {
    c.details = nlohmann::json::object();
  }
  if (c.details.is_object()) {
    if (elsewhere.empty()) {
      c.details.erase("uses_elsewhere");
    } else {
      c.details["uses_elsewhere"] = elsewhere;
    }
  }
  const bool keeps = c.verdict == Verdict::proved || c.verdict == Verdict::consistent;
  if (!keeps || failing.empty()) return false;
  if (c.details.is_object()) {
    const std::string why = "it uses " + failing;
    const std::string before = c.details.value("why", std::string());
    c.details["why"] = before.empty() ? why : before + "; " + why;
    c.details["verdict_before_uses"] = to_string(c.verdict);
  }
  c.verdict = Verdict::inconclusive;
  return true;
}

void apply_uses_across(std::vector<Claim>& claims, const std::vector<std::string>& part) {
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < claims.size(); ++i) {
      std::vector<std::vector<const Claim*>> found;
      for (const std::string& u : claims[i].uses) {
        std::vector<const Claim*> own, other;
        for (std::size_t j = 0; j < claims.size(); ++j) {
          if (j == i || claims[j].id != u) continue;
          (part[j] == part[i] ? own : other).push_back(&claims[j]);
        }
        found.push_back(own.empty() ? other : own);
      }
      changed = apply_uses(claims[i], found) || changed;
    }
  }
}

const Claim& ClaimUses::claim(const std::string& id) const {
  if (std::find(decl_.uses.begin(), decl_.uses.end(), id) == decl_.uses.end()) {
    throw std::logic_error("claim " + decl_.id + " reads " + id + ", which it does not declare");
  }
  const auto it = known_.find(id);
  if (it == known_.end()) {
    throw std::logic_error("claim " + decl_.id + " reads " + id + ", which is not evaluated");
  }
  return *it->second;
}

}  // namespace ovm
