// The bisection tree a search ended with, written down so that a checker can walk it again
// without searching (check-atlas): each node is a box, split at the midpoint of one side or
// kept as a leaf. Written in preorder, one letter a node: 'l' a leaf, any other letter the
// side its children halve (the searches use 'x' and 't', or 's' in one dimension).
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace ovm {

class SplitTree {
 public:
  SplitTree() { add(); }
  static constexpr int root() { return 0; }
  // The children of `node`, halving side `side`: {lower half, upper half}.
  std::array<int, 2> split(int node, char side) {
    const int lo = add(), hi = add();
    nodes_[static_cast<std::size_t>(node)] = {side, lo, hi};
    return {lo, hi};
  }
  std::string preorder() const {
    std::string out;
    std::vector<int> stack = {root()};
    while (!stack.empty()) {
      const Node& n = nodes_[static_cast<std::size_t>(stack.back())];
      stack.pop_back();
      out.push_back(n.side);
      if (n.side == 'l') continue;
      stack.push_back(n.hi);
      stack.push_back(n.lo);
    }
    return out;
  }

 private:
  struct Node {
    char side = 'l';
    int lo = -1, hi = -1;
  };
  int add() {
    nodes_.push_back({});
    return static_cast<int>(nodes_.size()) - 1;
  }
  std::vector<Node> nodes_;
};

// Reads a preorder string back, one node at a time; throws std::invalid_argument when the
// string ends early or goes on after the tree (a leaf removed or added).
class SplitTreeReader {
 public:
  explicit SplitTreeReader(const std::string& s) : s_(s) {}
  char next() {
    if (at_ >= s_.size()) throw std::invalid_argument("the cover's tree ends early");
    return s_[at_++];
  }
  void finish() const {
    if (at_ != s_.size()) throw std::invalid_argument("the cover's tree has nodes left over");
  }

 private:
  const std::string& s_;
  std::size_t at_ = 0;
};

}  // namespace ovm
