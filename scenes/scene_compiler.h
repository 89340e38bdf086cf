#pragma once
/// The scene compiler's pipeline: normalise a loaded scene, precompute Wald triangles, build
/// the baseline kd-tree; GrUG structures per grid; the memory image with its boot descriptor.

#include "scenes/bvh_builder.h"
#include "scenes/camera.h"
#include "scenes/grug_builder.h"
#include "scenes/kd_builder.h"
#include "scenes/memory_image.h"
#include "scenes/normaliser.h"
#include "scenes/scene.h"

#include <vector>

namespace scene {

struct CompiledScene {
  Scene scene; ///< normalised
  Normalisation norm;
  std::vector<GrugWaldTriangle> wald;
  std::vector<uint8_t> degenerate; ///< per triangle: zero area, never hit
  /// Per triangle: left out of both builders, either degenerate or an exact duplicate (the same
  /// three vertices, in any order) of an earlier triangle, which every ray meets at the same
  /// point, so the earlier one answers for it (a tie for the agreement check). Without this,
  /// N coincident copies make one leaf of N triangles that every ray reaching it tests.
  std::vector<uint8_t> excluded;
  uint64_t duplicates = 0; ///< triangles excluded as duplicates
  KdArrays kd;
  uint32_t kd_root = 0;
  KdStats kd_stats;
  Aabb kd_bounds;
  double kd_seconds = 0.0;     ///< wall clock
  double kd_cpu_seconds = 0.0; ///< CPU time of the building thread

  BvhArrays bvh; ///< the baseline BVH (build_bvh(); empty unless built)
  uint32_t bvh_root = 0;
  BvhStats bvh_stats;
  uint64_t kd_memory_bytes() const {
    return kd.nodes.size() * sizeof(GrugKdNode) + kd.indices.size() * sizeof(uint32_t);
  }
  uint64_t triangle_bytes() const { return wald.size() * sizeof(GrugWaldTriangle); }
};

class SceneCompiler {
public:
  /// prepare() and build_kd().
  static CompiledScene compile(Scene loaded, const KdBuildParams& params = {});
  /// Normalises the scene and makes its Wald triangles, degenerate and excluded flags: all that
  /// the GrUG builder needs (cs.scene.triangles, cs.excluded), which build_kd() only reads.
  static CompiledScene prepare(Scene loaded);
  /// Builds the baseline kd-tree into cs.kd, kd_root, kd_stats and kd_bounds.
  static void build_kd(CompiledScene& cs, const KdBuildParams& params = {});
  /// Builds the baseline BVH into cs.bvh, bvh_root and bvh_stats (BvhBuilder::build_all).
  static void build_bvh(CompiledScene& cs, const BvhBuildParams& params = {});
  /// Regions "boot", "triangles", "kd_nodes", "kd_indices", "bvh_nodes", "bvh_indices" (empty
  /// unless cs.bvh was built), "grug_hash", "grug_groups",
  /// "grug_nodes", "grug_indices" and the frame outputs "framebuffer", "image", "ray_stats"
  /// from 0x9000_0000; the boot descriptor asks the host program for `run_kernel`
  /// (GRUG_RUN_KERNEL_*, grug_layout.h). A non-empty `ray_list` (pixel indices, each below
  /// the image's pixel count) adds region "ray_list": the kernels then trace those pixels only.
  /// A `secondary` block (its regions are set here) adds, last, "secondary" and its outputs
  /// "secondary_hits" and "secondary_stats": the host program then launches the second pass.
  /// grug_nodes and grug_indices hold `grug`'s subtrees of either kind (kd nodes, or BVH nodes
  /// for GRUG_RUN_KERNEL_GRUG_BVH, which needs BVH subtrees and the others kd ones).
  static MemoryImage memory_image(const CompiledScene& cs, const GrugStructure& grug,
                                  const Camera& camera, uint32_t run_kernel = GRUG_RUN_KERNEL_GRUG,
                                  const std::vector<uint32_t>& ray_list = {},
                                  const GrugSecondary* secondary = nullptr);
};

} // namespace scene
