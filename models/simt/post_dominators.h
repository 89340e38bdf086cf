#pragma once
/// Immediate post-dominators of a control-flow graph (Cooper, Harvey and Kennedy's iterative
/// dominator algorithm run on the reversed graph from a virtual exit node).

#include <cstdint>
#include <vector>

namespace simt {

/// No immediate post-dominator: the virtual exit itself, or a node that cannot reach it.
constexpr uint32_t NO_NODE = 0xffffffffu;

/// `succ[i]` lists the successors of node i; the value `succ.size()` names the virtual exit.
/// Returns ipdom[i] for each node: another node, succ.size() (the exit post-dominates it
/// first), or NO_NODE when i cannot reach the exit (an endless loop).
std::vector<uint32_t> immediate_post_dominators(const std::vector<std::vector<uint32_t>>& succ);

} // namespace simt
