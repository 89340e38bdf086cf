#pragma once
/// Binned SAH BVH builder (binary; Wald 2007, "On fast construction of SAH-based bounding volume
/// hierarchies"): per node, the triangle references' centroids are binned along each axis over
/// the node's centroid bounds and the cheapest of the bins' boundaries under the SAH is the split.
/// Single-threaded and deterministic. Nodes are GrugBvhNode (grug_layout.h) in depth-first order
/// with the children of an inner node adjacent; leaves point into a shared triangle-id list.
/// See docs/scene.md, "BVH builder".

#include "firmware/include/grug_layout.h"
#include "scenes/aabb.h"
#include "scenes/kd_builder.h"
#include "scenes/scene.h"

#include <cstdint>
#include <vector>

namespace scene {

struct BvhBuildParams {
  uint32_t bins = 32;           ///< SAH bins per axis over the node's centroid bounds (2..256)
  float traversal_cost = 15.0f; ///< K_T: visiting an inner node (KdBuildParams' meaning)
  float intersect_cost = 20.0f; ///< K_I: one triangle test (KdBuildParams' meaning)
  uint32_t leaf_size = 1;       ///< a node of at most this many triangles is a leaf
  /// A node of more triangles is split even where the SAH prefers a leaf (only the depth limit
  /// makes larger leaves).
  uint32_t max_leaf_size = 16;
  int max_depth = 64; ///< deepest leaf (root = 0), at most BvhBuilder::MAX_DEPTH
};

struct BvhStats {
  uint32_t depth = 0; ///< deepest leaf (root = 0)
  uint64_t nodes = 0; ///< inner nodes + leaves
  uint64_t inner_nodes = 0;
  uint64_t leaves = 0;
  uint64_t empty_leaves = 0; ///< only the root of a tree over no triangle
  uint64_t references = 0;   ///< triangle ids in leaves (each triangle once)
  uint32_t largest_leaf = 0; ///< triangles in the largest leaf
  /// The tree's SAH cost relative to its root box: sum over inner nodes of K_T A(n) / A(root)
  /// plus over leaves of K_I N(n) A(n) / A(root). Of one tree; merge() leaves it alone.
  double sah_cost = 0.0;
  /// Adds `o` (another tree's): depth and largest leaf the maximum, counts summed.
  void merge(const BvhStats& o);
};

/// The output arrays of one or several trees (GrUG group subtrees share them).
struct BvhArrays {
  std::vector<GrugBvhNode> nodes;
  std::vector<uint32_t> indices;
};

class BvhBuilder {
public:
  /// The traversal's stack holds one pending child per level (BVH_TRAVERSE_STACK).
  static constexpr int MAX_DEPTH = 64;

  /// Throws SceneError for parameters out of range (bins, max_depth, leaf sizes, costs).
  BvhBuilder(const std::vector<Triangle>& tris, BvhBuildParams params = {});

  /// Builds a tree over `refs` (each triangle once; its box, e.g. clipped to a GrUG group),
  /// appending to `out`; returns the root index. No refs: one empty leaf with a point box at 0.
  uint32_t build(const std::vector<TriRef>& refs, BvhArrays& out, BvhStats& stats);
  /// All triangles of the builder's list not marked in `excluded` (CompiledScene::excluded;
  /// empty: none), each with its own box; `bounds`: the root box.
  uint32_t build_all(const std::vector<uint8_t>& excluded, BvhArrays& out, BvhStats& stats,
                     Aabb* bounds = nullptr);

private:
  struct Ref {
    Aabb box;
    glm::vec3 centre;
    uint32_t id;
    uint8_t bin[3]; ///< per axis, of the node being split (find_split)
  };
  struct Bin {
    Aabb box;
    uint32_t count = 0;
  };
  /// The cheapest binned split and its children's boxes; axis -1 when no axis has centroid
  /// extent.
  struct Split {
    double cost;
    int axis;
    uint32_t bin; ///< the left side holds bins 0..bin
    Aabb left, right;
  };

  /// Builds node `index` over m_refs[begin, end), whose boxes' union is `box` and whose
  /// centroids' bounds are `centres`.
  void node(uint32_t index, size_t begin, size_t end, int depth, const Aabb& box,
            const Aabb& centres, BvhArrays& out, BvhStats& stats);
  Split find_split(size_t begin, size_t end, const Aabb& box, const Aabb& centres);
  void leaf(uint32_t index, size_t begin, size_t end, int depth, double area, BvhArrays& out,
            BvhStats& stats);

  const std::vector<Triangle>& m_tris;
  BvhBuildParams m_params;
  std::vector<Ref> m_refs;
  std::vector<Bin> m_bins;     ///< bins of axis k at k * B; empty between find_split calls
  std::vector<uint8_t> m_used; ///< the bins find_split filled, axis k's at k * B
  std::vector<Aabb> m_right;   ///< boxes of bins i..B-1, for the sweep
  double m_inv_root_area = 0.0;
};

} // namespace scene
