#pragma once
/// SAH kd-tree builder in O(N log N) (Wald and Havran 2006: one global event sort per axis,
/// sort order kept through split-preserving classification) with perfect splits (straddling
/// triangles clipped to the child boxes), the empty-space bonus, a termination cost rule and
/// a depth limit of 8 + 1.3 log2 N. Nodes are GrugKdNode (grug_layout.h): children of an
/// inner node are adjacent; leaves point into a shared triangle-id list.

#include "firmware/include/grug_layout.h"
#include "scenes/aabb.h"
#include "scenes/scene.h"

#include <array>
#include <cstdint>
#include <vector>

namespace scene {

struct KdBuildParams {
  float traversal_cost = 15.0f; ///< K_T
  float intersect_cost = 20.0f; ///< K_I
  float empty_bonus = 0.8f;     ///< cost factor when one side is empty
  int max_depth = -1;           ///< -1: 8 + 1.3 log2 N
};

/// A triangle reference: its id and its box clipped to the node it lies in.
struct TriRef {
  uint32_t id;
  Aabb box;
};

struct KdStats {
  uint32_t depth = 0; ///< deepest leaf (root = 0)
  uint64_t inner_nodes = 0;
  uint64_t leaves = 0;
  uint64_t empty_leaves = 0;
  uint64_t references = 0;   ///< triangle ids in leaves
  uint32_t largest_leaf = 0; ///< triangles in the largest leaf
  /// Leaves of more than LARGE_LEAF triangles: where the builder gave up (no plane separates
  /// them, e.g. coincident triangles, or the depth limit), so every ray reaching one tests all.
  uint64_t large_leaves = 0;
  static constexpr uint32_t LARGE_LEAF = 64;
  void merge(const KdStats& o);
};

/// The output arrays of one or several trees (GrUG group subtrees share them).
struct KdArrays {
  std::vector<GrugKdNode> nodes;
  std::vector<uint32_t> indices;
};

class KdBuilder {
public:
  KdBuilder(const std::vector<Triangle>& tris, KdBuildParams params = {});

  /// Builds a tree over `refs` inside `box`, appending to `out`; returns the root index.
  uint32_t build(const std::vector<TriRef>& refs, const Aabb& box, KdArrays& out, KdStats& stats);
  /// All triangles of the builder's list not marked in `excluded` (CompiledScene::excluded;
  /// empty: none), in their common bounds.
  uint32_t build_all(const std::vector<uint8_t>& excluded, KdArrays& out, KdStats& stats,
                     Aabb* bounds = nullptr);

  /// The box of `tri` clipped to `box` (Sutherland-Hodgman); `fallback` when clipping leaves
  /// nothing (rounding), so a triangle is never lost.
  static Aabb clip(const Triangle& tri, const Aabb& box, const Aabb& fallback);
  static int auto_depth(size_t n);

private:
  struct Event {
    float pos;
    uint32_t tri;
    uint32_t type; // END, PLANAR, START
    bool operator<(const Event& o) const { return pos < o.pos || (pos == o.pos && type < o.type); }
  };
  using Events = std::vector<Event>;
  using EventLists = std::array<Events, 3>;
  /// Nodes of at most this many triangles take their children's lists from m_pool (kept
  /// capacity, no allocation); larger ones allocate and free theirs.
  static constexpr size_t SMALL_NODE = 4096;

  /// A split plane and its SAH cost; axis -1: none beats a leaf.
  struct Split {
    float cost;
    int axis;
    float pos;
    bool planar_left; ///< triangles in the plane go to the lower child
  };

  /// Builds node `index` over the events `ev` of its `n` triangles: a leaf or two children.
  void node(uint32_t index, EventLists& ev, bool pooled, size_t n, const Aabb& box, int depth,
            KdArrays& out, KdStats& stats);
  /// The cheapest SAH plane of `ev`, or axis -1 (a leaf: no plane is cheaper, depth limit).
  Split find_split(const EventLists& ev, size_t n, const Aabb& box, int depth) const;
  /// Sweeps axis `k`'s sorted events; a cheaper plane than `best` replaces it.
  void sweep_axis(const Events& list, int k, size_t n, const Aabb& box, float inv_area,
                  Split& best) const;
  /// Makes node `index` a leaf of the triangles of `ev`; frees `ev` unless pooled.
  void leaf(uint32_t index, EventLists& ev, bool pooled, int depth, KdArrays& out, KdStats& stats);
  /// m_side of every triangle of `ev`: LEFT, RIGHT or BOTH (straddles the plane).
  void classify(const EventLists& ev, const Split& split);
  /// Moves `ev` into `left` and `right` by m_side (counting each side's triangles in `nl` and
  /// `nr`); straddlers get clipped events on both sides. Frees `ev` unless pooled.
  void split_events(EventLists& ev, bool pooled, size_t n, int k, const Aabb& lbox,
                    const Aabb& rbox, EventLists& left, EventLists& right, size_t& nl, size_t& nr);
  /// Events of m_straddlers clipped to `lbox` and `rbox`, into m_extra_left and m_extra_right.
  void clip_straddlers(int k, const Aabb& lbox, const Aabb& rbox);
  static void add_events(EventLists& ev, uint32_t id, const Aabb& b);
  static void merge_into(Events& dst, Events& extra);

  const std::vector<Triangle>& m_tris;
  KdBuildParams m_params;
  int m_max_depth = 0;
  std::vector<uint8_t> m_side;                   // per triangle id, during classification
  std::vector<std::array<EventLists, 2>> m_pool; // per depth: left and right children
  std::vector<uint32_t> m_straddlers;
  EventLists m_extra_left, m_extra_right;
};

} // namespace scene
