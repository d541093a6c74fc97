// A cycle in a graph of declared uses (the paper's labels, the code's claims): depth-first
// search over nodes that each list the ids they use; uses of ids outside the list are ignored.
#pragma once

#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace ovm {

// The first cycle found as a list of ids (first == last), or empty when there is none. Node has
// members `id` and `uses`.
template <class Node>
std::vector<std::string> dependency_cycle(const std::vector<Node>& nodes) {
  std::map<std::string, const Node*> by_id;
  for (const Node& n : nodes) by_id[n.id] = &n;
  std::map<std::string, int> state;  // 0 new, 1 on the stack, 2 done
  std::vector<std::string> stack, cycle;
  std::function<bool(const std::string&)> visit = [&](const std::string& id) {
    state[id] = 1;
    stack.push_back(id);
    for (const std::string& u : by_id.at(id)->uses) {
      if (!by_id.count(u)) continue;
      if (state[u] == 1) {
        cycle.assign(std::find(stack.begin(), stack.end(), u), stack.end());
        cycle.push_back(u);
        return true;
      }
      if (state[u] == 0 && visit(u)) return true;
    }
    stack.pop_back();
    state[id] = 2;
    return false;
  };
  for (const Node& n : nodes) {
    if (state[n.id] == 0 && visit(n.id)) return cycle;
  }
  return {};
}

}  // namespace ovm
