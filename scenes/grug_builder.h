#pragma once
/// GrUG structure (paper III.B): a SAH kd-tree whose split planes snap to the uniform grid's
/// cell boundaries; its leaves are the GrUG groups (cell-aligned boxes, no gaps, no overlaps),
/// each with its own structure (the user-defined traversal's): an unconstrained kd subtree, or
/// a BVH; the hash table maps every grid cell to its group (x-major or Morton cell id, see
/// grug_layout.h).

#include "firmware/include/grug_layout.h"
#include "models/grug_core/grug_hash.h"
#include "scenes/bvh_builder.h"
#include "scenes/kd_builder.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace scene {

enum class HashEntrySize { AUTO, TWO, FOUR };

/// The structure of each group, which the user-defined traversal walks from GrugGroup.root.
enum class SubtreeKind { KD, BVH };

struct GrugParams {
  uint32_t grid =
      512; ///< cells per axis: the unit's (grug::unit_grids()), or a smaller power of two
  HashEntrySize entry = HashEntrySize::AUTO;
  grug::CellOrder cell_order = grug::CellOrder::XMAJOR; ///< hash-table index order
  KdBuildParams kd;                      ///< costs for the constrained tree and the kd subtrees
  SubtreeKind subtree = SubtreeKind::KD; ///< the groups' structure
  BvhBuildParams bvh;                    ///< the BVH subtrees' (subtree BVH)
};

struct GrugStructure {
  uint32_t grid = 0;
  uint32_t grid_log2 = 0;
  uint32_t entry_bytes = 0;
  grug::CellOrder cell_order = grug::CellOrder::XMAJOR;
  std::vector<GrugGroup> groups;
  SubtreeKind subtree = SubtreeKind::KD;
  KdArrays subtrees;                          ///< nodes and ids of every group's kd subtree
  BvhArrays bvh_subtrees;                     ///< nodes and ids of every group's BVH
  std::shared_ptr<std::vector<uint8_t>> hash; ///< grid^3 entries of entry_bytes
  uint32_t top_depth = 0;                     ///< depth of the constrained tree (groups at it)
  KdStats subtree_stats;                      ///< kd subtrees; depth = deepest group subtree
  BvhStats bvh_subtree_stats;                 ///< BVH subtrees; depth = deepest group BVH
  uint64_t empty_groups = 0;

  uint64_t cell_id(uint32_t ix, uint32_t iy, uint32_t iz) const {
    return grug::cell_id_log2(ix, iy, iz, grid_log2, cell_order);
  }
  uint32_t entry(uint64_t cell) const;
  uint64_t memory_bytes() const;
};

class GrugBuilder {
public:
  /// Builds the structure over `tris` (normalised into [-1,1]^3); `excluded` marks those left
  /// out (CompiledScene::excluded; empty: none). The groups' subtrees are params.subtree's: a kd
  /// subtree over the group's triangles clipped to its box (GrugStructure::subtrees), or a BVH
  /// over the same triangles, each with its box within the group's (bvh_subtrees); GrugGroup.root
  /// indexes that array. Throws SceneError for a bad grid or a 2-byte table that overflows.
  static GrugStructure build(const std::vector<Triangle>& tris,
                             const std::vector<uint8_t>& excluded, const GrugParams& params);
};

} // namespace scene
