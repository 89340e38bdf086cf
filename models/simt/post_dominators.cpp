#include "models/simt/post_dominators.h"

#include <stdexcept>
#include <string>

namespace simt {

std::vector<uint32_t> immediate_post_dominators(const std::vector<std::vector<uint32_t>>& succ) {
  const auto n = static_cast<uint32_t>(succ.size());
  const uint32_t exit = n;
  // Predecessors in the reversed graph are the successors of the original one.
  std::vector<std::vector<uint32_t>> rsucc(n + 1);
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t s : succ[i]) {
      if (s > n)
        throw std::invalid_argument("immediate_post_dominators: node " + std::to_string(i) +
                                    " has successor " + std::to_string(s) + " beyond the exit " +
                                    std::to_string(n));
      rsucc[s].push_back(i);
    }

  // Postorder of the reversed graph from the exit (iterative DFS).
  std::vector<uint32_t> order;
  std::vector<uint32_t> po_index(n + 1, NO_NODE);
  std::vector<uint8_t> seen(n + 1, 0);
  std::vector<std::pair<uint32_t, size_t>> stack{{exit, 0}};
  seen[exit] = 1;
  while (!stack.empty()) {
    auto& [node, next] = stack.back();
    if (next < rsucc[node].size()) {
      const uint32_t child = rsucc[node][next++];
      if (!seen[child]) {
        seen[child] = 1;
        stack.push_back({child, 0});
      }
    } else {
      po_index[node] = static_cast<uint32_t>(order.size());
      order.push_back(node);
      stack.pop_back();
    }
  }

  std::vector<uint32_t> idom(n + 1, NO_NODE);
  idom[exit] = exit;
  const auto intersect = [&](uint32_t a, uint32_t b) {
    while (a != b) {
      while (po_index[a] < po_index[b])
        a = idom[a];
      while (po_index[b] < po_index[a])
        b = idom[b];
    }
    return a;
  };
  for (bool changed = true; changed;) {
    changed = false;
    // Reverse postorder, skipping the exit (the root).
    for (size_t k = order.size() - 1; k-- > 0;) {
      const uint32_t b = order[k];
      uint32_t new_idom = NO_NODE;
      // Predecessors in the reversed graph = successors in the original graph.
      const std::vector<uint32_t>& preds = b == exit ? rsucc[exit] : succ[b];
      for (uint32_t p : preds) {
        if (idom[p] == NO_NODE)
          continue;
        new_idom = new_idom == NO_NODE ? p : intersect(p, new_idom);
      }
      if (new_idom != idom[b]) {
        idom[b] = new_idom;
        changed = true;
      }
    }
  }
  idom.pop_back();
  return idom;
}

} // namespace simt
